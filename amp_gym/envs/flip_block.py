"""FlipBlock: turn a block upside down on a table by two pivots about successive edges.

A block stands on a table and must end on its top face: 180° about its y axis, next to
where it started. One pivot about a bottom edge only lays it on a side face (90°); the
second pivot is about a different edge (the one between that side face and the top face,
the bottom front edge only once the block lies), so the task is a sequence of two rolls,
each a pivot about the bottom front edge driven by a fingertip near an upper edge
(docs/simulation.md#envs-task).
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
from amp_gym.sim import PlacementGroup, World
from amp_gym.sim.transforms import quaternion_multiply, rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["FlipBlockTask", "FlipBlockEnv", "FlipBlockOptions"]

_SUCCESS_ANGLE = math.radians(10.0)  # rad between the block's top-face normal and world -z
_SUCCESS_POSITION = 0.04  # m: horizontal distance of the flipped block's centre to the goal's
_REST_SPEED = 0.02  # m/s: the block must be (nearly) at rest to count as flipped
_MIN_ALIGNMENT = 0.8  # the slots' default min_alignment for this task (see the options)
_DOWN = np.array([0.0, 0.0, -1.0])
# the common option's check of the field whose default this task changes
_CHECK_ALIGNMENT = next(
    f.metadata["check"] for f in fields(CommonOptions) if f.name == "min_alignment"
)


@dataclass(frozen=True, kw_only=True)
class FlipBlockOptions(CommonOptions):
    """FlipBlock's options: the common ones (one default changed) and its own.

    Attributes:
        min_alignment: 0.8 here: the two rolls' motions (the same rotation, pivots on
            different edges) have a cosine of 0.58-0.72 over the drawn sizes (in the
            ranking's ``[v, L w]``), so at the common 0.3 each roll's primitives would
            fill both rolls' slots.
        rotation_step: rad per pivot.
    """

    min_alignment: float = option(_MIN_ALIGNMENT, _CHECK_ALIGNMENT)
    rotation_step: float = option(math.radians(15.0), positive_number)


class FlipBlockTask(Task):
    """Turn a standing block upside down by rolling it twice towards its +x, near its start."""

    name = "FlipBlock"
    shapes = ("block",)
    placements = (
        # the faces of the rolling plane (the x-z plane), off-centre towards the edge that
        # is up during the roll that needs them: the back face pushes, the front lowers
        # (first roll: ±x towards +z; second roll, lying on +x: ±z towards -x)
        PlacementGroup("high", ("face-edge",), faces=("+x", "-x"), toward=("+z",)),
        PlacementGroup("high_end", ("face-edge",), faces=("+z", "-z"), toward=("-x",)),
        PlacementGroup("centre", ("face-centre",), faces=("+x", "-x", "+z", "-z")),
    )
    table_friction = 1.0
    options_class = FlipBlockOptions
    options: FlipBlockOptions
    variation = {
        # mass 0.21-0.39 kg; 5.6-6.4 x 7.2-8.8 x 5.6-6.4 cm (the x-z aspect within 0.87-1.15:
        # a block much wider than tall does not tip before the pivot edge slides); table
        # 0.9-1.2, block 0.95-1.05 (combined 0.86-1.26: AMP's friction pyramid holds the
        # push that tips the worst aspect); fingertips 0.68-0.92
        **object_variation(
            mass=(0.7, 1.3),
            size_x=(0.93, 1.07),
            size_y=(0.9, 1.1),
            size_z=(0.93, 1.07),
            object_friction=(0.95, 1.05),
            table_friction=(0.9, 1.2),
            fingertip_friction=(0.85, 1.15),
        ),
        "x": Range(-0.05, 0.05, "m", "start x of the block centre", 0.0, (-0.15, 0.15)),
        "y": Range(-0.05, 0.05, "m", "start y of the block centre", 0.0, (-0.15, 0.15)),
        "yaw": Range(-math.pi, math.pi, "rad", "start yaw of the block", 0.0),
    }

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """6 x 8 x 6 cm: square in the rolling plane, so both rolls are alike."""
        return (0.06, 0.08, 0.06)

    def make_motions(self) -> tuple[Motion, ...]:
        """Pivots by ``rotation_step`` about the object y axis, top towards +x.

        ``roll@-z`` turns about the edge between the +x and -z faces (the bottom front
        edge of the standing block), ``roll@+z`` about the edge between +x and +z (the
        bottom front edge once the block lies on +x).
        """
        a = float(self.options.rotation_step)
        sx, _, sz = self.object.size or (0.0, 0.0, 0.0)
        return (
            Motion("roll@-z", angular=(0.0, a, 0.0), pivot=(sx / 2, 0.0, -sz / 2)),
            Motion("roll@+z", angular=(0.0, a, 0.0), pivot=(sx / 2, 0.0, sz / 2)),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Block upright at the drawn pose; goal: upside down where two rolls lay it.

        The goal is the start turned by π about the block's y axis, its centre moved
        ``size_x + size_z`` along the block's +x (each roll about a bottom edge moves the
        centre by half of each extent), resting on its top face.
        """
        p = self.parameters
        geometry = world.object_geometry
        q0 = yaw_quaternion(p["yaw"])
        start = np.array([p["x"], p["y"], geometry.half_height])
        world.set_object_pose(start, q0)
        sx, _, sz = (float(e) for e in geometry.extents)
        heading = rotation_matrix(q0)[:, 0]
        position = start + (sx + sz) * heading
        position[2] = sz / 2
        q = quaternion_multiply(q0, np.array([0.0, 1.0, 0.0, 0.0]))  # π about the y axis
        self.goal = {"position": position, "quaternion": q}

    def roll_angle(self, world: World) -> float:
        """The block's roll towards its heading (rad, in (-π/2, 3π/2]).

        The angle of its z axis from world up, towards the heading ``h = y x e_z`` (its
        +x while upright; the y axis stays horizontal while it rolls): 0 standing, π/2
        on its +x face, π upside down. Wrapped so that a block slightly past upside down
        or tipped slightly back stays continuous with the forward rolls.
        """
        R = rotation_matrix(world.object_pose()[1])
        heading = np.cross(R[:, 1], np.array([0.0, 0.0, 1.0]))
        phi = math.atan2(float(heading @ R[:, 2]), float(R[2, 2]))
        return phi + 2.0 * math.pi if phi <= -math.pi / 2 else phi

    def _flip_error(self, world: World) -> float:
        """Angle between the block's top-face normal (its z axis) and world -z (rad)."""
        R = rotation_matrix(world.object_pose()[1])
        return float(math.acos(float(np.clip(R[:, 2] @ _DOWN, -1.0, 1.0))))

    def _position_error(self, world: World) -> FloatArray:
        """Goal centre - block centre, horizontal, world (m), shape (3,) (z = 0)."""
        delta = self.goal["position"] - world.object_pose()[0]
        delta[2] = 0.0
        return delta

    @property
    def length_scale(self) -> float:
        """``(size_x + size_z) / π`` (m): a roll's turn counts as much as its travel."""
        sx, _, sz = self.object.size or (0.0, 0.0, 0.0)
        return (sx + sz) / math.pi

    def goal_distance(self, world: World) -> float:
        """``‖Δxy‖ + ℓ × angle`` (m), measured along the rolls.

        ``Δxy``: the goal centre minus the block's, horizontal; ℓ: :attr:`length_scale`;
        angle: between the block's z axis and world -z (π standing, π/2 on a side face,
        0 upside down). Standing it is ``2 (size_x + size_z)``; after one roll, half.
        """
        error = self._position_error(world)
        return float(np.linalg.norm(error)) + self.length_scale * self._flip_error(world)

    def desired_twist(self, world: World) -> FloatArray:
        """The displacement twist to the goal, object frame, shape (6,) (m, rad).

        ``[R^T Δxy, (0, π - roll, 0)]``: the horizontal move of the centre to the goal's
        and the forward roll about the block's y axis still to go (:meth:`roll_angle`).
        """
        R = rotation_matrix(world.object_pose()[1])
        remaining = math.pi - self.roll_angle(world)
        return np.concatenate([R.T @ self._position_error(world), [0.0, remaining, 0.0]])

    def is_success(self, world: World) -> bool:
        """Upside down, near the start, at rest.

        The top face's normal within 10° of world -z (the top face is the one on the
        table), the centre within 4 cm of the goal's (horizontally), slower than 2 cm/s.
        """
        linear, _ = world.object_velocity()
        resting = float(np.linalg.norm(linear)) < _REST_SPEED
        near = float(np.linalg.norm(self._position_error(world))) < _SUCCESS_POSITION
        return bool(self._flip_error(world) < _SUCCESS_ANGLE and near and resting)

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """The roll angle."""
        return (
            ObservationRow(
                "roll of the block's z axis towards its heading", -math.pi / 2, 1.5 * math.pi, "rad"
            ),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """The roll angle (rad, :meth:`roll_angle`)."""
        return np.array([self.roll_angle(world)])

    def camera(self) -> dict[str, Any]:
        """From the side of the rolling plane."""
        return {"distance": 0.5, "yaw": 0.0, "pitch": -20.0, "target": (0.0, 0.0, 0.04)}


class FlipBlockEnv(PrimitiveEnv):
    """Turn a block upside down on a table: two pivots about successive edges.

    ## Description
    A block (nominal 6 x 8 x 6 cm, 0.3 kg: square in its x-z plane, the rolling plane;
    drawn per episode, see Starting State) stands on a table with friction 1.0 nominal
    (a rubber mat: the pivot edge must stick while a fingertip pushes). It must end
    upside down -- turned by π about its y axis, resting on its top face -- where two
    rolls towards its +x lay it, ``size_x + size_z`` (about 12 cm) from its start: the
    block-flipping task of the contact-mode planners after AMP (CMGMP, HiDex). One
    pivot about a bottom edge gives only 90° (the block lies on its +x side); the
    second must turn it about another edge, the one between the +x and the top face,
    which is a bottom edge only once the block lies. What greedy does (AMP's modes,
    seen in PyBullet): the first roll is pushed from behind by a fingertip near the
    top of the back face (``face-x@+z``) until the block passes its balance point
    and falls onto its +x face; the second is driven by the same placement, now on
    the upward face near its front edge, pressing and dragging it forwards about the
    new bottom front edge until the block rests on its top face. Search also uses
    the back-face push of the second roll (``high_end``) and the face centres.

    ## Action Space
    ``Discrete(7)``: slot ``i = 2 g + m`` pairs placement group ``g`` of (``high``: the
    ±x faces off-centre towards the top face, ``face±x@+z``, the back and front faces
    of the first roll; ``high_end``: the ±z faces off-centre towards -x,
    ``face±z@-x``, the back and front faces of the second roll, the block lying on
    +x; ``centre``: the centres of the ±x and ±z faces) with motion ``m`` of
    (``roll@-z``: rotate by ``rotation_step`` = 15° about the block's y axis, top
    towards +x, about the edge between its +x and -z faces, the standing block's
    bottom front edge; ``roll@+z``: the same rotation about the edge between +x and
    +z, the lying block's bottom front edge). The two motions differ only in their
    pivot (cosine 0.58-0.72 between their twists), so this task's ``min_alignment``
    is 0.8 and each roll's primitives fill their own slots. The groups are kinds of
    placement generated from the block's geometry (:mod:`amp_gym.sim.placements`), the
    same for every size; a slot holds the best-ranked feasible primitive over its
    group's free placements, and ``info["placement"]`` names the one a step used.
    Masked / out-of-range actions are no-ops with ``info["invalid_action"] = True``.

    The last slot, ``6`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the block may fall onto
    its next face). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (74,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`
    (goal position error in world and object frames (m), rotation vector to the goal
    (world, rad), goal_distance (m), number of environment contacts, six face-contact
    flags), then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | roll of the block's z axis towards its heading (0 standing, π/2 on +x, π upside down) | -π/2 | 3π/2 | rad |
    | 18 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 19-24 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 25 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 6 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step
    (``- 0.1`` more if invalid, ``- 1`` on a blow-up); ``goal_distance`` is measured
    along the rolls: the horizontal distance of the block's centre to the goal's (m)
    + ``(size_x + size_z) / π`` (m) × the angle between the block's z axis and world
    -z, so ``2 (size_x + size_z)`` standing, half of that on the +x side, 0 flipped.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.7, 1.3] | x nominal (0.3 kg) | block mass |
    | ``size_x``, ``size_z`` | [0.93, 1.07] each | x nominal (6, 6 cm) | extents in the rolling plane (aspect 0.87-1.15) |
    | ``size_y`` | [0.9, 1.1] | x nominal (8 cm) | extent along the roll axis |
    | ``object_friction`` | [0.95, 1.05] | x nominal (1.0) | block lateral friction |
    | ``table_friction`` | [0.9, 1.2] | x nominal (1.0) | table lateral friction (the pivot edge sticks) |
    | ``fingertip_friction`` | [0.85, 1.15] | x nominal (0.8) | fingertip lateral friction |
    | ``x``, ``y`` | [-0.05, 0.05] each | m | start position of the block centre |
    | ``yaw`` | [-π, π] | rad | start yaw |

    The block stands upright at that pose. The goal: the start turned by π about the
    block's y axis, its centre ``size_x + size_z`` further along the block's +x,
    resting on its top face. The ranges keep both rolls possible with AMP's friction
    pyramid (a block much wider than tall slides on the table before it tips).
    ``randomize=False``: the nominal block at the table centre, yaw 0.

    ## Episode End
    Terminated: success -- checked on the settled physics after the step: the top
    face is the one on the table (the block's z axis within 10° of world -z), the
    centre within 4 cm of the goal's (horizontally; near the start), at rest (below
    2 cm/s); the block fell off the table; the physics diverged. Truncated: after 30
    steps. The obvious one-primitive strategy fails: one pivot about a bottom edge
    turns the block by only 90°, onto its side.

    ## Arguments
    :class:`FlipBlockOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``object_shape`` ``"block"`` only; ``min_alignment`` 0.8 by default here) plus
    ``rotation_step`` (rad).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: first version (issue 12), with issue 11's v1 contract: variation by default,
      generated placements, physical release.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(FlipBlockTask, render_mode=render_mode, **options)
