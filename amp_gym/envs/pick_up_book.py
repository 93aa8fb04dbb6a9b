"""PickUpBook: slide a thin book to overhang the table edge, pinch it and lift it (Fig. 16)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, option, positive, positive_number
from amp_gym.envs.task import Motion, Task, rotation_vector
from amp_gym.envs.variation import Range, object_variation
from amp_gym.sim import PlacementGroup, World
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["PickUpBookTask", "PickUpBookEnv", "PickUpBookOptions", "lowest_height"]

_TABLE_HALF = 0.4  # m: the table's +x edge is at world x = 0.4 (0.8 m table)
_HELD_CLEARANCE = 0.02  # m: the book's lowest point above the table top to count as held
# (a pinch of point fingertips on force-limited constraints lets the lifted book sag by ~4°
# once it has settled, so a lift must raise it by more than this clearance: lift_step 4 cm)
_GOAL_OVERHANG = 0.065  # m: the goal centre is this far past "+x end at the table edge"
_GOAL_RISE = 0.03  # m: the goal centre is this far above the resting height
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


@dataclass(frozen=True, kw_only=True)
class PickUpBookOptions(CommonOptions):
    """PickUpBook's options: the common ones (a higher fingertip force limit) and its own.

    Attributes:
        fingertip_max_force: N: 25 here, over the common 20 (see ``_FINGERTIP_MAX_FORCE``).
        translation_step: m per slide.
        lift_step: m per lift: the held book sags a few degrees in the pinch (see
            ``_HELD_CLEARANCE``).
    """

    fingertip_max_force: float = option(_FINGERTIP_MAX_FORCE, positive)
    translation_step: float = option(0.025, positive_number)
    lift_step: float = option(0.04, positive_number)


class PickUpBookTask(Task):
    """A 20 x 15 x 3 cm book must end up held above the table."""

    name = "PickUpBook"
    shapes = ("book",)
    placements = (
        PlacementGroup("top", ("face-centre",), faces=("+z",)),
        PlacementGroup("top_edge", ("face-edge",), faces=("+z",), toward=("+x", "-x")),
        PlacementGroup("side", ("face-centre",), faces=("+x", "-x")),
        PlacementGroup("under", ("face-edge",), faces=("-z",), toward=("+x", "-x")),
        PlacementGroup("pinch", ("pinch",), faces=("+z",), toward=("+x", "-x")),
    )
    table_friction = 0.3
    options_class = PickUpBookOptions
    options: PickUpBookOptions
    # The pinch that lifts the book needs about 21 N of its 25 N at the nominal book
    # (see _FINGERTIP_MAX_FORCE): the force grows with the mass and the length (the
    # lever, up to 1.13 x at 22 cm) and falls with the finger friction and the thickness
    # (the couple's arm), so the draws keep mass <= 0.9 x nominal, thickness and the
    # fingertip-book friction >= nominal: every drawn book can be lifted within 25 N. The
    # book is never shorter than nominal: the slides are 2.5 cm, so the overhang can
    # overshoot the goal's 6.5 cm by up to 2.5 cm, which tips a book shorter than 2 x 9 cm.
    # The yaw varies by ±0.15 rad: with a yawed book the executor cuts the pinch lift
    # after 3-4 of its 6 knots (the lowest point rises ~1 cm, short of the 2 cm to count as
    # held), so a yawed book needs more slides, releases and a second lift, and the plans
    # differ; at ±0.3 rad greedy fails a third of the seeds (lift, release, repeat).
    variation = {
        # mass 0.24-0.36 kg; length 20-22 cm, width 12.75-17.25 cm, thickness 3-3.9 cm;
        # table 0.24-0.36, fingertips 0.8-0.96
        **object_variation(
            mass=(0.6, 0.9),
            size_x=(1.0, 1.1),
            size_y=(0.85, 1.15),
            size_z=(1.0, 1.3),
            object_friction=(1.0, 1.1),
            table_friction=(0.8, 1.2),
            fingertip_friction=(1.0, 1.2),
        ),
        # from 5 to 13 slides of 2.5 cm to the goal's overhang
        "x": Range(0.05, 0.26, "m", "start x of the book centre", 0.23, (-0.1, 0.28)),
        "y": Range(-0.03, 0.03, "m", "start y of the book centre", 0.0, (-0.2, 0.2)),
        "yaw": Range(-0.15, 0.15, "rad", "start yaw of the book", 0.0, (-0.4, 0.4)),
        # which end faces the table edge: the book turned by π (its -x end towards the
        # edge) half of the time, so the mirror slots (``-x`` slides, the ``-x`` pinch)
        # solve those problems
        "end": Range(
            0.0,
            1.0,
            "1",
            "end facing the table edge: +x below 0.5, else -x (the book turned by π)",
            0.0,
            (0.0, 1.0),
        ),
    }
    def make_motions(self) -> tuple[Motion, ...]:
        """Slides along the book's ±x and a lift along world +z off the table.

        The lift is ``separating``: only a primitive that breaks every table contact fills
        it, so a lever that keeps an edge or a corner on the table never stands in for it.
        """
        d = float(self.options.translation_step)
        h = float(self.options.lift_step)
        return (
            Motion("+x", linear=(d, 0.0, 0.0)),
            Motion("-x", linear=(-d, 0.0, 0.0)),
            Motion("lift", linear=(0.0, 0.0, h), frame="world", separating=True),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Book flat at the drawn pose; goal: slid along its x axis to overhang, held up.

        The book's yaw is ``yaw``, plus π when ``end`` >= 0.5 (its -x end then faces the
        table's +x edge). The goal keeps the start yaw; its centre is on the book's x axis
        through the start centre, at world x ``0.4 - half length + 6.5 cm`` (6.5 cm of
        overhang: room under the end facing the edge), 3 cm above the resting height.
        """
        p = self.parameters
        h = world.object_geometry.half_height
        yaw = p["yaw"] + (math.pi if p["end"] >= 0.5 else 0.0)
        q = yaw_quaternion(yaw)
        world.set_object_pose([p["x"], p["y"], h], q)
        half_length = float(world.object_geometry.extents[0]) / 2.0
        goal_x = _TABLE_HALF - half_length + _GOAL_OVERHANG
        slide = (goal_x - p["x"]) / math.cos(yaw)  # along the book's x axis (signed)
        self.goal = {
            "position": np.array([goal_x, p["y"] + slide * math.sin(yaw), h + _GOAL_RISE]),
            "quaternion": q,
        }

    def goal_distance(self, world: World) -> float:
        """``‖Δp‖ + ℓ |Δθ|`` (m): the centre's distance to the goal plus ℓ times the angle.

        ``Δθ`` is the rotation (rad) from the book's orientation to the goal's (flat), so a
        book levered up with an edge or a corner still on the table is not at the goal;
        ℓ is :attr:`length_scale` (5 cm).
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

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """Overhang and height."""
        return (
            ObservationRow("overhang: book's end beyond the table edge", -1.0, 1.0, "m"),
            ObservationRow("lowest point above the table top", -1.0, 1.0, "m"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Overhang (m) of the book's end nearer the table edge, and lowest height (m)."""
        position, quaternion = world.object_pose()
        R = rotation_matrix(quaternion)
        half = float(world.object_geometry.extents[0]) / 2.0
        end_x = max(float((position + R @ np.array([s * half, 0.0, 0.0]))[0]) for s in (1, -1))
        return np.array([end_x - _TABLE_HALF, lowest_height(world)])

    def camera(self) -> dict[str, Any]:
        """At the table's +x edge, from the side."""
        return {"distance": 0.6, "yaw": 60.0, "pitch": -25.0, "target": (0.33, 0.0, 0.0)}


