"""Low-level control baseline: fingertip velocities at 10 Hz over a task's world.

:class:`LowLevelEnv` takes any :class:`~amp_gym.envs.task.Task` and keeps the AMP env's
world, variation, observation, reward, termination, info keys and snapshots, with a
``Box`` action of fingertip velocities held for :data:`SUBSTEPS_PER_ACTION` physics steps
(240 Hz physics, 10 Hz control) in place of primitive slots; the reward is the AMP env's
function of the same ``goal_distance``, dense because every 0.1 s step counts its change.
No AMP runs (docs/simulation.md#baselines).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.handwritten import read_nominal_fills, task_class
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.slots import SlotFill
from amp_gym.envs.task import Task
from amp_gym.errors import SceneError, SimulationError
from amp_gym.scene import Scene
from amp_gym.sim import Layout, Placement, World
from amp_gym.types import FloatArray

__all__ = ["LOW_LEVEL", "MAX_SPEED", "SUBSTEPS_PER_ACTION", "LowLevelEnv", "start_fingertips"]

#: ``info["primitive"]`` of a low-level step.
LOW_LEVEL = "low-level"
#: m/s: fingertip speed per axis at action ±1.
MAX_SPEED = 0.2
#: Physics steps per env step: 24 at 240 Hz, so a 10 Hz control rate (0.1 s per step).
SUBSTEPS_PER_ACTION = 24
_START_STANDOFF = 0.02  # m: the fingertips start this far out of their start placement
_MAX_LEAD = 0.01  # m: a target never runs further ahead of its fingertip than this
#: m: fingertip targets stay within this of the object's start in x and y, and below its
#: start height plus this (above the table top).
_WORKSPACE = 0.3


def start_fingertips(world: World, placements: list[Placement], standoff: float) -> FloatArray:
    """Where the fingertips start an episode: out of the first placement that uses them all.

    The first of ``placements`` with one finger per fingertip, ``standoff`` out along
    its normals; without one, one fingertip per one-finger placement in order; any
    fingertip left over starts ``standoff`` above the object's top (its origin's height
    plus its half height), 3 cm apart in y.

    Args:
        world: The world, object at its start pose.
        placements: Candidates (object frame), e.g. the free placements of the slots.
        standoff: Gap (m) between each fingertip sphere and the object surface.

    Returns:
        Fingertip centres, shape (n_fingertips, 3), world frame (m).
    """
    n = world.n_fingertips
    for placement in placements:
        if placement.n_fingers == n:
            return world.placement_targets(placement, standoff)
    starts = [world.placement_targets(p, standoff)[0] for p in placements if p.n_fingers == 1][:n]
    position = world.object_pose()[0]
    top = float(position[2] + world.object_geometry.half_height)
    for j in range(len(starts), n):
        starts.append(
            np.array([position[0], position[1] + 0.03 * j, top + world.fingertip_radius(j)])
            + np.array([0.0, 0.0, standoff])
        )
    return np.array(starts)


class LowLevelEnv(PrimitiveEnv):
    """A task with fingertip-velocity actions at 10 Hz: the low-level control baseline.

    ## Description
    The task's world, variation and goal (as ``amp_gym/<Task>-v1``). The agent drives
    the fingertips directly: each step holds a velocity per fingertip for
    :data:`SUBSTEPS_PER_ACTION` = 24 physics steps of 1/240 s, a **10 Hz** control rate;
    each physics step moves the fingertip's target by ``v dt``, at most ``_MAX_LEAD`` =
    1 cm ahead of the fingertip (a blocked fingertip presses with its force limit, its
    target does not wind up) and inside a workspace of ±30 cm (x, y) around the
    object's start, from the table top (z = 0) to 30 cm above the object's start. No
    settling and no AMP: the physics runs only during the step's 0.1 s.

    ## Action Space
    ``Box(-1, 1, (3 n_fingertips,), float32)`` (``Box(6)`` for two fingertips): fingertip
    ``j``'s velocity is ``MAX_SPEED × action[3j:3j+3]`` (``MAX_SPEED`` = 0.2 m/s per axis),
    world frame. Values outside [-1, 1] are clipped; a wrong shape or a non-finite value
    raises ``gymnasium.error.InvalidAction`` before any physics.

    ## Observation Space
    The AMP env's rows (the task's docstring table; slot rows as the hand-written env
    fills them, :class:`~amp_gym.envs.handwritten.HandWrittenEnv`), then per fingertip
    ``j``, 3 rows: its centre minus the object position, world frame, m, in [-1, 1].

    ## Rewards
    The AMP env's: ``10 × (goal_distance before - after)`` (per metre) ``+ 10`` on success
    ``- 0.01`` per step, ``- 1`` for a physics blow-up (the task's ``goal_distance``).

    ## Starting State
    The task's (variation by default). The fingertips start 2 cm out of the first free
    placement of the slots' groups that uses both (:func:`start_fingertips`).

    ## Episode End
    Terminated on the task's success or failure, or a diverged simulation. Truncated
    after ``amp_gym.LOW_LEVEL_EPISODE_STEPS`` = 150 steps (15 s).

    ## Info
    The AMP env's keys; ``primitive`` is ``"low-level"``, ``placement`` ``""``,
    ``certificate`` zeros, ``primitive_feasible`` True, ``invalid_action`` False,
    ``plan_knots`` 0, ``library_size`` 0; ``action_mask`` and ``slot_progress`` are the
    hand-written env's (informational: the action is not a slot).

    ## Arguments
    ``gym.make("amp_gym/<Task>LowLevel-v1", **options)`` with the task's options.

    ## Version History
    * v1: first version (over the v1 tasks).

    Args:
        task: The task: its class or ``"module:Class"``
            (:func:`~amp_gym.envs.handwritten.task_class`).
        render_mode: As the AMP env's.
        world_factory: Builds the world from a layout (default :class:`~amp_gym.sim.World`).
        **options: The task's options.

    Raises:
        InvalidOption: A bad task, an unknown option or a bad value.
    """

    def __init__(
        self,
        task: str | type[Task],
        render_mode: str | None = None,
        *,
        world_factory: Callable[[Layout], World] = World,
        **options: Any,
    ) -> None:
        super().__init__(
            task_class(task), render_mode=render_mode, world_factory=world_factory, **options
        )
        n = self.world.n_fingertips
        self.action_space = spaces.Box(-1.0, 1.0, (3 * n,), dtype=np.float32)
        #: The rows after the AMP env's observation: fingertip centres relative to the object.
        self.fingertip_rows = tuple(
            ObservationRow(f"fingertip {j} centre - object position, {a}", -1.0, 1.0, "world, m")
            for j in range(n)
            for a in "xyz"
        )
        layout = self.observation_layout
        self.observation_space = spaces.Box(
            np.concatenate([layout.low, [r.low for r in self.fingertip_rows]]).astype(np.float32),
            np.concatenate([layout.high, [r.high for r in self.fingertip_rows]]).astype(np.float32),
            dtype=np.float32,
        )
        #: Control rate (Hz): one action per ``SUBSTEPS_PER_ACTION`` physics steps.
        self.control_hz = 1.0 / (SUBSTEPS_PER_ACTION * self.world.timestep)
        self._workspace = (np.full(3, -np.inf), np.full(3, np.inf))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """The AMP env's reset, then the fingertips at their start (:func:`start_fingertips`).

        Raises:
            InvalidOption: Non-empty ``options``.
        """
        super().reset(seed=seed, options=options)
        world = self.world
        groups = dict.fromkeys(slot.group for slot in self.slots)
        wanted = [p for p in world.candidate_placements() if any(g.contains(p) for g in groups)]
        starts = start_fingertips(world, list(world.free_placements(wanted)), _START_STANDOFF)
        for j, start in enumerate(starts):
            world.teleport_fingertip(j, start)
        x, y, z = world.object_pose()[0]
        self._workspace = (
            np.array([x - _WORKSPACE, y - _WORKSPACE, 0.0]),  # z: the table top
            np.array([x + _WORKSPACE, y + _WORKSPACE, z + _WORKSPACE]),
        )
        self._refresh()
        self._recorder.clear()  # the reset's frame showed the fingertips parked
        self._record_final_frame()
        return self._obs.copy(), self._public_info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold the fingertip velocities for 0.1 s of physics, then score the state.

        Raises:
            gymnasium.error.ResetNeeded: ``step`` before the first ``reset``.
            gymnasium.error.InvalidAction: Wrong shape or a non-finite value (nothing ran).
        """
        if self._fills is None:
            raise gym.error.ResetNeeded("Call reset before using step method.")
        velocities = self._velocities(action)
        t0 = time.perf_counter()
        self._n_steps += 1
        self._recorder.clear()
        step_info: dict[str, Any] = {
            "primitive": LOW_LEVEL,
            "placement": "",
            "certificate": np.zeros(6),
            "primitive_feasible": True,
            "invalid_action": False,
            "diverged": False,
            "plan_knots": 0,
            "execution_error": "",
            "n_planning_errors": self.n_planning_errors,
        }
        world, hook = self.world, self._frame_hook()
        low, high = self._workspace
        try:
            for _ in range(SUBSTEPS_PER_ACTION):
                for j, v in enumerate(velocities):
                    target = world.fingertip_target(j) + v * world.timestep
                    lead = target - world.fingertip_position(j)
                    size = float(np.linalg.norm(lead))
                    if size > _MAX_LEAD:
                        target = target - lead * (1.0 - _MAX_LEAD / size)
                    world.move_fingertip(j, np.clip(target, low, high))
                world.step(1)
                if hook is not None:
                    hook()
            t1 = time.perf_counter()
            self._refresh()
            timing = {"physics": 1e3 * (t1 - t0)}
        except (SimulationError, SceneError) as exc:
            step_info["diverged"] = True
            step_info["execution_error"] = str(exc).splitlines()[0]
            timing = {}
        return self._finish_step(step_info, timing, t0)

    def _velocities(self, action: Any) -> FloatArray:
        """Fingertip velocities, shape (n_fingertips, 3), world (m/s), from an action."""
        shape = self.action_space.shape
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise gym.error.InvalidAction(
                f"action: expected a float array of shape {shape}, got {action!r}"
            ) from None
        if a.shape != shape:
            raise gym.error.InvalidAction(f"action: expected shape {shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = np.flatnonzero(~np.isfinite(a)).tolist()
            raise gym.error.InvalidAction(f"action: non-finite values at indices {bad}")
        return MAX_SPEED * np.clip(a, -1.0, 1.0).reshape(-1, 3)

    def _fill_slots(
        self, free: list[Placement], goal_twist: FloatArray
    ) -> tuple[Scene, list[SlotFill], int, dict[str, float]]:
        return read_nominal_fills(self, free, goal_twist)

    def _observation(self, scene: Scene, goal_twist: FloatArray) -> np.ndarray:
        world = self.world
        position = world.object_pose()[0]
        tips = np.array([world.fingertip_position(j) - position for j in range(world.n_fingertips)])
        return np.concatenate(
            [
                super()._observation(scene, goal_twist),
                np.clip(tips.reshape(-1), -1.0, 1.0).astype(np.float32),
            ]
        )
