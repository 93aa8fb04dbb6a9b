"""RetrieveBottle: tilt an object out of a corner to make room for a grasp, then lift (Fig. 17)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.pick_up_book import lowest_height
from amp_gym.envs.task import Motion, ObservationRow, Task
from amp_gym.errors import InvalidOption
from amp_gym.sim import BoxSpec, Layout, ObjectSpec, TableSpec, World
from amp_gym.sim.transforms import rotation_matrix
from amp_gym.types import FloatArray

__all__ = ["RetrieveBottleTask", "RetrieveBottleEnv"]

# Lateral friction of the wall and the obstacle (a rubber-lined shelf; Bullet multiplies it
# by the object's 1.0). It equals the fingertip-object friction (0.8 x 1.0), so a fingertip
# pressing the upright carton against the wall (or the obstacle) with a normal force f_n
# cannot slide it up: the finger's friction (<= 0.8 f_n) at best cancels the wall's
# (0.8 f_n) and nothing is left to carry the weight.
_ENV_FRICTION = 0.8
_SUCCESS_MARGIN = 0.01  # m: success once the lowest point is this close to lift_height


class RetrieveBottleTask(Task):
    """A tall object in the corner between a wall (+x) and an obstacle (+y) must be lifted."""

    name = "RetrieveBottle"
    shapes = ("box", "cylinder")
    placements = (
        "top",
        "top_edge-x",
        "top_edge+x",
        "side-x",
        "side-y",
        "side-x_high",
        "grasp_x",
        "grasp_y",
    )
    table_friction = 0.8
    options: Mapping[str, Any] = {
        "rotation_step": math.radians(15.0),  # rad per tilt
        "lift_step": 0.03,  # m per lift
        "lift_height": 0.06,  # m: the lowest point's target height above the table
        "randomize": {"mass": 0.25},  # the carton's mass x U(0.75, 1.25) per episode
    }

    @classmethod
    def check_options(cls, settings: Mapping[str, Any]) -> None:
        """Positive step sizes and lift height (``randomize`` is checked as a common option)."""
        for key in ("rotation_step", "lift_step", "lift_height"):
            value = settings[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
                raise InvalidOption(f"{key}: expected a positive number, got {value!r}")

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """A 6 x 6 x 15 cm carton, or the 7 x 15 cm bottle."""
        return (0.06, 0.06, 0.15) if shape == "box" else None

    def default_mass(self, shape: str) -> float | None:
        """0.3 kg."""
        return 0.3

    def _half_extents(self) -> FloatArray:
        shape = self.settings.get("object_shape") or self.shapes[0]
        size = self.settings.get("object_size") or self.default_size(shape)
        return np.asarray(ObjectSpec(shape=shape, size=size).geometry().extents) / 2.0

    def make_motions(self) -> tuple[Motion, ...]:
        """Tilts away from the wall and from the obstacle (about bottom edges), a lift."""
        a = float(self.settings["rotation_step"])
        hx, hy, hz = self._half_extents()
        return (
            Motion("tilt-x", angular=(0.0, -a, 0.0), pivot=(-hx, 0.0, -hz)),
            Motion("tilt-y", angular=(a, 0.0, 0.0), pivot=(0.0, -hy, -hz)),
            Motion("lift", linear=(0.0, 0.0, float(self.settings["lift_step"])), frame="world"),
        )

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The object flush in the corner of a wall (+x side) and a box (+y side)."""
        hx, hy, _ = np.asarray(obj.geometry().extents) / 2.0
        wall = BoxSpec(
            "wall", (0.02, 0.4, 0.25), (hx + 0.01, 0.0, 0.125), lateral_friction=_ENV_FRICTION
        )
        obstacle = BoxSpec(
            "obstacle",
            (0.10, 0.06, 0.12),
            (hx - 0.05, hy + 0.03, 0.06),
            lateral_friction=_ENV_FRICTION,
        )
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            boxes=(wall, obstacle),
            fingertips=tuple(fingertips),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Upright, flush in the corner; goal: its lowest point ``lift_height`` up."""
        h = world.object_geometry.half_height
        world.set_object_pose([0.0, 0.0, h], [0.0, 0.0, 0.0, 1.0])
        self.goal = {
            "position": np.array([0.0, 0.0, h + float(self.settings["lift_height"])]),
            "quaternion": np.array([0.0, 0.0, 0.0, 1.0]),
        }

    def goal_distance(self, world: World) -> float:
        """How far (m) the lowest point is below ``lift_height``."""
        return max(0.0, float(self.settings["lift_height"]) - lowest_height(world))

    def desired_twist(self, world: World) -> FloatArray:
        """Straight up (world +z) by the lift still to do, object frame."""
        R = rotation_matrix(world.object_pose()[1])
        up = max(self.goal_distance(world), 0.01)
        return np.concatenate([R.T @ np.array([0.0, 0.0, up]), np.zeros(3)])

    def is_success(self, world: World) -> bool:
        """Lowest point within 1 cm of ``lift_height``, no environment contact, held."""
        if self.goal_distance(world) > _SUCCESS_MARGIN or world.environment_contacts():
            return False
        return bool(world.hand_contacts())

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """Height and tilt."""
        return (
            ObservationRow("lowest point above the table top", -1.0, 1.0, "m"),
            ObservationRow("tilt of the object's z axis from vertical", 0.0, math.pi, "rad"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Lowest height (m) and tilt (rad)."""
        R = rotation_matrix(world.object_pose()[1])
        return np.array([lowest_height(world), math.acos(float(np.clip(R[2, 2], -1.0, 1.0)))])

    def camera(self) -> dict[str, Any]:
        """From the open side of the corner."""
        return {"distance": 0.55, "yaw": -135.0, "pitch": -25.0, "target": (0.0, 0.0, 0.07)}


