"""FlipBlock: turn a block upside down on a table by two pivots about successive edges.

A block stands on a table and must end on its top face, rolled towards one of its four
side faces (``±x``, ``±y``, drawn per episode) at a goal position near its start. One
pivot about a bottom edge only lays it on that side face (90°); the second pivot is
about a different edge (the one between that side face and the top face, a bottom edge
only once the block lies), so the task is a sequence of two rolls, each a pivot about
the bottom front edge driven by a fingertip near an upper edge, then slides of the
flipped block to the goal (docs/simulation.md#envs-task).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, option, positive_number
from amp_gym.envs.task import Motion, Task
from amp_gym.envs.variation import Range, object_variation
from amp_gym.errors import InvalidOption
from amp_gym.sim import PlacementGroup, World
from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["DIRECTIONS", "FlipBlockTask", "FlipBlockEnv", "FlipBlockOptions"]

#: The flip directions: the side face the block rolls towards (block frame), in draw order.
DIRECTIONS = ("+x", "-x", "+y", "-y")
_UNIT = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}
_SUCCESS_ANGLE = math.radians(10.0)  # rad between the block's top-face normal and world -z
_SUCCESS_POSITION = 0.02  # m: horizontal distance of the flipped block's centre to the goal's
_REST_SPEED = 0.02  # m/s: the block must be (nearly) at rest to count as flipped
_MIN_ALIGNMENT = 0.8  # the slots' default min_alignment for this task (see the options)
_DOWN = np.array([0.0, 0.0, -1.0])
_UP = np.array([0.0, 0.0, 1.0])
# the common option's check of the field whose default this task changes
_CHECK_ALIGNMENT = next(
    f.metadata["check"] for f in fields(CommonOptions) if f.name == "min_alignment"
)


def _flip_direction(value: Any, name: str, task_cls: type[Task]) -> Any:
    if value is not None and value not in DIRECTIONS:
        raise InvalidOption(f"{name}: expected one of {', '.join(DIRECTIONS)} or None, got {value!r}")
    return value


@dataclass(frozen=True, kw_only=True)
class FlipBlockOptions(CommonOptions):
    """FlipBlock's options: the common ones (one default changed) and its own.

    Attributes:
        min_alignment: 0.8 here: the two rolls towards one side face (the same rotation,
            pivots on different edges) have a cosine of 0.53-0.67 over the drawn sizes
            (in the ranking's ``[v, L w]``), so at the common 0.3 each roll's primitives
            would fill both rolls' slots.
        rotation_step: rad per pivot.
        translation_step: m per slide.
        flip_direction: The side face the block rolls towards, one of ``+x``, ``-x``,
            ``+y``, ``-y`` (block frame), or None: drawn per episode.
    """

    min_alignment: float = option(_MIN_ALIGNMENT, _CHECK_ALIGNMENT)
    rotation_step: float = option(math.radians(15.0), positive_number)
    translation_step: float = option(0.025, positive_number)
    flip_direction: str | None = option(None, _flip_direction)


def roll_axis(direction: str) -> FloatArray:
    """The block-frame axis a roll towards ``direction`` turns about: ``e_z x d``, shape (3,).

    Turning about it by a positive angle moves the top (+z) towards the side face ``d``.
    """
    dx, dy = _UNIT[direction]
    return np.array([-dy, dx, 0.0])


class FlipBlockTask(Task):
    """Turn a standing block upside down by rolling it twice towards a drawn side face."""

    name = "FlipBlock"
    shapes = ("block",)
    placements = (
        # the side faces along a direction's axis, off-centre towards the top face:
        # standing, they push a roll from behind (the face opposite the direction) or
        # lower it (the face ahead); lying, the same placement on the upward face presses
        # and drags the second roll; flipped, they are near the table and slide the block
        # along that axis without tipping it. (The side faces across the roll, pushing
        # along themselves by friction, rank as high for a roll in AMP's model but slip in
        # the simulation: each direction has its own group.)
        PlacementGroup("high_x", ("face-edge",), faces=("+x", "-x"), toward=("+z",)),
        PlacementGroup("high_y", ("face-edge",), faces=("+y", "-y"), toward=("+z",)),
        PlacementGroup("centre", ("face-centre",), faces=("+x", "-x", "+y", "-y", "+z", "-z")),
    )
    slot_pairs = (
        *(
            (group, f"roll{d}@{edge}")
            for d in DIRECTIONS
            for group in (f"high_{d[1]}", "centre")
            for edge in ("-z", "+z")
        ),
        *((f"high_{d[1]}", d) for d in DIRECTIONS),
        *(("centre", d) for d in DIRECTIONS),
    )
    table_friction = 1.0
    options_class = FlipBlockOptions
    options: FlipBlockOptions
    variation = {
        # mass 0.21-0.39 kg; 5.6-6.4 cm each way (every aspect within 0.87-1.15: a block
        # much wider than tall does not tip before the pivot edge slides, and it rolls
        # towards any side face); table 0.9-1.2, block 0.95-1.05 (combined 0.86-1.26:
        # AMP's friction pyramid holds the push that tips the worst aspect); fingertips
        # 0.68-0.92
        **object_variation(
            mass=(0.7, 1.3),
            size_x=(0.93, 1.07),
            size_y=(0.93, 1.07),
            size_z=(0.93, 1.07),
            object_friction=(0.95, 1.05),
            table_friction=(0.9, 1.2),
            fingertip_friction=(0.85, 1.15),
        ),
        "x": Range(-0.05, 0.05, "m", "start x of the block centre", 0.0, (-0.15, 0.15)),
        "y": Range(-0.05, 0.05, "m", "start y of the block centre", 0.0, (-0.15, 0.15)),
        "yaw": Range(-math.pi, math.pi, "rad", "start yaw of the block", 0.0),
        "goal_offset": Range(
            -0.06,
            0.06,
            "m",
            "goal position past (+) or short of (-) where the two rolls lay the block",
            0.0,
            (-0.1, 0.1),
        ),
        "goal_lateral": Range(
            -0.06,
            0.06,
            "m",
            "goal position sideways, along the rolls' axis",
            0.0,
            (-0.1, 0.1),
        ),
    }

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """A 6 cm cube: square in every rolling plane, so every roll is alike."""
        return (0.06, 0.06, 0.06)

    def make_motions(self) -> tuple[Motion, ...]:
        """Per direction ``d`` two pivots by ``rotation_step``, then slides along ±x, ±y.

        ``roll<d>@-z`` turns the top towards the side face ``d`` about the edge between
        ``d`` and -z (the standing block's bottom front edge), ``roll<d>@+z`` the same
        rotation about the edge between ``d`` and +z (the bottom front edge once the
        block lies on ``d``). The slides move the block by ``translation_step`` along its
        x or y axis, horizontal standing, lying on ±y or ±x respectively, and flipped.
        """
        a = float(self.options.rotation_step)
        s = float(self.options.translation_step)
        half = np.asarray(self.object.size or (0.0, 0.0, 0.0)) / 2
        rolls = []
        for direction in DIRECTIONS:
            dx, dy = _UNIT[direction]
            angular = (-a * dy, a * dx, 0.0)  # a x roll_axis
            for edge in (-1.0, 1.0):
                pivot = (dx * float(half[0]), dy * float(half[1]), edge * float(half[2]))
                name = f"roll{direction}@{'+' if edge > 0 else '-'}z"
                rolls.append(Motion(name, angular=angular, pivot=pivot))
        slides = (
            Motion("+x", linear=(s, 0.0, 0.0)),
            Motion("-x", linear=(-s, 0.0, 0.0)),
            Motion("+y", linear=(0.0, s, 0.0)),
            Motion("-y", linear=(0.0, -s, 0.0)),
        )
        return (*rolls, *slides)

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Block upright at the drawn pose; the flip direction; the goal.

        The direction is the option's or drawn uniform from :data:`DIRECTIONS` (after the
        variation). The goal is the start turned by π about :func:`roll_axis`, its centre
        moved ``e + size_z`` along the heading (``e``: the extent along the direction;
        each roll about a bottom edge moves the centre by half of each), then
        ``goal_offset`` further along the heading and ``goal_lateral`` along the roll
        axis, resting on its top face.
        """
        p = self.parameters
        direction = self.options.flip_direction
        if direction is None:
            direction = DIRECTIONS[int(rng.integers(len(DIRECTIONS)))]
        geometry = world.object_geometry
        q0 = yaw_quaternion(p["yaw"])
        start = np.array([p["x"], p["y"], geometry.half_height])
        world.set_object_pose(start, q0)
        R0 = rotation_matrix(q0)
        axis = roll_axis(direction)
        d = np.cross(axis, _UP)  # the direction, block frame
        heading, aside = R0 @ d, R0 @ axis
        extents = np.asarray(geometry.extents, dtype=np.float64)
        travel = float(np.abs(d) @ extents) + float(extents[2])
        position = start + (travel + p["goal_offset"]) * heading + p["goal_lateral"] * aside
        position[2] = extents[2] / 2
        half_turn = np.concatenate([axis, [0.0]])  # π about the roll axis
        self.goal = {
            "position": position,
            "quaternion": quaternion_multiply(q0, half_turn),
            "direction": np.array(float(DIRECTIONS.index(direction))),
        }

    @property
    def direction(self) -> str:
        """This episode's flip direction, one of :data:`DIRECTIONS`."""
        return DIRECTIONS[int(self.goal["direction"])]

    def roll_angle(self, world: World) -> float:
        """The block's roll towards the flip direction (rad, in (-π/2, 3π/2]).

        The angle of its z axis from world up, towards the heading ``h = a x e_z`` (``a``:
        :func:`roll_axis` in the world, horizontal while it rolls; ``h`` is the direction's
        side-face normal while upright): 0 standing, π/2 on that face, π upside down.
        Wrapped so that a block slightly past upside down or tipped slightly back stays
        continuous with the forward rolls.
        """
        R = rotation_matrix(world.object_pose()[1])
        heading = np.cross(R @ roll_axis(self.direction), _UP)
        phi = math.atan2(float(heading @ R[:, 2]), float(R[2, 2]))
        return phi + 2.0 * math.pi if phi <= -math.pi / 2 else phi

    def _flip_error(self, world: World) -> float:
        """Angle between the block's top-face normal (its z axis) and world -z (rad)."""
        R = rotation_matrix(world.object_pose()[1])
        return float(math.acos(float(np.clip(R[:, 2] @ _DOWN, -1.0, 1.0))))

    def _off_course(self, world: World) -> float:
        """Angle of world up, in the block frame, from the drawn roll's path (rad, [0, π/2]).

        As the block rolls towards the direction ``d`` (block frame), world up seen from
        the block runs over half a great circle, from +z over -d (lying on ``d``) to -z
        (upside down). The angle to that path: ``asin |u·a|`` (``u``: world up, block
        frame; ``a``: :func:`roll_axis`) where ``u·d <= 0``, a tilt across the roll;
        ``acos |u_z|``, the angle to the nearer end, where ``u·d > 0``, tipped back. 0
        along the roll at any yaw, the tilt angle for a tilt towards a wrong face.
        """
        up = rotation_matrix(world.object_pose()[1])[2]  # R^T e_z
        axis = roll_axis(self.direction)
        if float(up @ np.cross(axis, _UP)) <= 0.0:
            return math.asin(min(1.0, abs(float(up @ axis))))
        return math.acos(min(1.0, abs(float(up[2]))))

    def _position_error(self, world: World) -> FloatArray:
        """Goal centre - block centre, horizontal, world (m), shape (3,) (z = 0)."""
        delta = self.goal["position"] - world.object_pose()[0]
        delta[2] = 0.0
        return delta

    @property
    def length_scale(self) -> float:
        """``(e + size_z) / π`` (m): a roll's turn counts as much as its travel.

        ``e``: the extent along the flip direction (before the first reset: along x).
        """
        sx, sy, sz = self.object.size or (0.0, 0.0, 0.0)
        along_y = "direction" in self.goal and self.direction in ("+y", "-y")
        return ((sy if along_y else sx) + sz) / math.pi

    def goal_distance(self, world: World) -> float:
        """``‖Δxy‖ + ℓ (angle + 2 off)`` (m), measured along the drawn rolls.

        ``Δxy``: the goal centre minus the block's, horizontal; ℓ: :attr:`length_scale`;
        angle: between the block's z axis and world -z (π standing, π/2 on a side face,
        0 upside down); off: the angle of world up, in the block frame, from the drawn
        roll's path (:meth:`_off_course`). Along the drawn rolls the angle term is the
        roll still to go: with zero goal offsets it is ``2 (e + size_z)`` standing and
        half of that after one roll. A tilt by θ <= π/2 towards a wrong face (across or
        back) adds ``ℓ θ``: ``angle`` falls by θ, ``2 off`` rises by 2θ, so only a roll
        towards the drawn face brings the block closer.
        """
        error = self._position_error(world)
        angle = self._flip_error(world) + 2.0 * self._off_course(world)
        return float(np.linalg.norm(error)) + self.length_scale * angle

    def desired_twist(self, world: World) -> FloatArray:
        """The displacement twist to the goal, object frame, shape (6,) (m, rad).

        ``[R^T Δxy, (π - roll) a]``: the horizontal move of the centre to the goal's and
        the forward roll about the roll axis ``a`` still to go (:meth:`roll_angle`).
        """
        R = rotation_matrix(world.object_pose()[1])
        remaining = math.pi - self.roll_angle(world)
        rotation = remaining * roll_axis(self.direction)
        return np.concatenate([R.T @ self._position_error(world), rotation])

    def is_success(self, world: World) -> bool:
        """Upside down, at the goal position, at rest.

        The top face's normal within 10° of world -z (the top face is the one on the
        table), the centre within 2 cm of the goal's (horizontally), slower than 2 cm/s.
        """
        linear, _ = world.object_velocity()
        resting = float(np.linalg.norm(linear)) < _REST_SPEED
        near = float(np.linalg.norm(self._position_error(world))) < _SUCCESS_POSITION
        return bool(self._flip_error(world) < _SUCCESS_ANGLE and near and resting)

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """The roll angle and the flip direction (block frame)."""
        return (
            ObservationRow(
                "roll of the block's z axis towards the flip direction",
                -math.pi / 2,
                1.5 * math.pi,
                "rad",
            ),
            ObservationRow("flip direction, block x component", -1.0, 1.0, "1"),
            ObservationRow("flip direction, block y component", -1.0, 1.0, "1"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """The roll angle (rad, :meth:`roll_angle`) and the flip direction ``(dx, dy)``."""
        return np.array([self.roll_angle(world), *_UNIT[self.direction]])

    def camera(self) -> dict[str, Any]:
        """From the side, above the table centre."""
        return {"distance": 0.5, "yaw": 0.0, "pitch": -20.0, "target": (0.0, 0.0, 0.04)}


class FlipBlockEnv(PrimitiveEnv):
    """Turn a block upside down on a table: two pivots about successive edges, then slides.

    ## Description
    A block (nominal a 6 cm cube, 0.3 kg; drawn per episode, see Starting State)
    stands on a table with friction 1.0 nominal (a rubber mat: the pivot edge must
    stick while a fingertip pushes). It must end upside down -- its top face on the
    table -- rolled towards one of its side faces, the *flip direction* (``+x``,
    ``-x``, ``+y`` or ``-y`` of the block frame, drawn per episode), at a goal
    position: where two rolls that way lay it (``e + size_z``, about 12 cm, from its
    start; ``e`` the extent along the direction), moved by ``goal_offset`` along the
    heading and ``goal_lateral`` sideways (each up to ±6 cm): the block-flipping task
    of the contact-mode planners after AMP (CMGMP, HiDex). One pivot about a bottom
    edge gives only 90° (the block lies on that side face); the second must turn it
    about another edge, the one between that face and the top face, which is a bottom
    edge only once the block lies. What greedy does (AMP's modes, seen in PyBullet):
    the first roll is pushed from behind by a fingertip near the top of the back face
    (``high_x`` or ``high_y``) until the block passes its balance point and falls
    onto the side face; the second is driven by the same placement, now on the
    upward face near its front edge, pressing and dragging it forwards about the new
    bottom front edge until the block rests on its top face; then slides of the
    flipped block to the goal, pushed at a face centre or near the table (the
    ``high`` placements are low once it is upside down).

    ## Action Space
    ``Discrete(25)``: slots 0-15 are, for the ``k``-th direction ``d`` of ``+x``,
    ``-x``, ``+y``, ``-y``, ``4 k`` + (0: ``high_<axis>/roll<d>@-z``, 1:
    ``high_<axis>/roll<d>@+z``, 2: ``centre/roll<d>@-z``, 3: ``centre/roll<d>@+z``),
    e.g. ``high_x/roll+x@-z``, ``centre/roll-y@+z``; slots 16-19 are
    ``high_x/+x``, ``high_x/-x``, ``high_y/+y``, ``high_y/-y``, slots 20-23
    ``centre/+x``, ``centre/-x``, ``centre/+y``, ``centre/-y``. Placement groups:
    ``high_x``, ``high_y``: the ±x (±y) side faces off-centre towards the top face,
    ``face±x@+z`` (``face±y@+z``), the faces that push and lower a roll along that
    axis (the faces across the roll rank as high in AMP's model, pushing along
    themselves by friction, but slip in the simulation); ``centre``: the centres of
    every face. Motions: ``roll<d>@-z`` (``roll+x@-z``, ``roll-x@-z``,
    ``roll+y@-z``, ``roll-y@-z``), rotate by ``rotation_step`` = 15° about the
    block's ``e_z x d`` axis, top towards ``d``, about the edge between the ``d``
    and -z faces, the standing block's bottom front edge; ``roll<d>@+z``
    (``roll+x@+z``, ``roll-x@+z``, ``roll+y@+z``, ``roll-y@+z``), the same rotation
    about the edge between ``d`` and +z, the lying block's bottom front edge;
    ``+x``, ``-x``, ``+y``, ``-y``: slide ``translation_step`` = 2.5 cm along the
    block's x or y axis (pushed low on a side face once the block is upside down).
    The two rolls towards one face differ only in their pivot (cosine 0.53-0.67
    between their twists), so this task's ``min_alignment`` is 0.8 and each roll's
    primitives fill their own slots. The slots mean the same in every episode; the
    direction only decides which of them lead to the goal. The groups are kinds of
    placement generated from the block's geometry (:mod:`amp_gym.sim.placements`),
    the same for every size; a slot holds the best-ranked feasible primitive over
    its group's free placements, and ``info["placement"]`` names the one a step
    used. Masked / out-of-range actions are no-ops with ``info["invalid_action"] =
    True``.

    The last slot, ``24`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the block may fall onto
    its next face). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (220,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`
    (goal position error in world and object frames (m), rotation vector to the goal
    (world, rad), goal_distance (m), number of environment contacts, six face-contact
    flags), then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | roll of the block's z axis towards the flip direction (0 standing, π/2 on that face, π upside down) | -π/2 | 3π/2 | rad |
    | 18, 19 | flip direction ``(dx, dy)`` in the block frame (``+x``: (1, 0), ``-y``: (0, -1)) | -1 | 1 | 1 |
    | 20 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 21-26 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 27 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 24 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step
    (``- 0.1`` more if invalid, ``- 1`` on a blow-up); ``goal_distance`` is measured
    along the rolls: the horizontal distance of the block's centre to the goal's (m)
    + ``(e + size_z) / π`` (m) × (the angle between the block's z axis and world -z,
    π standing, π/2 on a side face, 0 flipped, + twice the angle of world up, seen
    from the block, off the drawn rolls' path): a roll towards the flip direction
    reduces it, a tilt towards any other face raises it.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.7, 1.3] | x nominal (0.3 kg) | block mass |
    | ``size_x``, ``size_y``, ``size_z`` | [0.93, 1.07] each | x nominal (6 cm) | extents (every aspect 0.87-1.15) |
    | ``object_friction`` | [0.95, 1.05] | x nominal (1.0) | block lateral friction |
    | ``table_friction`` | [0.9, 1.2] | x nominal (1.0) | table lateral friction (the pivot edge sticks) |
    | ``fingertip_friction`` | [0.85, 1.15] | x nominal (0.8) | fingertip lateral friction |
    | ``x``, ``y`` | [-0.05, 0.05] each | m | start position of the block centre |
    | ``yaw`` | [-π, π] | rad | start yaw |
    | ``goal_offset`` | [-0.06, 0.06] | m | goal position past (+) or short of (-) where the two rolls lay the block, along the heading |
    | ``goal_lateral`` | [-0.06, 0.06] | m | goal position sideways, along the rolls' axis |

    Then the flip direction, uniform in ``+x``, ``-x``, ``+y``, ``-y`` (option
    ``flip_direction`` fixes it). The block stands upright at the drawn pose. The
    goal: the start turned by π about the direction's roll axis, its centre
    ``e + size_z`` further along the direction (the heading), then ``goal_offset``
    along the heading and ``goal_lateral`` sideways (up to 2-3 slides of 2.5 cm
    each), resting on its top face. The ranges keep both rolls possible with AMP's
    friction pyramid (a block much wider than tall slides on the table before it
    tips). ``randomize=False``: the nominal block at the table centre, yaw 0, both
    offsets 0 (the goal is where the two rolls lay it); the direction is still drawn.

    ## Episode End
    Terminated: success -- checked on the settled physics after the step: the top
    face is the one on the table (the block's z axis within 10° of world -z), the
    centre within 2 cm of the goal's (horizontally), at rest (below 2 cm/s); the
    block fell off the table; the physics diverged. Truncated: after 30 steps. The
    obvious one-primitive strategy fails: one pivot about a bottom edge turns the
    block by only 90°, onto its side.

    ## Arguments
    :class:`FlipBlockOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``object_shape`` ``"block"`` only; ``min_alignment`` 0.8 by default here) plus
    ``rotation_step`` (rad), ``translation_step`` (m) and ``flip_direction``
    (``"+x"``, ``"-x"``, ``"+y"``, ``"-y"`` or None).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: first version (issue 12), with issue 11's v1 contract: variation by default,
      generated placements, physical release. At first (``562643e``) the block was
      6 x 8 x 6 cm and always rolled towards its +x onto a goal where the two rolls
      laid it (success within 4 cm; ``Discrete(7)``: groups ``high``, ``high_end``,
      ``centre`` x ``roll@-z``, ``roll@+z``): greedy answered seeds 0-99 with 2
      action sequences. Now the direction and the goal offsets are drawn, with slides
      to reach the goal. The goal distance's angle term was the tilt from upright,
      reduced by a roll towards any face; it now counts only the rolls towards the
      drawn one.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(FlipBlockTask, render_mode=render_mode, **options)
