"""BookFromShelf: tilt a book out of a shelf corner, pinch it, lift it and pull it out.

A book stands upright on a shelf, flush against the shelf's back board and its left side
board, with the row of neighbouring books a gap narrower than a fingertip away on its
other cover: AMP's corner case (table, back and side, four contact corners each: the
136 cs-modes of DESIGN.md). No pinch reaches its covers, and a finger pressing on its
top and pulling tips it about its bottom front edge rather than drawing it out; so the
task asks for that tilt first (the top front comes out of the shelf), then a pinch of
the protruding top front corner, a lift and a pull out.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, nonnegative, option, positive_number
from amp_gym.envs.pick_up_book import lowest_height
from amp_gym.envs.task import Motion, Task
from amp_gym.envs.variation import Range, object_variation
from amp_gym.sim import BoxSpec, Layout, ObjectSpec, PlacementGroup, TableSpec, World, shelf_boxes
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = [
    "BookFromShelfTask",
    "BookFromShelfEnv",
    "BookFromShelfOptions",
    "Shelf",
    "shelf_of",
]

_BOOK_SIZE = (0.03, 0.15, 0.20)  # m: thickness (x, across the covers), depth (y), height (z)
_BOOK_MASS = 0.3  # kg
_SHELF_WIDTH = 0.30  # m: inside width; the neighbouring books fill what the book leaves
_SHELF_BOARD = 0.02  # m: board thickness
_TABLE_FRONT = -0.4  # m: world y of the table's front edge, where the shelf's front stands
_BOARD_FRICTION = 0.3  # lateral friction of the boards and the neighbours (see the env)
_NEIGHBOUR = "neighbours"  # the fixed box standing for the row of neighbouring books
#: m: the book counts as out once every point of it is this far clear of the shelf volume
_CLEARANCE = 0.01
#: m: the bottom front edge moves this far forward per tilt: the primitives ranked first
#: then let the back board go (with a pure pivot, greedy solved 5 of 10 seeds, not 9)
_TILT_SLIDE = 0.01
#: m: each lift and pull also moves the book this far along world +x, off the side board
#: (see make_motions)
_ASIDE = 0.0005
#: m: soft-finger coefficient γ of the fingertips (PyBullet spinning friction, AMP's
#: torsional friction): a pinch of the tilted book's protruding front holds the twist of
#: its weight about the line between the fingers (a few cm of lever) only with it
_TORSIONAL_FRICTION = 0.015
_MIN_GOAL_STEP = 0.01  # m: the desired twist is at least this long (straight out when 0)


@dataclass(frozen=True, kw_only=True)
class BookFromShelfOptions(CommonOptions):
    """BookFromShelf's options: the common ones (soft fingertips) and its own.

    Attributes:
        fingertip_torsional_friction: m: 0.015 here, over the common 0 (point fingers):
            see ``_TORSIONAL_FRICTION``.
        rotation_step: rad per tilt about the book's bottom front edge.
        lift_step: m per lift (world +z).
        pull_step: m per pull out of the shelf (world -y).
    """

    fingertip_torsional_friction: float = option(_TORSIONAL_FRICTION, nonnegative)
    rotation_step: float = option(math.radians(15.0), positive_number)
    lift_step: float = option(0.02, positive_number)
    pull_step: float = option(0.05, positive_number)


@dataclass(frozen=True)
class Shelf:
    """The shelf's volume: the axis-aligned box its boards span, world frame (m).

    Attributes:
        low: Shape (3,): the smallest x, y, z of the boards (the front is ``low[1]``).
        high: Shape (3,): the largest.
    """

    low: FloatArray
    high: FloatArray

    def clearance(self, points: FloatArray) -> float:
        """How far (m) points lie outside the volume across its best face.

        For each of the box's six faces, the least distance of the points beyond that
        face's plane; the largest of the six. It is > 0 exactly when every point lies
        beyond one face plane (then the points are outside the volume by at least that
        much); <= 0 otherwise.

        Args:
            points: Shape (n, 3), world (m).
        """
        beyond_low = (self.low[None, :] - points).min(axis=0)  # (3,): below each low face
        beyond_high = (points - self.high[None, :]).min(axis=0)
        return float(max(beyond_low.max(), beyond_high.max()))


def shelf_of(world: World) -> Shelf:
    """The shelf volume of a world: the box spanned by its ``shelf_*`` boards (yaw 0)."""
    boxes = [b for b in world.environment_boxes() if b.name.startswith("shelf_")]
    low = np.min([b.position - b.half_extents for b in boxes], axis=0)
    high = np.max([b.position + b.half_extents for b in boxes], axis=0)
    return Shelf(low=low, high=high)


def _book_points(world: World) -> FloatArray:
    """The corners of the book's faces, world (m), shape (24, 3) (each corner 3 times)."""
    position, quaternion = world.object_pose()
    vertices = np.vstack([face.vertices for face in world.object_geometry.faces])
    return vertices @ rotation_matrix(quaternion).T + position