class RetrieveBottleEnv(PrimitiveEnv):
    """Retrieve an object from a corner: tilt it to make room for a grasp, then lift (Fig. 17).

    ## Description
    A 6 x 6 x 15 cm carton (0.3 kg nominal; ``object_shape="cylinder"``: a 7 cm x 15 cm
    bottle) stands flush in the corner between a wall on its +x side and a 12 cm high
    box on its +y side: no fingertip fits behind it, so neither grasp (across x or y) is
    free, and no single fingertip can slide it straight up -- the wall and the box have
    the fingertips' friction (0.8), so pressing the upright carton against either and
    pushing it up is infeasible (the finger's friction at most cancels the wall's; AMP
    finds no such primitive). What is left is the paper's strategy: pivot the carton out of the corner
    (a finger pressing on its top drags the top away from the wall or the box about a
    bottom edge, or a finger high on its -x side wedges it against the wall), which opens
    room for the fingertips; once a grasp is free, it lifts the carton. Which pivots work,
    how far, and whether the carton stays tilted when the finger lets go is physics: a
    finger keeps holding when the carton could not rest on the environment alone
    (the env's quasi-static rule; the release slot lets go), and a pose that only a finger holds can leave no feasible slot at
    all. Table friction 0.8 (a pivot edge sticks).

    ## Action Space
    ``Discrete(25)``: slot ``i = 3 p + m`` pairs placement ``p`` of (``top``,
    ``top_edge-x``, ``top_edge+x``, ``side-x``, ``side-y``, ``side-x_high``, ``grasp_x``,
    ``grasp_y``) with motion ``m`` of (``tilt-x``: rotate 15° about the bottom -x edge,
    top away from the wall; ``tilt-y``: 15° about the bottom -y edge, away from the box;
    ``lift``: 3 cm along world +z).

    The last slot, ``24`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (219,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`,
    then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | height of the lowest point above the table | -1 | 1 | m |
    | 18 | tilt of the object's z axis from vertical | 0 | π | rad |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit certificate ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(certificate, twist to the goal) | -1 | 1 | 1 |

    Slot 24 (release): mask bit = fingertips hold the object; certificate and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up); ``goal_distance = max(0, lift_height - lowest
    point height)`` (m), ``lift_height`` = 6 cm: tilting earns nothing by itself.

    ## Starting State
    Upright, flush against the wall and the box, at rest; the carton's mass is drawn per
    episode, nominal x U(0.75, 1.25) (the ``randomize`` option's default here;
    ``randomize=None`` makes the start deterministic).

    ## Episode End
    Terminated: success (the lowest point within 1 cm of ``lift_height``, i.e. >= 5 cm
    above the table -- two lifts --, touching nothing but the fingertips); fell off;
    diverged. Truncated: after 20 steps.

    ## Arguments
    :data:`~amp_gym.envs.base.COMMON_OPTIONS` (``object_shape`` ``"box"`` or
    ``"cylinder"``; ``randomize`` defaults to ``{"mass": 0.25}``) plus ``rotation_step``
    (rad), ``lift_step`` (m) and ``lift_height`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v0: first version (flush start, wall and box friction 0.8, 6 cm lift, mass drawn
      per episode).
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(RetrieveBottleTask, render_mode=render_mode, **options)
