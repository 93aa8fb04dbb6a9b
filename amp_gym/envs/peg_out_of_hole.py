"""PegOutOfHole: lever a peg out of a shallow hole onto a ledge, then lift it from below.

A square peg stands in a hole with a small clearance; the fingertips' friction (0.3) and
force limit (4 N) are too small for a pinch to pull it straight out, so a finger on its
top levers it over the hole's rim onto a ledge beside the hole, and a grasp from below,
which carries the weight by normal force, lifts it (issue 12).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, nonnegative, option, positive, positive_number
from amp_gym.envs.pick_up_book import lowest_height
from amp_gym.envs.task import Motion, Task
from amp_gym.envs.variation import Range, object_variation
from amp_gym.sim import BoxSpec, Layout, ObjectSpec, PlacementGroup, TableSpec, World
from amp_gym.sim.placements import SIDE_FACES
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["PegOutOfHoleTask", "PegOutOfHoleEnv", "PegOutOfHoleOptions", "LEDGE_SIDES"]

_FINGERTIP_FRICTION = 0.3
_FINGERTIP_MAX_FORCE = 4.0  # N
_HOLE_TOP = 0.05  # m: height of the hole block's top face (and the ledge's)
_HOLE_DEPTH = 0.012  # m: depth of the hole below the hole block's top
_WALL = 0.015  # m: thickness of the hole's walls
_LEDGE_GAP = 0.05  # m: gap between the hole block's face and the ledge
_LEDGE_SIZE = (0.10, 0.12)  # m: the ledge's extents away from the hole and along its face
#: The side of the hole the ledge stands on, by ``floor(ledge_side)``: the hole frame's
#: axis and sign (the lever that tips the peg onto it is ``lever<side>``).
LEDGE_SIDES = ("-x", "-y", "+x", "+y")
_GOAL_RISE = 0.02  # m: the peg's lowest point must end this far above the hole's top
_SUCCESS_MARGIN = 0.005  # m: success once goal_distance is at most this
_MIN_GOAL_STEP = 0.01  # m: the desired twist is at least this long


@dataclass(frozen=True, kw_only=True)
class PegOutOfHoleOptions(CommonOptions):
    """PegOutOfHole's options: the common ones (weak fingertips) and its own.

    Attributes:
        fingertip_friction: 0.3 here (the common 0.8 would let a pinch pull it out).
        fingertip_max_force: N: 4 here, under the ~4.9 N a straight pull needs.
        rotation_step: rad per lever.
        lift_step: m per lift.
    """

    fingertip_friction: float = option(_FINGERTIP_FRICTION, nonnegative)
    fingertip_max_force: float = option(_FINGERTIP_MAX_FORCE, positive)
    rotation_step: float = option(math.radians(20.0), positive_number)
    lift_step: float = option(0.03, positive_number)


class PegOutOfHoleTask(Task):
    """A peg standing in a hole must end out of it, held above the hole's top."""

    name = "PegOutOfHole"
    shapes = ("box",)
    placements = (
        PlacementGroup("top", ("face-centre",), faces=("+z",)),
        PlacementGroup("top_edge", ("face-edge",), faces=("+z",), toward=SIDE_FACES),
        PlacementGroup("side_high", ("face-edge",), faces=SIDE_FACES, toward=("+z",)),
        PlacementGroup("grasp", ("grasp",), faces=SIDE_FACES),
    )
    table_friction = 0.6
    options_class = PegOutOfHoleOptions
    options: PegOutOfHoleOptions
    # The straight pull must stay infeasible in the physics for every draw: the lightest
    # peg (0.3 kg) with the highest fingertip-peg friction (0.3 x 1.0 x 1.0) needs
    # 0.3 g / 0.6 = 4.9 N per fingertip (round cone; PyBullet's pull lifted the peg from
    # 4.7-5.9 N of force limit over seeds 100000-100007), and the heaviest (0.345 kg) must
    # stay liftable from below: 3.4 N plus the lower fingertip's own 0.05 kg, under 4 N.
    variation = {
        # mass 0.3-0.345 kg; peg 2.7-3.3 cm wide and deep, 11-13 cm tall; table, hole block
        # and ledge 0.51-0.69; fingertips 0.264-0.3
        **object_variation(
            mass=(1.0, 1.15),
            size_x=(0.9, 1.1),
            size_y=(0.9, 1.1),
            size_z=(0.92, 1.08),
            object_friction=(0.95, 1.0),
            table_friction=(0.85, 1.15),
            fingertip_friction=(0.88, 1.0),
        ),
        "x": Range(-0.1, 0.1, "m", "hole centre x", 0.0, (-0.2, 0.2)),
        "y": Range(-0.1, 0.1, "m", "hole centre y", 0.0, (-0.2, 0.2)),
        "yaw": Range(-math.pi, math.pi, "rad", "hole (and peg) yaw", 0.0),
        "ledge_side": Range(
            0.0,
            4.0,
            "1",
            "side of the hole the ledge stands on: -x, -y, +x, +y for [0, 1), [1, 2), [2, 3), "
            "[3, 4)",
            0.0,
            (0.0, 4.0),
        ),
        "clearance": Range(
            0.0015,
            0.003,
            "m",
            "gap between each side of the peg and the hole",
            0.002,
            (0.0005, 0.006),
        ),
    }

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """A 3 x 3 x 12 cm peg."""
        return (0.03, 0.03, 0.12)

    def default_mass(self, shape: str) -> float | None:
        """0.3 kg."""
        return 0.3

    def make_motions(self) -> tuple[Motion, ...]:
        """Four levers (top towards a side, about that side's rim) and a lift off everything.

        ``lever-x`` turns the peg about its y axis, top towards -x, about the point of its
        -x face at the rim's height (the hole's depth above its bottom); the others
        likewise towards their side.
        """
        a = float(self.options.rotation_step)
        hx, hy, hz = np.asarray(self.object.geometry().extents) / 2.0
        rim = -hz + _HOLE_DEPTH
        return (
            Motion("lever-x", angular=(0.0, -a, 0.0), pivot=(-hx, 0.0, rim)),
            Motion("lever+x", angular=(0.0, a, 0.0), pivot=(hx, 0.0, rim)),
            Motion("lever-y", angular=(a, 0.0, 0.0), pivot=(0.0, -hy, rim)),
            Motion("lever+y", angular=(-a, 0.0, 0.0), pivot=(0.0, hy, rim)),
            Motion(
                "lift",
                linear=(0.0, 0.0, float(self.options.lift_step)),
                frame="world",
                separating=True,
            ),
        )

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The hole block (a base and four walls) at (``x``, ``y``, ``yaw``) and the ledge.

        The ledge stands ``_LEDGE_GAP`` beyond the block's face on the ``ledge_side``
        side, as high as the block, centred on that face.
        """
        p = self.parameters
        hx, hy, _ = np.asarray(obj.geometry().extents) / 2.0
        c = p["clearance"]
        R = rotation_matrix(yaw_quaternion(p["yaw"]))
        origin = np.array([p["x"], p["y"], 0.0])
        ix, iy = hx + c, hy + c  # the hole's half widths
        ox, oy = ix + _WALL, iy + _WALL  # the block's
        floor = _HOLE_TOP - _HOLE_DEPTH
        zw = _HOLE_TOP - _HOLE_DEPTH / 2.0

        def box(name: str, size: tuple[float, float, float], centre: Sequence[float]) -> BoxSpec:
            x, y, z = (float(v) for v in origin + R @ np.asarray(centre, dtype=np.float64))
            return BoxSpec(name, size, (x, y, z), yaw=p["yaw"], lateral_friction=table_friction)

        lx, ly = _LEDGE_SIZE
        k = self.ledge_index()
        out = (ox if k % 2 == 0 else oy) + _LEDGE_GAP + lx / 2.0  # the ledge centre's distance
        ledge_xy = out * self._ledge_axis()
        ledge = BoxSpec(
            "ledge",
            (lx, ly, _HOLE_TOP),
            (
                float(origin[0] + (R @ ledge_xy)[0]),
                float(origin[1] + (R @ ledge_xy)[1]),
                _HOLE_TOP / 2,
            ),
            yaw=p["yaw"] + k * math.pi / 2.0,
            lateral_friction=table_friction,
        )
        boxes = (
            box("hole_base", (2 * ox, 2 * oy, floor), (0.0, 0.0, floor / 2.0)),
            box("hole_+x", (_WALL, 2 * oy, _HOLE_DEPTH), (ix + _WALL / 2, 0.0, zw)),
            box("hole_-x", (_WALL, 2 * oy, _HOLE_DEPTH), (-ix - _WALL / 2, 0.0, zw)),
            box("hole_+y", (2 * ix, _WALL, _HOLE_DEPTH), (0.0, iy + _WALL / 2, zw)),
            box("hole_-y", (2 * ix, _WALL, _HOLE_DEPTH), (0.0, -iy - _WALL / 2, zw)),
            ledge,
        )
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            boxes=boxes,
            fingertips=tuple(fingertips),
        )

    def ledge_index(self) -> int:
        """Index of :data:`LEDGE_SIDES` of this episode's ledge (``floor(ledge_side)``)."""
        return min(int(self.parameters["ledge_side"]), len(LEDGE_SIDES) - 1)

    def _ledge_axis(self) -> FloatArray:
        """Unit vector from the hole towards the ledge, hole frame, shape (3,)."""
        side = LEDGE_SIDES[self.ledge_index()]
        axis = np.zeros(3)
        axis["xy".index(side[1])] = 1.0 if side[0] == "+" else -1.0
        return axis

    def ledge_direction(self) -> FloatArray:
        """Unit vector from the hole towards the ledge, world frame, shape (3,) (z = 0)."""
        return rotation_matrix(yaw_quaternion(self.parameters["yaw"])) @ self._ledge_axis()

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """The peg upright on the hole's floor, centred; goal: straight up, out of it."""
        p = self.parameters
        h = world.object_geometry.half_height
        q = yaw_quaternion(p["yaw"])
        floor = _HOLE_TOP - _HOLE_DEPTH
        world.set_object_pose([p["x"], p["y"], floor + h], q)
        top = _HOLE_TOP + _GOAL_RISE + h
        self.goal = {"position": np.array([p["x"], p["y"], top]), "quaternion": q}

    def _shortfall(self, world: World) -> float:
        return max(0.0, _HOLE_TOP + _GOAL_RISE - lowest_height(world))

    def goal_distance(self, world: World) -> float:
        """How far (m) the peg's lowest point is below 2 cm above the hole's top (>= 0)."""
        return self._shortfall(world)

    def desired_twist(self, world: World) -> FloatArray:
        """Up and towards the ledge by the shortfall each (at least 1 cm), object frame.

        ``shortfall * (world +z + ledge direction)``, lengthened to 1 cm when shorter
        (straight up once the shortfall is 0); no rotation. The way out of the hole
        leads over the rim on the ledge's side.
        """
        shortfall = self._shortfall(world)
        step = shortfall * (np.array([0.0, 0.0, 1.0]) + self.ledge_direction())
        length = float(np.linalg.norm(step))
        if length < _MIN_GOAL_STEP:
            step = (
                np.array([0.0, 0.0, _MIN_GOAL_STEP])
                if length == 0.0
                else step / length * _MIN_GOAL_STEP
            )
        R = rotation_matrix(world.object_pose()[1])
        return np.concatenate([R.T @ step, np.zeros(3)])

    def is_success(self, world: World) -> bool:
        """Lowest point >= 1.5 cm above the hole's top, touching no environment body, held.

        The peg's bottom is then out of the hole and nothing but the fingertips carries it.
        """
        if self.goal_distance(world) > _SUCCESS_MARGIN or world.environment_contacts():
            return False
        return bool(world.hand_contacts())

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """Height, tilt and the direction of the ledge."""
        return (
            ObservationRow("peg's lowest point above the hole's top", -1.0, 1.0, "m"),
            ObservationRow("tilt of the peg's z axis from vertical", 0.0, math.pi, "rad"),
            ObservationRow("direction from the hole to the ledge, x", -1.0, 1.0, "object, 1"),
            ObservationRow("direction from the hole to the ledge, y", -1.0, 1.0, "object, 1"),
            ObservationRow("direction from the hole to the ledge, z", -1.0, 1.0, "object, 1"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Lowest height above the hole's top (m), tilt (rad), ledge direction (object)."""
        R = rotation_matrix(world.object_pose()[1])
        tilt = math.acos(float(np.clip(R[2, 2], -1.0, 1.0)))
        return np.array([lowest_height(world) - _HOLE_TOP, tilt, *(R.T @ self.ledge_direction())])

    def camera(self) -> dict[str, Any]:
        """From the side, a little above the block's top."""
        return {"distance": 0.5, "yaw": 0.0, "pitch": -25.0, "target": (0.0, 0.0, 0.07)}


class PegOutOfHoleEnv(PrimitiveEnv):
    """Peg out of a hole: lever it over the rim onto a ledge, then lift it from below.

    ## Description
    A square peg (nominal 3 x 3 x 12 cm, 0.3 kg; drawn per episode, see Starting State)
    stands on the floor of a 1.2 cm deep hole in a 5 cm high block, with a small
    clearance (1.5-3 mm) on every side; a ledge as high as the block stands 5 cm beyond
    one of its four faces (drawn: ``ledge_side``; observed: rows 19-21). The fingertips
    are weak and slippery here: friction 0.3 and a 4 N force limit. **Why the obvious
    strategy fails:** a straight pinch-and-pull (a grasp across the peg's sides, then a
    lift) needs ``m g / (2 μ)`` ≈ 4.9 N on each fingertip in the physics (round friction
    cone) and ``√2`` times that, ≈ 6.9 N, in AMP's model (the inscribed 4-sided
    pyramid): both above 4 N, so AMP never fills a ``grasp/lift`` slot at the start and
    the fingers slip in PyBullet (the peg stays put). What works is a lever towards the
    ledge: a fingertip high on the peg (``side_high``, ``top_edge``, or a grasp) pushes
    its top that way; the peg pivots on the hole's rim on that side, its bottom comes up
    over the rim and it tips across the gap, coming to rest on the block and the ledge
    with its middle over the gap. (The hole is shallow on purpose: the tilting peg's far
    bottom corner comes up out of the hole about when it reaches the opposite wall; in a
    deeper hole the peg wedges between the rim and that wall.) There a grasp across the
    peg's now vertical side axis has one fingertip under the peg, and that fingertip's
    normal force carries the weight (~2.9-3.4 N, within 4 N): ``grasp/lift`` lifts it off
    everything. A lever to a side without the ledge tips the peg off the block onto the
    table, where no grasp from below fits. Where the peg comes to rest is physics; it can
    end where nothing is feasible and no fingertip holds it (lying on the table, or on
    the ledge alone): every slot is then masked and the episode ends
    (``info["no_valid_action"]``, docs/env_contract.md).

    ## Action Space
    ``Discrete(21)``: slot ``i = 5 g + m`` pairs placement group ``g`` of (``top``: the
    top face's centre, ``face+z``; ``top_edge``: the top face towards its ±x and ±y
    edges, ``face+z@±x``, ``face+z@±y``; ``side_high``: the ±x, ±y sides towards the
    top, ``face±x@+z``, ``face±y@+z``; ``grasp``: two fingers across x or y,
    ``grasp+x``, ``grasp+y``) with motion ``m`` of (``lever-x``, ``lever+x``,
    ``lever-y``, ``lever+y``: rotate 20° so that the top goes towards that side, about
    the point of that side's face at the rim's height, 1.2 cm above the peg's bottom;
    ``lift``: 3 cm along world +z, ``separating``: only a primitive that breaks every
    environment contact fills it). The groups are kinds of placement generated from the
    peg's geometry (:mod:`amp_gym.sim.placements`); a slot holds the best-ranked
    feasible primitive over its group's free placements, ``info["placement"]`` names the
    one a step used.

    The last slot, ``20`` (``held/release``), opens the fingers: the holding fingertips
    back off and park and the physics goes on. It is valid exactly while fingertips hold
    the peg. After a primitive the fingers keep holding exactly when the peg could not
    rest on its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (190,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`,
    then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | height of the peg's lowest point above the hole's top | -1 | 1 | m |
    | 18 | tilt of the peg's z axis from vertical | 0 | π | rad |
    | 19-21 | unit direction from the hole to the ledge | -1 | 1 | object |
    | 22 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 23-28 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 29 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 20 (release): mask bit = fingertips hold the peg; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up). The goal is a region: ``goal_distance`` (m) is
    how far the peg's lowest point is below 2 cm above the hole's top (0 above it). The
    goal pose of the observation and of the marker is the start pose raised that far;
    the desired twist ranking the slots is the shortfall up plus the shortfall towards
    the ledge (the way out leads over that rim), at least 1 cm long.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [1.0, 1.15] | x nominal (0.3 kg) | peg mass |
    | ``size_x``, ``size_y`` | [0.9, 1.1] each | x nominal (3, 3 cm) | peg width, depth (the hole follows) |
    | ``size_z`` | [0.92, 1.08] | x nominal (12 cm) | peg height |
    | ``object_friction`` | [0.95, 1.0] | x nominal (1.0) | peg lateral friction |
    | ``table_friction`` | [0.85, 1.15] | x nominal (0.6) | table, hole block and ledge friction |
    | ``fingertip_friction`` | [0.88, 1.0] | x nominal (0.3) | fingertips' friction |
    | ``x``, ``y`` | [-0.1, 0.1] each | m | hole centre |
    | ``yaw`` | [-π, π] | rad | yaw of the hole, the ledge and the peg |
    | ``ledge_side`` | [0, 4] | 1 | the ledge's side: -x, -y, +x, +y of the hole for [0, 1), [1, 2), [2, 3), [3, 4) |
    | ``clearance`` | [0.0015, 0.003] | m | gap between each side of the peg and the hole |

    The ranges keep the straight pull infeasible: the lightest peg with the highest
    fingertip-peg friction (0.3 x 1.0 x 1.0) still needs 4.7 N per fingertip (round
    cone), and the heaviest (0.345 kg) stays liftable from below within 4 N. The peg
    stands upright, centred in the hole, at rest. ``randomize=False``: the nominal peg
    and a 2 mm clearance, hole at the table centre, yaw 0, the ledge on its -x side
    (nothing random).

    ## Episode End
    Terminated: success (checked on the state the step leaves, after the primitive and
    the settling: the peg's lowest point at least 1.5 cm above the hole's top -- so its
    bottom is out of the hole --, touching no environment body -- neither the hole
    block, the ledge nor the table --, held by a fingertip); no valid action (every
    slot masked); fell off; diverged. Truncated: after 20 steps.

    ## Arguments
    :class:`PegOutOfHoleOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``fingertip_friction`` 0.3 and ``fingertip_max_force`` 4 N by default here) plus
    ``rotation_step`` (rad) and ``lift_step`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``no_valid_action``, ``diverged``,
    ``execution_error``, ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: first version (issue 12).
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(PegOutOfHoleTask, render_mode=render_mode, **options)
