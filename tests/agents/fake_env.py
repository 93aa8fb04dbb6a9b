"""A tiny env that keeps the env ↔ agent contract exactly: a 2-D point reaching a goal.

``docs/env_contract.md`` without PyBullet or AMP, so that every agent, ``train.py`` and the
rollout tool can be tested in milliseconds. Slot ``i`` is a fixed pair
``"<placement>/<motion>"``: push the point from one face in one of 8 compass directions by
``step_size`` metres. At every step a random subset of slots (drawn from ``np_random``) is
empty, as an AMP library would be, and slots that would leave the arena or cross the wall are
empty too. ``gym.make("tests.agents.fake_env:FakeReach-v1")`` imports this module and makes it.
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

__all__ = ["FakeReachEnv", "ENV_ID", "MAX_EPISODE_STEPS"]

ENV_ID = "FakeReach-v1"
MAX_EPISODE_STEPS = 40
_MOTIONS = ("+x", "+x+y", "+y", "-x+y", "-x", "-x-y", "-y", "+x-y")
_PLACEMENTS = ("west", "southwest", "south", "southeast", "east", "northeast", "north", "northwest")
_INVALID_PENALTY = 0.1  # reward of a masked or out-of-range action (a no-op)
_STEP_COST = 0.01  # reward per step
_PROGRESS_GAIN = 10.0  # reward per metre of progress
_SUCCESS_BONUS = 10.0


class FakeReachEnv(gym.Env):
    """Move a point in the square ``[-arena, arena]²`` to within ``goal_tolerance`` of a goal.

    Observation (float32, shape ``(4 + n_slots,)``, all in [-1, 1]): point position / arena
    (2), (goal - point) / (2 arena) (2), the action mask as 0/1 (n_slots).
    Reward: ``10 × progress (m) - 0.01`` per step, ``+10`` on success, ``-0.1`` for an
    invalid action (no-op). Terminates on success; truncated by ``max_episode_steps``.
    ``reset(options={"start": (x, y), "goal": (x, y)})`` places both by hand.

    Args:
        render_mode: ``None`` or ``"rgb_array"``.
        step_size: Distance a primitive moves the point, m.
        goal_tolerance: Success radius, m.
        p_empty: Probability that a slot is empty at a step.
        wall: Put a wall on ``x = 0`` for ``y < 0.5`` (the greedy agent can get stuck).
        arena: Half side of the square, m.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        render_mode: str | None = None,
        step_size: float = 0.1,
        goal_tolerance: float = 0.06,
        p_empty: float = 0.25,
        wall: bool = False,
        arena: float = 1.0,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.step_size = float(step_size)
        self.goal_tolerance = float(goal_tolerance)
        self.p_empty = float(p_empty)
        self.wall = bool(wall)
        self.arena = float(arena)
        angles = np.arange(len(_MOTIONS)) * (np.pi / 4)
        self._directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        self.n_slots = len(_MOTIONS)
        self.slot_names = tuple(f"{p}/{m}" for p, m in zip(_PLACEMENTS, _MOTIONS, strict=True))
        self.action_space = spaces.Discrete(self.n_slots)
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(4 + self.n_slots,), dtype=np.float32)
        self._pos = np.zeros(2)
        self._goal = np.zeros(2)
        self._mask = np.zeros(self.n_slots, dtype=bool)
        self._n_steps = 0
        self._states: dict[int, dict[str, Any]] = {}
        self._next_token = 0
        self._started = False

    # -- gymnasium API -------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._states.clear()  # tokens are valid until remove_state or the next reset
        lim = 0.8 * self.arena
        while True:
            self._pos = self.np_random.uniform(-lim, lim, size=2)
            self._goal = self.np_random.uniform(-lim, lim, size=2)
            if np.linalg.norm(self._goal - self._pos) > 0.3 * self.arena:
                break
        options = options or {}
        if "start" in options:  # tests place the point and the goal by hand
            self._pos = np.asarray(options["start"], dtype=np.float64)
        if "goal" in options:
            self._goal = np.asarray(options["goal"], dtype=np.float64)
        self._n_steps = 0
        self._started = True
        self._mask = self._draw_mask()
        return self._obs(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("Call reset before using step method.")
        self._n_steps += 1
        try:
            a = int(action)
        except (TypeError, ValueError):
            a = -1
        valid = 0 <= a < self.n_slots and bool(self._mask[a])
        before = self.goal_distance()
        step_info: dict[str, Any] = {
            "primitive": "",
            "placement": "",
            "certificate": np.zeros(6),
            "primitive_feasible": valid,
            "invalid_action": not valid,
        }
        if valid:
            d = self._directions[a]
            self._pos = self._pos + self.step_size * d
            step_info.update(
                primitive="0|" + "".join(_sign(c) for c in d),
                placement=_PLACEMENTS[a],
                certificate=np.array([d[0], d[1], 0.0, 0.0, 0.0, 0.0]),
            )
            reward = _PROGRESS_GAIN * (before - self.goal_distance()) - _STEP_COST
        else:
            reward = -_INVALID_PENALTY
        success = self.goal_distance() <= self.goal_tolerance
        if success:
            reward += _SUCCESS_BONUS
        self._mask = self._draw_mask()
        info = self._info()
        info.update(step_info)
        return self._obs(), float(reward), bool(success), False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        size = 64
        img = np.full((size, size, 3), 255, dtype=np.uint8)

        def px(p: np.ndarray) -> tuple[int, int]:
            u = (p / self.arena + 1.0) / 2.0 * (size - 1)
            return int(round(u[0])), int(round((size - 1) - u[1]))

        if self.wall:
            x, _ = px(np.array([0.0, 0.0]))
            _, ytop = px(np.array([0.0, 0.5 * self.arena]))
            img[ytop:, max(x - 1, 0) : x + 1] = (120, 120, 120)
        gx, gy = px(self._goal)
        img[max(gy - 2, 0) : gy + 3, max(gx - 2, 0) : gx + 3] = (0, 170, 0)
        x, y = px(self._pos)
        img[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2] = (200, 0, 0)
        return img

    def close(self) -> None:
        self._states.clear()

    # -- env contract ----------------------------------------------------------------------
    def action_masks(self) -> np.ndarray:
        """Bool mask of the slots holding a feasible primitive now, shape ``(n_slots,)``."""
        return self._mask.copy()

    def goal_distance(self) -> float:
        """Distance from the point to the goal, m."""
        return float(np.linalg.norm(self._goal - self._pos))

    def save_state(self) -> int:
        """A token for the whole state (point, goal, step count, mask, RNG)."""
        token = self._next_token
        self._next_token += 1
        self._states[token] = {
            "pos": self._pos.copy(),
            "goal": self._goal.copy(),
            "mask": self._mask.copy(),
            "n_steps": self._n_steps,
            "rng": copy.deepcopy(self.np_random.bit_generator.state),
        }
        return token

    def restore_state(self, token: int) -> None:
        """Return to the state saved under ``token``."""
        if token not in self._states:
            raise KeyError(f"restore_state: unknown token {token}")
        s = self._states[token]
        self._pos = s["pos"].copy()
        self._goal = s["goal"].copy()
        self._mask = s["mask"].copy()
        self._n_steps = s["n_steps"]
        self.np_random.bit_generator.state = copy.deepcopy(s["rng"])
        self._started = True

    def remove_state(self, token: int) -> None:
        """Forget the state saved under ``token``."""
        self._states.pop(token, None)

    @property
    def n_saved_states(self) -> int:
        """Number of snapshots currently held (tests check agents free theirs)."""
        return len(self._states)

    # -- helpers ---------------------------------------------------------------------------
    def _draw_mask(self) -> np.ndarray:
        mask = self.np_random.random(self.n_slots) >= self.p_empty
        for i, d in enumerate(self._directions):
            new = self._pos + self.step_size * d
            if np.any(np.abs(new) > self.arena):
                mask[i] = False
            elif self.wall and _crosses_wall(self._pos, new, 0.5 * self.arena):
                mask[i] = False
        return mask

    def _obs(self) -> np.ndarray:
        rel = (self._goal - self._pos) / (2.0 * self.arena)
        obs = np.concatenate([self._pos / self.arena, rel, self._mask.astype(np.float64)])
        return np.clip(obs, -1.0, 1.0).astype(np.float32)

    def _info(self) -> dict[str, Any]:
        to_goal = self._goal - self._pos
        dist = float(np.linalg.norm(to_goal))
        unit = to_goal / dist if dist > 0 else np.zeros(2)
        progress = np.where(self._mask, self._directions @ unit, -np.inf).astype(np.float32)
        return {
            "action_mask": self._mask.copy(),
            "slot_progress": progress,
            "slot_names": self.slot_names,
            "goal_distance": dist,
            "is_success": dist <= self.goal_tolerance,
            "library_size": int(self._mask.sum()),
        }


def _sign(x: float) -> str:
    return "0" if abs(x) < 1e-9 else ("+" if x > 0 else "-")


def _crosses_wall(a: np.ndarray, b: np.ndarray, y_top: float) -> bool:
    """Whether the segment a→b crosses the wall ``x = 0, y < y_top``."""
    if (a[0] < 0) == (b[0] < 0):
        return False
    t = a[0] / (a[0] - b[0])
    y = a[1] + t * (b[1] - a[1])
    return bool(y < y_top)


if ENV_ID not in gym.registry:
    gym.register(ENV_ID, entry_point=FakeReachEnv, max_episode_steps=MAX_EPISODE_STEPS)