class BookFromShelfTask(Task):
    """An upright book in a shelf corner must end held out of the shelf."""

    name = "BookFromShelf"
    shapes = ("book",)
    placements = (
        PlacementGroup("top_edge", ("face-edge",), faces=("+z",), toward=("-y", "+y")),
        PlacementGroup("front_high", ("face-edge",), faces=("-y",), toward=("+z",)),
        PlacementGroup("pinch", ("pinch",), faces=("+x",), toward=("-y+z", "-y", "+z")),
    )
    table_friction = 0.9
    options_class = BookFromShelfOptions
    options: BookFromShelfOptions
    variation = {
        # mass 0.24-0.36 kg; thickness 2.55-3.6 cm, depth 13.5-16.5 cm, height 18-22 cm;
        # the floor (the table) 0.855-1.035, fingertips 0.72-0.84: always below the floor's
        **object_variation(
            mass=(0.8, 1.2),
            size_x=(0.85, 1.2),
            size_y=(0.9, 1.1),
            size_z=(0.9, 1.1),
            object_friction=(0.9, 1.1),
            table_friction=(0.95, 1.15),
            fingertip_friction=(0.9, 1.05),
        ),
        "x": Range(-0.1, 0.1, "m", "shelf position along world x", 0.0, (-0.2, 0.2)),
        "gap": Range(
            0.004,
            0.012,
            "m",
            "gap between the book's +x cover and its neighbours",
            0.006,
            (0.0, 0.018),
        ),
        "recess": Range(
            0.004,
            0.01,
            "m",
            "how far the book's front lies behind the shelf's front",
            0.006,
            (0.0, 0.02),
        ),
        "headroom": Range(
            0.05,
            0.08,
            "m",
            "inside height of the shelf above the book's top",
            0.06,
            (0.05, 0.15),
        ),
    }

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """An upright 3 x 15 x 20 cm book: covers normal to x, front (fore-edge) at -y."""
        return _BOOK_SIZE

    def default_mass(self, shape: str) -> float | None:
        """0.3 kg."""
        return _BOOK_MASS

    def _half_extents(self) -> FloatArray:
        return np.asarray(self.object.geometry().extents) / 2.0  # this episode's

    def make_motions(self) -> tuple[Motion, ...]:
        """A tilt about the bottom front edge, a lift and a pull out of the shelf.

        ``tilt``: ``rotation_step`` about the book's bottom front edge (object ``-y-z``),
        its top towards -y, out of the shelf, that edge moved :data:`_TILT_SLIDE` forward;
        ``lift``: ``lift_step`` along world +z; ``pull``: ``pull_step`` along world -y.
        Both lift and pull move :data:`_ASIDE` along world +x too, off the side board, and
        are ``separating``: only a primitive that breaks every environment contact fills
        them (a cover sliding along the side board's face is cut at once where its contact
        patch meets the board's front edge, and a pull would repeat that no-op).
        """
        a = float(self.options.rotation_step)
        _, hy, hz = self._half_extents()
        return (
            Motion(
                "tilt",
                linear=(0.0, -_TILT_SLIDE, 0.0),
                angular=(a, 0.0, 0.0),
                pivot=(0.0, -hy, -hz),
            ),
            Motion(
                "lift",
                linear=(_ASIDE, 0.0, float(self.options.lift_step)),
                frame="world",
                separating=True,
            ),
            Motion(
                "pull",
                linear=(_ASIDE, -float(self.options.pull_step), 0.0),
                frame="world",
                separating=True,
            ),
        )

    def _book_centre(self, obj: ObjectSpec) -> FloatArray:
        """The start centre of the book, world (m): flush in the corner, on the table."""
        p = self.parameters
        hx, hy, hz = np.asarray(obj.geometry().extents) / 2.0
        left = p["x"] - _SHELF_WIDTH / 2.0
        return np.array([left + hx, _TABLE_FRONT + p["recess"] + hy, hz])

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The shelf's boards, the book in its back left corner, the neighbours beside it.

        The shelf (inside width 30 cm, depth the book's plus ``recess``, height the
        book's plus ``headroom``) stands on the table centred at world x = ``x``, its
        opening towards -y, the table its floor; every board and the neighbours have the
        table's friction. The neighbours are one fixed box as deep and as tall as the
        book, from ``gap`` beyond its +x cover to the right board.
        """
        p = self.parameters
        hx, hy, hz = np.asarray(obj.geometry().extents) / 2.0
        centre = self._book_centre(obj)
        depth = 2.0 * hy + p["recess"]
        boards = shelf_boxes(
            position=(p["x"], _TABLE_FRONT + depth / 2.0),
            inner_size=(_SHELF_WIDTH, depth, 2.0 * hz + p["headroom"]),
            thickness=_SHELF_BOARD,
            lateral_friction=_BOARD_FRICTION,
        )
        near = centre[0] + hx + p["gap"]
        far = p["x"] + _SHELF_WIDTH / 2.0
        neighbours = BoxSpec(
            _NEIGHBOUR,
            (far - near, 2.0 * hy, 2.0 * hz),
            ((near + far) / 2.0, centre[1], hz),
            lateral_friction=_BOARD_FRICTION,
        )
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            boxes=(*boards, neighbours),
            fingertips=tuple(fingertips),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Upright in the corner (the layout's pose); goal: the nearest pose out of the shelf.

        The goal pose (of the observation and the marker) is the start pose moved along
        world -y until the book's back is :data:`_CLEARANCE` in front of the shelf's front
        and lifted by ``lift_step``: the goal region's nearest upright pose.
        """
        centre = self._book_centre(self.object)
        q = yaw_quaternion(0.0)
        world.set_object_pose(centre, q)
        shelf = shelf_of(world)
        depth = float(self.object.geometry().extents[1])
        out = centre[1] + depth / 2.0 - shelf.low[1] + _CLEARANCE
        lift = float(self.options.lift_step)
        self.goal = {"position": centre + np.array([0.0, -out, lift]), "quaternion": q}

    def _shortfalls(self, world: World) -> list[tuple[float, FloatArray]]:
        """What the book lacks of the goal region: ``(shortfall (m), world direction)``.

        Out of the shelf: :data:`_CLEARANCE` minus how far the book's back corner lies in
        front of the shelf's front plane, direction world -y; off the table: the same
        clearance minus the lowest point's height, world +z. Each is >= 0.
        """
        points = _book_points(world)
        front = shelf_of(world).low[1]
        out = _CLEARANCE - (front - float(points[:, 1].max()))
        up = _CLEARANCE - lowest_height(world)
        return [
            (max(0.0, out), np.array([0.0, -1.0, 0.0])),
            (max(0.0, up), np.array([0.0, 0.0, 1.0])),
        ]

    def goal_distance(self, world: World) -> float:
        """Distance (m) to the goal region: in front of the shelf and off the table.

        The Euclidean norm of the two :meth:`_shortfalls`; 0 exactly when every corner
        of the book is at least 1 cm in front of the shelf's front plane and its lowest
        point at least 1 cm above the table: clear of every environment body.
        """
        return float(math.sqrt(sum(s * s for s, _ in self._shortfalls(world))))

    def desired_twist(self, world: World) -> FloatArray:
        """The translation that makes up the shortfalls, object frame, at least 1 cm long.

        ``sum(shortfall * direction)`` (world, m), lengthened to 1 cm when shorter
        (straight out, world -y, when zero); no rotation.
        """
        step = sum((s * d for s, d in self._shortfalls(world)), np.zeros(3))
        length = float(np.linalg.norm(step))
        if length < _MIN_GOAL_STEP:
            out = np.array([0.0, -1.0, 0.0])
            step = _MIN_GOAL_STEP * (step / length if length > 0.0 else out)
        R = rotation_matrix(world.object_pose()[1])
        return np.concatenate([R.T @ step, np.zeros(3)])

    def is_success(self, world: World) -> bool:
        """Held by the fingertips, entirely out of the shelf volume, touching nothing else.

        Checked on the settled state: every corner of the book at least 1 cm outside the
        volume the shelf's boards span (:meth:`Shelf.clearance`: beyond its front plane,
        or above its top), no environment contact (table, boards, neighbours), a
        fingertip touching it.
        """
        if shelf_of(world).clearance(_book_points(world)) < _CLEARANCE:
            return False
        if world.environment_contacts():
            return False
        return bool(world.hand_contacts())

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """Tilt, clearance from the shelf, height."""
        return (
            ObservationRow(
                "tilt of the book's top out of the shelf (about x)", -math.pi, math.pi, "rad"
            ),
            ObservationRow("book's clearance outside the shelf volume", -1.0, 1.0, "m"),
            ObservationRow("lowest point above the table top", -1.0, 1.0, "m"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Tilt (rad, > 0: top towards -y), clearance from the shelf (m), lowest height (m)."""
        R = rotation_matrix(world.object_pose()[1])
        tilt = math.atan2(-float(R[1, 2]), float(R[2, 2]))
        clearance = shelf_of(world).clearance(_book_points(world))
        return np.array([tilt, clearance, lowest_height(world)])

    def camera(self) -> dict[str, Any]:
        """From the front right, slightly above the shelf's opening."""
        return {"distance": 0.7, "yaw": 30.0, "pitch": -20.0, "target": (0.0, 0.0, 0.1)}


class BookFromShelfEnv(PrimitiveEnv):
    """Take a book out of a shelf: tilt it out, pinch it, lift it, pull it out (HiDex's task).

    ## Description
    A book (nominal 3 x 15 x 20 cm, 0.3 kg, standing: covers normal to its x axis, its
    front towards world -y; drawn per episode, see Starting State) stands on a shelf,
    flush against the shelf's back board and its left side board, its front 4-10 mm
    behind the shelf's front edge, which stands at the table's front edge (a shelf
    on the wall: a book tipped out past its balance point falls to the floor, a
    failure); the row of neighbouring books (one fixed box) stands
    4-12 mm beyond its other cover. The shelf's floor is the table (friction 0.9
    nominal, above the fingertips' 0.8); the boards and the neighbours have 0.3 (with
    0.5, AMP's quasi-static check let some slightly tilted books rest wedged between
    the floor's and the side board's friction, the finger let go and the book fell
    back, every tilt: 2 of 30 held-out seeds never tilted). Its
    start scene is AMP's corner case: four contact corners on each of the floor, the
    back and the side (DESIGN.md: 136 cs-modes).

    Why one primitive cannot do it: no pinch reaches the covers (one is against the
    side board, the gap at the other is narrower than a fingertip), and a finger on the
    top pulling the book straight out would need more friction than the floor's (the
    fingertips' is always lower): it tips the book about its bottom front edge instead.
    What works is the strategy of the planner papers: tilt the book out (a finger on
    the top near its front pulls it forward, the book pivoting on its bottom *front*
    edge -- issue 12 says the back edge, but pulling the top forward lifts the back
    edge off the floor and keeps the front one down), until the top front corner
    stands out of the shelf (about 20°, three tilts: the first two are cut where the
    cover's corner crosses the side board's front edge and where the back edge leaves
    the back board); then a pinch of the covers' protruding front that tilts it on
    (out past the table's edge), lifts it or pulls it out, until it hangs in the pinch
    clear of the shelf (often below the table's top, in front of its edge). The tilted book falls back when the finger lets go (its centre of mass is
    behind the pivot), so the finger keeps holding until the pinch takes over.

    The fingertips are soft (``fingertip_torsional_friction`` 0.015 m: AMP's
    soft-finger contacts and PyBullet's spinning friction): a pinch of two point
    fingers cannot resist the twist of the tilted book's weight about the line between
    them, so with point fingers (``fingertip_torsional_friction=0``) AMP finds no
    primitive of those pinches that lifts the tilted book clear. (With the shelf's
    front 40 cm from the table's edge, a book tipped past its balance point lay on the table in
    front of the shelf, where a pinch across its middle lifted it with point fingers:
    both agents mostly did that.)

    ## Action Space
    ``Discrete(10)``: slot ``i = 3 g + m`` pairs placement group ``g`` of
    (``top_edge``: the top face towards its front or back edge, ``face+z@-y``,
    ``face+z@+y``; ``front_high``: the front face towards the top, ``face-y@+z``;
    ``pinch``: one finger on each cover, towards the top front corner, the front edge
    or the top edge, ``pinch+x@-y+z``, ``pinch+x@-y``, ``pinch+x@+z``) with motion ``m``
    of (``tilt``: 15° about the book's bottom front edge, top out of the shelf, that
    edge moved 1 cm forward; ``lift``: 2 cm along world +z; ``pull``: 5 cm along world
    -y, out of the shelf; both lift and pull also 0.5 mm along +x, off the side board,
    and filled only by primitives that break every environment contact). The groups are kinds of placement generated from the book's
    geometry (:mod:`amp_gym.sim.placements`), the same for every size; the boards and
    the neighbours block the pinches until a tilt frees them. A slot holds the
    best-ranked feasible primitive over its group's free placements, and
    ``info["placement"]`` names the one a step used.

    The last slot, ``9`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (100,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`,
    then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | tilt of the book's top out of the shelf (about its x axis) | -π | π | rad |
    | 18 | the book's clearance outside the shelf volume (:meth:`Shelf.clearance`) | -1 | 1 | m |
    | 19 | height of the book's lowest point above the table | -1 | 1 | m |
    | 20 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 21-26 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 27 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 9 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up). The goal is a region: ``goal_distance`` (m)
    is the Euclidean norm of two shortfalls, each floored at 0: 1 cm minus how far the
    book's rearmost corner is in front of the shelf's front plane, and 1 cm minus the
    height of its lowest point. The goal pose (observation, marker) is the start pose
    pulled out until its back is 1 cm in front of the shelf, 2 cm up. The desired
    twist ranking the slots is the translation that makes up the shortfalls (world
    -y and +z), at least 1 cm long.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.8, 1.2] | x nominal (0.3 kg) | book mass |
    | ``size_x`` | [0.85, 1.2] | x nominal (3 cm) | book thickness (across the covers) |
    | ``size_y`` | [0.9, 1.1] | x nominal (15 cm) | book depth (front to back) |
    | ``size_z`` | [0.9, 1.1] | x nominal (20 cm) | book height |
    | ``object_friction`` | [0.9, 1.1] | x nominal (1.0) | book lateral friction |
    | ``table_friction`` | [0.95, 1.15] | x nominal (0.9) | the shelf floor's (the table's) lateral friction |
    | ``fingertip_friction`` | [0.9, 1.05] | x nominal (0.8) | fingertip lateral friction |
    | ``x`` | [-0.1, 0.1] | m | the shelf's position along world x |
    | ``gap`` | [0.004, 0.012] | m | gap between the book's +x cover and its neighbours |
    | ``recess`` | [0.004, 0.01] | m | how far the book's front lies behind the shelf's front |
    | ``headroom`` | [0.05, 0.08] | m | inside height of the shelf above the book's top |

    The fingertips' friction stays below the floor's (0.84 against 0.855 at the
    extremes), so no press-pull slides the book out. A book flush with the shelf's
    front (``recess`` 0) cannot be tilted: the cover's top front corner crosses the
    side board's front edge at once, the tilt is cut there and the book falls back
    (``limits`` allow it for controlled studies). ``randomize=False``: the nominal book
    at x = 0, gap 6 mm, recess 6 mm, headroom 6 cm.

    ## Episode End
    Terminated: success -- checked on the settled state after a step: every corner of
    the book at least 1 cm outside the volume the shelf's boards span (in front of it,
    or above it), touching no environment body (floor, boards, neighbours), a fingertip
    touching it (:meth:`BookFromShelfTask.is_success`); fell off the table; diverged.
    Truncated: after 30 steps.

    ## Arguments
    :class:`BookFromShelfOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``fingertip_torsional_friction`` 0.015 m here, soft fingers) plus ``rotation_step``
    (rad), ``lift_step`` (m) and ``pull_step`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: first version (issue 12).
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(BookFromShelfTask, render_mode=render_mode, **options)
