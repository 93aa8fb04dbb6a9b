"""PickUpBook: slide a thin book to overhang the table edge, pinch it and lift it (Fig. 16)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.task import Motion, ObservationRow, Task, rotation_vector
from amp_gym.errors import InvalidOption
from amp_gym.sim import Layout, ObjectSpec, TableSpec, World
from amp_gym.sim.transforms import rotation_matrix
from amp_gym.types import FloatArray

__all__ = ["PickUpBookTask", "PickUpBookEnv", "lowest_height"]

_TABLE_HALF = 0.4  # m: the table's +x edge is at world x = 0.4 (0.8 m table)
_HELD_CLEARANCE = 0.02  # m: the book's lowest point above the table top to count as held
#: N: force limit of each fingertip. Holding the flat book in the pinch (7.5 cm from its
#: centre of mass, fingers 3 cm apart) takes a friction couple of 5 mg = 19.6 N, i.e.
#: about 17 N on the top finger and 21 N under it with the 4-sided friction cone
#: (μ = 0.8): the common 20 N default is just short, so no pure lift is feasible.
_FINGERTIP_MAX_FORCE = 25.0


def lowest_height(world: World) -> float:
    """Height (m) of the object's lowest point above the table top (world z)."""
    position, quaternion = world.object_pose()
    R = rotation_matrix(quaternion)
    points = world.object_geometry.support(R.T @ np.array([0.0, 0.0, -1.0]), 0.0).points
    return float((points @ R.T + position)[:, 2].min())


