"""PivotBlock: rotate a tall block onto its side by pivoting it on a bottom edge (Fig. 19)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, option, positive_number
from amp_gym.envs.task import Motion, Task, rotation_vector
from amp_gym.envs.variation import Range, object_variation
from amp_gym.errors import InvalidOption
from amp_gym.sim import Geometry, ObjectSpec, PlacementGroup, World
from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["PivotBlockTask", "PivotBlockEnv", "PivotBlockOptions"]

_SUCCESS_ANGLE = math.radians(10.0)  # rad between the block's z axis and the goal's
_SUCCESS_POSITION = 0.02  # m: horizontal distance of the lying block's centre to the goal's
_REST_SPEED = 0.02  # m/s: the block must be (nearly) at rest to count as lying
_TABLE_HALF = 0.4  # m: the table's edges are at x, y = ±0.4 (0.8 m table)
_TABLE_MARGIN = 0.01  # m: the lying block stays this far inside the table's edges


def _goal_side(value: Any, name: str, task_cls: type[Task]) -> Any:
    if value not in (None, 1, -1):
        raise InvalidOption(f"{name}: expected 1, -1 or None, got {value!r}")
    return value


@dataclass(frozen=True, kw_only=True)
class PivotBlockOptions(CommonOptions):
    """PivotBlock's options: the common ones and its own.

    Attributes:
        rotation_step: rad per pivot.
        translation_step: m per slide.
        goal_side: +1 (lie on the +x side), -1, or None: sampled per episode.
    """

    rotation_step: float = option(math.radians(15.0), positive_number)
    translation_step: float = option(0.025, positive_number)
    goal_side: int | None = option(None, _goal_side)


class PivotBlockTask(Task):
    """Tip a standing block (height = 2 x width) onto its ±x side, at a goal position."""

    name = "PivotBlock"
    shapes = ("block", "rhomboid")
    placements = (
        PlacementGroup("side_high", ("face-edge",), faces=("+x", "-x"), toward=("+z",)),
        PlacementGroup("top_edge", ("face-edge",), faces=("+z",), toward=("+x", "-x")),
        # every face centre: the ends (±z) are free once the block lies (its slides along
        # the heading push on them), the ±y faces push it sideways
        PlacementGroup("centre", ("face-centre",), faces=("+x", "-x", "+y", "-y", "+z", "-z")),
    )
    table_friction = 0.8
    options_class = PivotBlockOptions
    options: PivotBlockOptions
    variation = {
        # mass 0.21-0.39 kg; width 4.5-5.5 cm, depth 7.2-8.8 cm, height 9-11 cm; table
        # 0.6-1.0 (the pivot edge sticks), fingertips 0.68-0.92. The size decides whether
        # the slot that lowers a tipped block is filled at all (e.g. depth x 0.88 at
        # nominal otherwise: after the first pivot no slot is; x 0.95: two are): search
        # (48 nodes) solved 6/10 seeds at ±15 %, 8/12 at ±10 %, 10/12 at ±5 %, 6/6 with
        # the nominal size and everything else drawn (before issue 11's slot changes).
        **object_variation(
            mass=(0.7, 1.3),
            size_x=(0.9, 1.1),
            size_y=(0.9, 1.1),
            size_z=(0.9, 1.1),
            object_friction=(0.9, 1.1),
            table_friction=(0.75, 1.25),
            fingertip_friction=(0.85, 1.15),
        ),
        "edge_distance": Range(
            0.2,
            0.4,
            "m",
            "distance from the block's centre to the table edge ahead of its goal side",
            0.4,
            (0.0, 0.6),
        ),
        "yaw": Range(-math.pi, math.pi, "rad", "start yaw of the block", 0.0),
        "goal_offset": Range(
            -0.12,
            0.12,
            "m",
            "goal position of the lying block past (+) or short of (-) where a pivot lays it",
            0.0,
            (-0.15, 0.15),
        ),
        "goal_lateral": Range(
            -0.08,
            0.08,
            "m",
            "goal position of the lying block sideways, along the block's y (pivot) axis",
            0.0,
            (-0.1, 0.1),
        ),
    }
    def make_motions(self) -> tuple[Motion, ...]:
        """Pivots about the bottom ±x edges (object y axis), slides along ±z and ±y.

        The ±z slides move the block along its z axis, which is horizontal (the heading)
        once it lies on a side; standing, they would lift it or push it into the table
        (slots empty). The ±y slides move it along the pivot axis, standing or lying.
        """
        a = float(self.options.rotation_step)
        d = float(self.options.translation_step)
        plus, minus = self._edges()
        return (
            Motion("pivot+x", angular=(0.0, a, 0.0), pivot=plus),
            Motion("pivot-x", angular=(0.0, -a, 0.0), pivot=minus),
            Motion("+z", linear=(0.0, 0.0, d)),
            Motion("-z", linear=(0.0, 0.0, -d)),
            Motion("+y", linear=(0.0, d, 0.0)),
            Motion("-y", linear=(0.0, -d, 0.0)),
        )

    def _edges(
        self, geometry: Geometry | None = None
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Midpoints of the bottom +x and -x edges, object frame (m).

        Args:
            geometry: The object's geometry this episode (``world.object_geometry``, which
                size randomization changes); None for the nominal one of the options.
        """
        geometry = self._spec().geometry() if geometry is None else geometry
        bottom = min(geometry.faces, key=lambda f: float(f.normal[2]))
        xs = bottom.vertices[:, 0]
        z = float(bottom.vertices[:, 2].mean())
        return (float(xs.max()), 0.0, z), (float(xs.min()), 0.0, z)

    def _spec(self) -> ObjectSpec:
        return self.object  # this episode's (size variation)

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Block upright at the drawn pose; goal: lying on a side at a drawn position.

        The goal side is sampled first (``goal_side`` None); the block, at yaw ``yaw``,
        then stands ``edge_distance`` before the table edge its goal side faces (measured
        from its centre along its ±x axis), moved back as far as needed for the goal
        (below) to stay 1 cm inside the table. The goal: the block turned about that
        bottom edge onto the side face, then moved ``goal_offset`` along the heading
        (the direction it falls towards) and ``goal_lateral`` along its y axis, so that
        it asks for slides as well as a pivot.
        """
        p = self.parameters
        side = self.options.goal_side
        if side is None:
            side = 1 if rng.uniform() < 0.5 else -1
        geometry = world.object_geometry  # this episode's (size variation)
        offset = float(p["goal_offset"])
        q0 = yaw_quaternion(p["yaw"])
        R0 = rotation_matrix(q0)
        heading = side * R0[:, 0]  # world direction the block falls towards
        lateral = float(p["goal_lateral"])
        start = self._start_position(heading, geometry, max(offset, 0.0), abs(lateral))
        world.set_object_pose(start, q0)
        angle = self._lying_angle(side, geometry)
        q = quaternion_multiply(q0, np.array([0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)]))
        edge = np.array(self._edges(geometry)[0 if side > 0 else 1])
        # lying on the side face: rotated about the bottom edge until that face is flat
        R = rotation_matrix(q)
        # the edge kept, then moved along the heading and the pivot axis
        position = start + R0 @ edge - R @ edge + offset * heading + lateral * R0[:, 1]
        lowest = geometry.support(R.T @ np.array([0, 0, -1.0]), 0.0).points @ R.T
        position[2] = -float(lowest[:, 2].min())  # resting on the side face
        self.goal = {"position": position, "quaternion": q, "side": np.array(float(side))}

    def _start_position(
        self, heading: FloatArray, geometry: Geometry, ahead: float, aside: float
    ) -> FloatArray:
        """Start centre, world (m), standing: ``edge_distance`` before the edge ahead.

        Args:
            heading: Unit horizontal direction the block falls towards, world, shape (3,).
            geometry: The episode's geometry.
            ahead: How far past the pivot the goal lies along the heading (m, >= 0).
            aside: How far sideways the goal lies (m, >= 0).
        """
        # distance from the table centre along the heading to the first edge |x| or |y| = 0.4
        reach = _TABLE_HALF / float(np.max(np.abs(heading[:2])))
        # every point of the lying block is within the diagonal of the pivot edge, which is
        # within the width of the centre: a bound r on its distance from the start centre;
        # the goal, ``ahead`` further along the heading and ``aside`` sideways (a bound
        # added to r), keeps a coordinate below 0.39 m if
        # (reach - d + ahead) max|heading| + r <= 0.39
        extents = np.asarray(geometry.extents, dtype=np.float64)
        r = float(np.linalg.norm(extents) + extents[0]) + aside
        d_min = reach * (1.0 - (_TABLE_HALF - _TABLE_MARGIN - r) / _TABLE_HALF) + ahead
        distance = max(float(self.parameters["edge_distance"]), d_min)
        position = heading * (reach - distance)
        position[2] = geometry.half_height
        return position

    def _lying_angle(self, side: int, geometry: Geometry | None = None) -> float:
        """Rotation about the object y axis (rad) that lays the ±x side face on the table.

        ±π/2 for the block; for the rhomboid the side faces lean, so its +x face lies
        after π/2 - lean and its -x face after -(π/2 + lean). ``geometry`` as in
        :meth:`_edges`.
        """
        geometry = self._spec().geometry() if geometry is None else geometry
        face = max(geometry.faces, key=lambda f: side * float(f.normal[0]))
        nx, nz = float(face.normal[0]), float(face.normal[2])
        return math.atan2(nx, -nz)  # R_y(angle) turns the face's outward normal to -z

    def _angle_error(self, world: World) -> float:
        R = rotation_matrix(world.object_pose()[1])
        goal_axis = rotation_matrix(self.goal["quaternion"])[:, 2]
        return float(math.acos(float(np.clip(R[:, 2] @ goal_axis, -1.0, 1.0))))

    def _position_error(self, world: World) -> FloatArray:
        """Goal centre - block centre, horizontal, world (m), shape (3,) (z = 0)."""
        delta = self.goal["position"] - world.object_pose()[0]
        delta[2] = 0.0
        return delta

    def goal_distance(self, world: World) -> float:
        """``‖Δxy‖ + ℓ × angle`` (m).

        ``Δxy``: the goal centre minus the block's, horizontal; ℓ: half the block's
        height; angle: between the block's z axis and the goal's.
        """
        error = self._position_error(world)
        return float(np.linalg.norm(error)) + self.length_scale * self._angle_error(world)

    @property
    def length_scale(self) -> float:
        """Half the block's height (m)."""
        return float(self._spec().geometry().extents[2]) / 2.0

    def desired_twist(self, world: World) -> FloatArray:
        """The displacement twist to the goal, object frame, shape (6,) (m, rad).

        The rotation to the goal about the goal-side bottom edge, plus the slide that
        takes the centre from where that rotation would leave it to the goal's centre
        (horizontal). Once the block lies, the rotation is ~0 and the slide remains.
        """
        position, q = world.object_pose()
        R = rotation_matrix(q)
        rv = R.T @ rotation_vector(q, self.goal["quaternion"])
        edges = self._edges(world.object_geometry)
        edge = np.array(edges[0 if float(self.goal["side"]) > 0 else 1])
        # centre after the rotation about the edge: edge point + rotated (centre - edge)
        pivoted = position + R @ edge - rotation_matrix(self.goal["quaternion"]) @ edge
        slide = self.goal["position"] - pivoted
        slide[2] = 0.0
        return np.concatenate([-np.cross(rv, edge) + R.T @ slide, rv])

    def is_success(self, world: World) -> bool:
        """Lying on the goal side and at the goal position, at rest.

        Within 10° of the goal orientation, the centre within 2 cm of the goal's
        (horizontally), and slower than 2 cm/s.
        """
        linear, _ = world.object_velocity()
        resting = float(np.linalg.norm(linear)) < _REST_SPEED
        near = float(np.linalg.norm(self._position_error(world))) < _SUCCESS_POSITION
        return bool(self._angle_error(world) < _SUCCESS_ANGLE and near and resting)

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """The tilt about world y and the goal side."""
        return (
            ObservationRow("tilt of the block's z axis towards its +x", -math.pi, math.pi, "rad"),
            ObservationRow("goal side (+1: lie on +x, -1: on -x)", -1.0, 1.0, "1"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Tilt (rad) and goal side.

        The tilt is that of the block's z axis towards its heading ``h = y x e_z`` (its x
        axis while upright; the pivot axis y stays horizontal), so that it does not
        depend on the start yaw.
        """
        R = rotation_matrix(world.object_pose()[1])
        heading = np.cross(R[:, 1], np.array([0.0, 0.0, 1.0]))
        return np.array([math.atan2(float(heading @ R[:, 2]), R[2, 2]), float(self.goal["side"])])

    def camera(self) -> dict[str, Any]:
        """From the front (world -y), the pivot plane."""
        return {"distance": 0.5, "yaw": 0.0, "pitch": -20.0, "target": (0.0, 0.0, 0.05)}


class PivotBlockEnv(PrimitiveEnv):
    """Rotate a tall block onto its side by pivoting about a bottom edge (paper Fig. 19).

    ## Description
    A block (nominal 5 x 8 x 10 cm, 0.3 kg: height = 2 x width in the x-z plane; drawn
    per episode, see Starting State) stands on a table with friction 0.8 nominal (high,
    so the pivot edge sticks). The goal is to lay it on its +x or -x side face (sampled
    per episode) at a goal position: where the pivot about that bottom edge lays it,
    moved by ``goal_offset`` (drawn, up to ±12 cm) along the direction it falls and by
    ``goal_lateral`` (up to ±8 cm) along the pivot axis, so that most seeds ask for a
    number of slides of the lying block, forwards or back and sideways, after the
    pivot. The library holds pivots about a bottom edge pushed from near the top of a
    side, tipping past the balance point, lowering with a finger on the other side, and
    slides along the block's z axis (horizontal once it lies) and y axis. With ``object_shape="rhomboid"``
    the block's sides lean (0.3 rad, top shifted towards +x), as in Fig. 19; the goal
    then lays the leaning side face flat on the table, a turn of π/2 - 0.3 rad onto +x
    (with the lean) or π/2 + 0.3 rad onto -x (against it).

    ## Action Space
    ``Discrete(19)``: slot ``i = 6 g + m`` pairs placement group ``g`` of (``side_high``:
    the ±x side faces off-centre towards the top edge, ``face±x@+z``; ``top_edge``: the top
    face towards its ±x edges, ``face+z@±x``; ``centre``: the centres of every face, the bottom one free once the
    block lies) with motion ``m`` of (``pivot+x``:
    rotate by ``rotation_step`` = 15° about the bottom +x edge, top towards +x;
    ``pivot-x``: the mirror; ``+z``, ``-z``: slide ``translation_step`` = 2.5 cm along the
    block's z axis, i.e. along the heading once it lies; standing, these slots are
    empty; ``+y``, ``-y``: slide ``translation_step`` along its y axis, the pivot axis). The groups are kinds of placement generated from the block's geometry
    (:mod:`amp_gym.sim.placements`), the same for every size and for the rhomboid; a slot
    holds the best-ranked feasible primitive over its group's free placements, and
    ``info["placement"]`` names the one a step used. Masked / out-of-range actions are
    no-ops with ``info["invalid_action"] = True``.

    The last slot, ``18`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (171,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`
    (goal position error in world and object frames (m), rotation vector to the goal
    (world, rad), goal_distance (m), number of environment contacts, six face-contact
    flags), then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | tilt of the block's z axis towards its heading (its +x while upright) | -π | π | rad |
    | 18 | goal side (+1: on +x, -1: on -x) | -1 | 1 | 1 |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 18 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step
    (``- 0.1`` more if invalid, ``- 1`` on a blow-up); ``goal_distance`` = the horizontal
    distance of the block's centre to the goal's (m) + half the block's height (m) × the
    angle between its z axis and the goal's.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.7, 1.3] | x nominal (0.3 kg) | block mass |
    | ``size_x``, ``size_y``, ``size_z`` | [0.9, 1.1] each | x nominal (5, 8, 10 cm) | block extents |
    | ``object_friction`` | [0.9, 1.1] | x nominal (1.0) | block lateral friction |
    | ``table_friction`` | [0.75, 1.25] | x nominal (0.8) | table lateral friction (the pivot edge sticks) |
    | ``fingertip_friction`` | [0.85, 1.15] | x nominal (0.8) | fingertip lateral friction |
    | ``edge_distance`` | [0.2, 0.4] | m | from the block's centre to the table edge ahead of its goal side |
    | ``yaw`` | [-π, π] | rad | start yaw |
    | ``goal_offset`` | [-0.12, 0.12] | m | goal position past (+) or short of (-) where the pivot lays the block, along its heading |
    | ``goal_lateral`` | [-0.08, 0.08] | m | goal position sideways, along the block's y (pivot) axis |

    Then the goal side, uniform in {+x, -x} of the block's own axes (option
    ``goal_side`` fixes it). The block stands upright at yaw ``yaw``, ``edge_distance``
    before the table edge its goal side faces (along its ±x axis), moved back as far as
    needed for the goal to stay 1 cm inside the table. The goal: the block turned about
    that bottom edge onto the side face, then moved ``goal_offset`` along the heading
    (the goal side's direction; up to 4-5 slides of 2.5 cm) and ``goal_lateral`` along
    the block's y axis (up to 3). ``randomize=False``: the nominal block at the table
    centre, yaw 0, both offsets 0 (the goal is where the pivot lays it); the goal side
    is still sampled.

    ## Episode End
    Terminated: success -- the block lies within 10° of the goal orientation, its centre
    within 2 cm of the goal's (horizontally), at rest (below 2 cm/s), checked on the
    settled physics after the step; it fell off the table; the physics diverged.
    Truncated: after 20 steps.

    ## Arguments
    :class:`PivotBlockOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``object_shape`` ``"block"`` or ``"rhomboid"``, ...) plus ``rotation_step`` (rad), ``translation_step`` (m),
    ``goal_side`` (+1, -1 or None).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: the block's size, mass, frictions, yaw and distance to the table edge are
      drawn per episode (``randomize``, on by default); the tilt observation (row 17)
      is towards the block's own heading, not world +x. The goal has a position too
      (``goal_offset``, ``goal_lateral``; success within 2 cm); the slides are along
      the block's z axis (``+z``, ``-z``; were ``+x``, ``-x``, which tip a standing
      block rather than slide it) and y axis (``+y``, ``-y``, new: ``Discrete(19)``,
      observation (171,)), and the ``side`` group became ``centre`` (every face
      centre). With the orientation-only goal, all 100 seeds 0-99 were solved by the
      same two pivots (2 distinct greedy sequences).
    * v0: first version. The rhomboid's goal was first a ±π/2 turn, which leaves it on
      an edge (unreachable within 10°); it now lays the side face flat.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(PivotBlockTask, render_mode=render_mode, **options)
