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

_GAP = 0.001  # m between the object and the wall / the obstacle at the start
_LIFT_GOAL = 0.03  # m: the lowest point's target height above the table
_HELD_CLEARANCE = 0.02  # m: lowest point above the table to count as lifted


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
    }

    @classmethod
    def check_options(cls, settings: Mapping[str, Any]) -> None:
        """Positive step sizes."""
        for key in cls.options:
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
        """The object in the corner of a wall (+x side) and a box (+y side)."""
        hx, hy, _ = np.asarray(obj.geometry().extents) / 2.0
        wall = BoxSpec(
            "wall", (0.02, 0.4, 0.25), (hx + _GAP + 0.01, 0.0, 0.125), lateral_friction=0.3
        )
        obstacle = BoxSpec(
            "obstacle",
            (0.10, 0.06, 0.12),
            (hx - 0.05, hy + _GAP + 0.03, 0.06),
            lateral_friction=0.3,
        )
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            boxes=(wall, obstacle),
            fingertips=tuple(fingertips),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Upright in the corner (the layout's pose); goal: lifted 3 cm (+ a little)."""
        h = world.object_geometry.half_height
        world.set_object_pose([0.0, 0.0, h], [0.0, 0.0, 0.0, 1.0])
        self.goal = {
            "position": np.array([0.0, 0.0, h + _LIFT_GOAL + 0.01]),
            "quaternion": np.array([0.0, 0.0, 0.0, 1.0]),
        }

    def goal_distance(self, world: World) -> float:
        """How far (m) the lowest point is below the lift target."""
        return max(0.0, _LIFT_GOAL - lowest_height(world))

    def desired_twist(self, world: World) -> FloatArray:
        """Straight up (world +z) by the lift still to do, object frame."""
        R = rotation_matrix(world.object_pose()[1])
        up = max(self.goal_distance(world), 0.01)
        return np.concatenate([R.T @ np.array([0.0, 0.0, up]), np.zeros(3)])

    def is_success(self, world: World) -> bool:
        """Lowest point >= 2 cm up, no environment contact, held by the fingertips."""
        if lowest_height(world) < _HELD_CLEARANCE or world.environment_contacts():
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
    A 6 x 6 x 15 cm carton (0.3 kg; ``object_shape="cylinder"``: a 7 cm x 15 cm bottle)
    stands in the corner between a wall on its +x side and a 12 cm high box on its +y
    side, 1 mm from each: no fingertip fits between, so neither grasp (across x or y)
    is free. Tilting it away from the wall about its bottom -x edge (a finger on its top
    or high on its -x side) opens room behind it; then a grasp across x can lift it.
    Table friction 0.8 (the pivot edge sticks); wall and box 0.3.

    ## Action Space
    ``Discrete(24)``: slot ``i = 3 p + m`` pairs placement ``p`` of (``top``,
    ``top_edge-x``, ``top_edge+x``, ``side-x``, ``side-y``, ``side-x_high``, ``grasp_x``,
    ``grasp_y``) with motion ``m`` of (``tilt-x``: rotate 15° about the bottom -x edge,
    top away from the wall; ``tilt-y``: 15° about the bottom -y edge, away from the box;
    ``lift``: 3 cm along world +z).

    ## Observation Space
    ``Box(float32, (211,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`,
    then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | height of the lowest point above the table | -1 | 1 | m |
    | 18 | tilt of the object's z axis from vertical | 0 | π | rad |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit certificate ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(certificate, twist to the goal) | -1 | 1 | 1 |

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up); ``goal_distance = max(0, 3 cm - lowest
    point height)`` (m): tilting earns nothing by itself.

    ## Starting State
    Upright in the corner, at rest (deterministic).

    ## Episode End
    Terminated: success (lowest point >= 2 cm above the table, touching nothing but the
    fingertips); fell off; diverged. Truncated: after 20 steps.

    ## Arguments
    :data:`~amp_gym.envs.base.COMMON_OPTIONS` (``object_shape`` ``"box"`` or
    ``"cylinder"``) plus ``rotation_step`` (rad) and ``lift_step`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v0: first version.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(RetrieveBottleTask, render_mode=render_mode, **options)