class PickUpBookTask(Task):
    """A 20 x 15 x 3 cm book must end up held above the table."""

    name = "PickUpBook"
    shapes = ("book",)
    placements = ("top", "top_edge-x", "top_edge+x", "side-x", "bottom_edge+x", "pinch+x")
    table_friction = 0.3
    options: Mapping[str, Any] = {
        "translation_step": 0.025,  # m per slide
        "lift_step": 0.03,  # m per lift
        "start_x_range": (0.20, 0.26),  # m: the book's initial centre x (uniform)
        "fingertip_max_force": _FINGERTIP_MAX_FORCE,  # N: overrides the common 20 N
    }

    @classmethod
    def check_options(cls, settings: Mapping[str, Any]) -> None:
        """Positive steps; a start range inside the table."""
        for key in ("translation_step", "lift_step"):
            value = settings[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
                raise InvalidOption(f"{key}: expected a positive number, got {value!r}")
        lo, hi = settings["start_x_range"]
        if not -0.3 <= lo <= hi <= 0.3:
            raise InvalidOption(
                f"start_x_range: expected -0.3 <= low <= high <= 0.3 (m), got {(lo, hi)!r}"
            )

    def make_motions(self) -> tuple[Motion, ...]:
        """Slides along the book's ±x and a lift along world +z off the table.

        The lift is ``separating``: only a primitive that breaks every table contact fills
        it, so a lever that keeps an edge or a corner on the table never stands in for it.
        """
        d = float(self.settings["translation_step"])
        h = float(self.settings["lift_step"])
        return (
            Motion("+x", linear=(d, 0.0, 0.0)),
            Motion("-x", linear=(-d, 0.0, 0.0)),
            Motion("lift", linear=(0.0, 0.0, h), frame="world", separating=True),
        )

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The book on the table, its long axis towards the table's +x edge."""
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            fingertips=tuple(fingertips),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Book flat at x uniform in ``start_x_range``, y in ±3 cm; goal held above the edge."""
        lo, hi = self.settings["start_x_range"]
        x = float(rng.uniform(lo, hi))
        y = float(rng.uniform(-0.03, 0.03))
        h = world.object_geometry.half_height
        world.set_object_pose([x, y, h], [0.0, 0.0, 0.0, 1.0])
        half_length = float(world.object_geometry.extents[0]) / 2.0
        goal_x = _TABLE_HALF - half_length + 0.065  # overhang: room under the +x edge
        goal_z = h + 0.03
        self.goal = {
            "position": np.array([goal_x, y, goal_z]),
            "quaternion": np.array([0.0, 0.0, 0.0, 1.0]),
        }

    def goal_distance(self, world: World) -> float:
        """``‖Δp‖ + ℓ |Δθ|`` (m): the centre's distance to the goal plus ℓ times the angle.

        ``Δθ`` is the rotation (rad) from the book's orientation to the goal's (flat), so a
        book levered up with an edge or a corner still on the table is not at the goal;
        ℓ is :attr:`length_scale` (the ``length_scale`` option, 5 cm).
        """
        position, quaternion = world.object_pose()
        turn = rotation_vector(quaternion, self.goal["quaternion"])
        error = float(np.linalg.norm(self.goal["position"] - position))
        return error + self.length_scale * float(np.linalg.norm(turn))

    def desired_twist(self, world: World) -> FloatArray:
        """Translation and rotation to the goal pose, object frame (m, rad)."""
        position, quaternion = world.object_pose()
        R = rotation_matrix(quaternion)
        turn = rotation_vector(quaternion, self.goal["quaternion"])
        return np.concatenate([R.T @ (self.goal["position"] - position), R.T @ turn])

    def is_success(self, world: World) -> bool:
        """Lowest point >= 2 cm above the table, no environment contact, a fingertip on it."""
        if lowest_height(world) < _HELD_CLEARANCE:
            return False
        if world.environment_contacts():
            return False
        return bool(world.hand_contacts())

    def is_failure(self, world: World) -> bool:
        """The book fell off the table (its centre below the table top)."""
        return bool(world.object_pose()[0][2] < 0.0)

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """Overhang and height."""
        return (
            ObservationRow("overhang: book's +x end beyond the table edge", -1.0, 1.0, "m"),
            ObservationRow("lowest point above the table top", -1.0, 1.0, "m"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Overhang (m) and lowest height (m)."""
        position, quaternion = world.object_pose()
        R = rotation_matrix(quaternion)
        end = position + R @ np.array([float(world.object_geometry.extents[0]) / 2.0, 0, 0])
        return np.array([end[0] - _TABLE_HALF, lowest_height(world)])

    def camera(self) -> dict[str, Any]:
        """At the table's +x edge, from the side."""
        return {"distance": 0.6, "yaw": 60.0, "pitch": -25.0, "target": (0.33, 0.0, 0.0)}


class PickUpBookEnv(PrimitiveEnv):
    """Pick up a thin book: slide it over the table edge, pinch it there and lift (Fig. 16).

    ## Description
    A 20 x 15 x 3 cm book (0.4 kg) lies flat on a table (friction 0.3); it is too thin to
    grasp from its sides. The library offers press-pulls (a fingertip pressing on the top
    slides it), pushes from its -x side, and -- once the +x end overhangs the table edge
    so that a fingertip fits under it -- a pinch of the +x edge (one finger on top, one
    underneath) that can lift it. The fingertips' force limit defaults to 25 N here:
    holding the flat book by that edge takes about 21 N on the lower finger (a friction
    couple against the book's weight 7.5 cm away, 4-sided friction cone), so with the
    common 20 N no pure lift is feasible. After a lift the fingers keep holding (the book
    cannot rest on the table alone from there).

    ## Action Space
    ``Discrete(19)``: slot ``i = 3 p + m`` pairs placement ``p`` of (``top``,
    ``top_edge-x``, ``top_edge+x``, ``side-x``, ``bottom_edge+x``, ``pinch+x``) with motion
    ``m`` of (``+x``, ``-x``: slide 2.5 cm along the book's x axis; ``lift``: 3 cm along
    world +z). ``bottom_edge+x`` and ``pinch+x`` are masked until the overhang frees them.
    A ``lift`` slot holds only a primitive that separates the book from the table at
    every contact (``Motion.separating``): a lever that keeps an edge or a corner down
    never fills it.

    The last slot, ``18`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (171,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`,
    then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | overhang: the book's +x end beyond the table edge | -1 | 1 | m |
    | 18 | height of the book's lowest point above the table | -1 | 1 | m |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit certificate ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(certificate, twist to the goal) | -1 | 1 | 1 |

    Slot 18 (release): mask bit = fingertips hold the object; certificate and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up); ``goal_distance`` is the distance (m) from the
    book's centre to the goal (6.5 cm of overhang, 3 cm up) plus ℓ = 5 cm times the angle
    (rad) between the book's orientation and the goal's (flat).

    ## Starting State
    Flat, centre x uniform in ``start_x_range`` = [0.20, 0.26] m (the edge is at 0.4 m),
    y uniform in ±3 cm, yaw 0.

    ## Episode End
    Terminated: success (the book's lowest point >= 2 cm above the table, no contact
    with the table, held by a fingertip); the book fell off; the physics diverged.
    Truncated: after 30 steps.

    ## Arguments
    :data:`~amp_gym.envs.base.COMMON_OPTIONS` (``fingertip_max_force`` defaults to 25 N)
    plus ``translation_step`` (m), ``lift_step`` (m), ``start_x_range`` ((low, high), m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v0: first version; before release: ``lift`` slots take only primitives that clear
      the table, ``goal_distance`` counts the angle to the goal, fingertips 25 N.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(PickUpBookTask, render_mode=render_mode, **options)