class PickUpBookEnv(PrimitiveEnv):
    """Pick up a thin book: slide it over the table edge, pinch it there and lift (Fig. 16).

    ## Description
    A book (nominal 20 x 15 x 3 cm, 0.4 kg; drawn per episode, see Starting State) lies
    flat on a table (friction 0.3 nominal), one end (its +x or, turned by π, its -x end)
    towards the table's edge; it is too thin to
    grasp from its sides. The library offers press-pulls (a fingertip pressing on the top
    slides it), pushes from its far side, and -- once the near end overhangs the table
    edge so that a fingertip fits under it -- a pinch of that edge (one finger on top, one
    underneath) that can lift it. The fingertips' force limit defaults to 25 N here:
    holding the flat book by that edge takes about 21 N on the lower finger (a friction
    couple against the book's weight 7.5 cm away, 4-sided friction cone), so with the
    common 20 N no pure lift is feasible. After a lift the fingers keep holding (the book
    cannot rest on the table alone from there).

    ## Action Space
    ``Discrete(16)``: slot ``i = 3 g + m`` pairs placement group ``g`` of (``top``: the
    top face's centre, ``face+z``; ``top_edge``: the top face towards its ±x edges,
    ``face+z@±x``; ``side``: the ±x side faces' centres; ``under``: the bottom face
    towards its ±x edges, ``face-z@±x``; ``pinch``: one finger on top and one underneath
    at a ±x edge, ``pinch+z@±x``) with motion ``m`` of (``+x``, ``-x``: slide 2.5 cm along
    the book's x axis; ``lift``: 4 cm along world +z). The groups are kinds of placement
    generated from the book's geometry (:mod:`amp_gym.sim.placements`), the same for
    every book size; a slot holds the best-ranked feasible primitive over its group's
    free placements, and ``info["placement"]`` names the one a step used. ``under`` and
    ``pinch`` are masked until an overhang frees them.
    A ``lift`` slot holds only a primitive that separates the book from the table at
    every contact (``Motion.separating``): a lever that keeps an edge or a corner down
    never fills it.

    The last slot, ``15`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (147,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`,
    then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | overhang: the book's end nearer the table edge beyond it | -1 | 1 | m |
    | 18 | height of the book's lowest point above the table | -1 | 1 | m |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 15 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up); ``goal_distance`` is the distance (m) from the
    book's centre to the goal (6.5 cm of overhang, 3 cm up) plus ℓ = 5 cm times the angle
    (rad) between the book's orientation and the goal's (flat).

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.6, 0.9] | x nominal (0.4 kg) | book mass |
    | ``size_x`` | [1.0, 1.1] | x nominal (20 cm) | book length (towards the edge) |
    | ``size_y`` | [0.85, 1.15] | x nominal (15 cm) | book width |
    | ``size_z`` | [1.0, 1.3] | x nominal (3 cm) | book thickness |
    | ``object_friction`` | [1.0, 1.1] | x nominal (1.0) | book lateral friction |
    | ``table_friction`` | [0.8, 1.2] | x nominal (0.3) | table lateral friction |
    | ``fingertip_friction`` | [1.0, 1.2] | x nominal (0.8) | fingertip lateral friction |
    | ``x`` | [0.05, 0.26] | m | start x of the centre (the table edge is at 0.4 m) |
    | ``y`` | [-0.03, 0.03] | m | start y of the centre |
    | ``yaw`` | [-0.15, 0.15] | rad | start yaw (plus π when ``end`` >= 0.5) |
    | ``end`` | [0, 1] | 1 | the end facing the table edge: +x below 0.5, else -x (yaw + π) |

    The ranges keep every book liftable within 25 N (the pinch's force grows with mass
    and length, falls with friction and thickness) and long enough not to tip when a
    2.5 cm slide overshoots the goal's overhang. With a yaw a corner of the book reaches
    the edge first and the plans differ: the executor cuts a yawed book's pinch lift
    after 3-4 of its 6 knots (about 1 cm up, short of the 2 cm to count as held), so it
    may take a release, more slides and a second lift. Wider yaws (±0.3 rad) leave
    greedy failing a third of the seeds. The corner nearest the edge starts >= 1.5 cm
    inside it.
    ``end`` turns half of the books by π: their -x end faces the edge, and the mirror
    slots (``-x`` slides, the ``-x`` pinch) solve them. The book rests flat at that pose;
    the goal follows from it (see ``initialize_episode``: its x axis slid to 6.5 cm of
    overhang, 3 cm up, same yaw). ``randomize=False``: the nominal book at x = 0.23 m,
    y = 0, yaw 0, its +x end towards the edge (nothing random).

    ## Episode End
    Terminated: success (the book's lowest point >= 2 cm above the table, no contact
    with the table, held by a fingertip); the book fell off; the physics diverged.
    Truncated: after 30 steps.

    ## Arguments
    :class:`PickUpBookOptions` (``fingertip_max_force`` defaults to 25 N)
    plus ``translation_step`` (m), ``lift_step`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: the book's size, mass, frictions, start pose (x, y, yaw ±0.15 rad) and which
      end faces the table edge (``end``) are drawn per episode (``randomize``; the
      ``start_x_range`` option is now ``randomize={"x": (low, high)}``); the goal keeps
      the start yaw.
    * v0: first version; before release: ``lift`` slots take only primitives that clear
      the table, ``goal_distance`` counts the angle to the goal, fingertips 25 N.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(PickUpBookTask, render_mode=render_mode, **options)
