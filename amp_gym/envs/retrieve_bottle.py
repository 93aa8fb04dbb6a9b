"""RetrieveBottle: tilt an object out of a corner to make room for a grasp, then lift (Fig. 17)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, option, positive_number
from amp_gym.envs.pick_up_book import lowest_height
from amp_gym.envs.task import Motion, Task
from amp_gym.envs.variation import Range, object_variation
from amp_gym.sim import BoxSpec, Layout, ObjectSpec, PlacementGroup, TableSpec, World
from amp_gym.sim.geometry import EnvironmentBox
from amp_gym.sim.placements import SIDE_FACES
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["RetrieveBottleTask", "RetrieveBottleEnv", "RetrieveBottleOptions", "separation"]

# The wall and the obstacle have the fingertips' lateral friction (a rubber-lined shelf;
# Bullet multiplies it by the object's), drawn with it: the fingertip-object friction then
# equals the wall-object one, so a fingertip pressing the upright carton against the wall
# (or the obstacle) with a normal force f_n cannot slide it up: the finger's friction
# (<= mu f_n) at best cancels the wall's (mu f_n) and nothing is left to carry the weight.
_SUCCESS_MARGIN = 0.01  # m: success once goal_distance is at most this (and touching nothing)
_MIN_GOAL_STEP = 0.01  # m: the desired twist is at least this long (straight up at the goal)
# The bodies the carton must clear at the goal (the table is cleared by the height).
_CLEARED = ("wall", "obstacle")


@dataclass(frozen=True, kw_only=True)
class RetrieveBottleOptions(CommonOptions):
    """RetrieveBottle's options: the common ones and its own.

    Attributes:
        rotation_step: rad per tilt.
        lift_step: m per lift.
        lift_height: m: the lowest point's target height above the table.
    """

    rotation_step: float = option(math.radians(15.0), positive_number)
    lift_step: float = option(0.03, positive_number)
    lift_height: float = option(0.06, positive_number)


class RetrieveBottleTask(Task):
    """A tall object in the corner between a wall (+x) and an obstacle (+y) must be lifted."""

    name = "RetrieveBottle"
    shapes = ("box", "cylinder")
    placements = (
        PlacementGroup("top", ("face-centre",), faces=("+z",)),
        PlacementGroup("top_edge", ("face-edge",), faces=("+z",), toward=SIDE_FACES),
        PlacementGroup("side", ("face-centre",), faces=SIDE_FACES),
        PlacementGroup("side_high", ("face-edge",), faces=SIDE_FACES, toward=("+z",)),
        PlacementGroup("grasp", ("grasp",), faces=SIDE_FACES),
    )
    table_friction = 0.8
    options_class = RetrieveBottleOptions
    options: RetrieveBottleOptions
    variation = {
        # mass 0.225-0.375 kg; carton 5.1-7.2 cm wide and deep, 12.75-17.25 cm tall (a
        # cylinder's diameter takes size_x); table 0.68-0.92 (a pivot edge sticks);
        # fingertips, wall and obstacle 0.68-0.92
        **object_variation(
            mass=(0.75, 1.25),
            size_x=(0.85, 1.2),
            size_y=(0.85, 1.2),
            size_z=(0.85, 1.15),
            object_friction=(0.9, 1.1),
            table_friction=(0.85, 1.15),
            fingertip_friction=(0.85, 1.15),
        ),
        "x": Range(
            -0.1, 0.1, "m", "corner position x (the carton's start centre)", 0.0, (-0.2, 0.2)
        ),
        "y": Range(
            -0.1, 0.1, "m", "corner position y (the carton's start centre)", 0.0, (-0.2, 0.2)
        ),
        "yaw": Range(-math.pi, math.pi, "rad", "corner (and carton) yaw", 0.0),
        "obstacle_gap": Range(
            0.0, 0.03, "m", "gap between the carton's +y face and the obstacle", 0.0, (0.0, 0.1)
        ),
        "clearance": Range(
            0.005, 0.03, "m", "goal clearance from the wall and the obstacle", 0.015, (0.002, 0.05)
        ),
    }
    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """A 6 x 6 x 15 cm carton, or the 7 x 15 cm bottle."""
        return (0.06, 0.06, 0.15) if shape == "box" else None

    def default_mass(self, shape: str) -> float | None:
        """0.3 kg."""
        return 0.3

    def _half_extents(self) -> FloatArray:
        return np.asarray(self.object.geometry().extents) / 2.0  # this episode's

    def make_motions(self) -> tuple[Motion, ...]:
        """Tilts away from the wall and from the obstacle (about bottom edges), a lift."""
        a = float(self.options.rotation_step)
        hx, hy, hz = self._half_extents()
        return (
            Motion("tilt-x", angular=(0.0, -a, 0.0), pivot=(-hx, 0.0, -hz)),
            Motion("tilt-y", angular=(a, 0.0, 0.0), pivot=(0.0, -hy, -hz)),
            Motion("lift", linear=(0.0, 0.0, float(self.options.lift_step)), frame="world"),
        )

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The object flush against a wall (its +x side), ``obstacle_gap`` from a box (+y).

        The corner stands at (``x``, ``y``) turned by ``yaw``; the wall and the box have
        the first fingertip's friction.
        """
        p = self.parameters
        hx, hy, _ = np.asarray(obj.geometry().extents) / 2.0
        mu = fingertips[0].lateral_friction
        R = rotation_matrix(yaw_quaternion(p["yaw"]))
        origin = np.array([p["x"], p["y"], 0.0])

        def box(name: str, size: tuple[float, float, float], centre: FloatArray) -> BoxSpec:
            x, y, z = (float(c) for c in origin + R @ np.asarray(centre))
            return BoxSpec(name, size, (x, y, z), yaw=p["yaw"], lateral_friction=mu)

        wall = box("wall", (0.02, 0.4, 0.25), np.array([hx + 0.01, 0.0, 0.125]))
        obstacle = box(
            "obstacle",
            (0.10, 0.06, 0.12),
            np.array([hx - 0.05, hy + p["obstacle_gap"] + 0.03, 0.06]),
        )
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            boxes=(wall, obstacle),
            fingertips=tuple(fingertips),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Upright in the corner (the layout's pose); goal: the nearest pose that clears it.

        The goal pose is the start pose moved the least that satisfies :meth:`goal_distance`
        = 0: ``lift_height`` up, ``clearance`` away from the wall (corner -x) and away from
        the obstacle (corner -y) by what the gap lacks, ``max(0, clearance - obstacle_gap)``.
        """
        p = self.parameters
        h = world.object_geometry.half_height
        q = yaw_quaternion(p["yaw"])
        world.set_object_pose([p["x"], p["y"], h], q)
        c = p["clearance"]
        shift = rotation_matrix(q) @ np.array([-c, -max(0.0, c - p["obstacle_gap"]), 0.0])
        lift = np.array([0.0, 0.0, h + float(self.options.lift_height)])
        self.goal = {"position": np.array([p["x"], p["y"], 0.0]) + shift + lift, "quaternion": q}

    def _shortfalls(self, world: World) -> list[tuple[float, FloatArray]]:
        """What the carton lacks of the goal region: ``(shortfall (m), direction)`` pairs.

        The height: ``lift_height`` minus the lowest point's height, direction world +z.
        Each of the wall and the obstacle: ``clearance`` minus :func:`separation`,
        direction the box's face normal that separation is measured along (world, unit).
        Shortfalls are >= 0 (0: that condition holds).
        """
        lift = float(self.options.lift_height)
        out = [(max(0.0, lift - lowest_height(world)), np.array([0.0, 0.0, 1.0]))]
        clearance = self.parameters["clearance"]
        for box in world.environment_boxes():
            if box.name in _CLEARED:
                gap, normal = separation(world, box)
                out.append((max(0.0, clearance - gap), normal))
        return out

    def goal_distance(self, world: World) -> float:
        """Distance (m) to the goal region: lifted, and clear of the wall and the obstacle.

        The Euclidean norm of three shortfalls: ``lift_height`` minus the lowest point's
        height, and ``clearance`` minus the carton's :func:`separation` from the wall and
        from the obstacle (each floored at 0). Zero exactly when the lowest point is at
        least ``lift_height`` up and the carton is at least ``clearance`` (> 0) from both
        boxes: it then touches no environment body, and a carton at rest there is held.
        """
        return float(math.sqrt(sum(s * s for s, _ in self._shortfalls(world))))

    def desired_twist(self, world: World) -> FloatArray:
        """The translation that makes up the shortfalls, object frame, at least 1 cm long.

        ``sum(shortfall * direction)`` over :meth:`_shortfalls` (world, m), lengthened to
        ``_MIN_GOAL_STEP`` when shorter (straight up when zero); no rotation.
        """
        step = sum((s * d for s, d in self._shortfalls(world)), np.zeros(3))
        length = float(np.linalg.norm(step))
        if length < _MIN_GOAL_STEP:
            up = np.array([0.0, 0.0, 1.0])
            step = _MIN_GOAL_STEP * (step / length if length > 0.0 else up)
        R = rotation_matrix(world.object_pose()[1])
        return np.concatenate([R.T @ step, np.zeros(3)])

    def is_success(self, world: World) -> bool:
        """Within 1 cm of the goal region, touching no environment body, held."""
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


def separation(world: World, box: EnvironmentBox) -> tuple[float, FloatArray]:
    """How far the object is from an environment box, along the box's best face normal.

    For each of the box's six outward face normals ``n``: the object's support point
    towards ``-n`` (its nearest point along ``n``) minus the box's face plane. The largest
    is a separating-plane distance: a lower bound on the Euclidean distance between the
    two, exact when their nearest features are a box face and an object point.

    Args:
        world: The world (the object's pose and geometry).
        box: An environment box, world frame.

    Returns:
        ``(separation (m), n)``: > 0 when the object is clear of the box by at least that
        much (<= 0: touching or overlapping along every face normal); ``n``, shape (3,),
        world, unit: the face normal it is measured along (out of the box).
    """
    position, quaternion = world.object_pose()
    R = rotation_matrix(quaternion)
    axes = rotation_matrix(box.quaternion)
    geometry = world.object_geometry
    best, best_normal = -math.inf, axes[:, 0]
    for k in range(3):
        for sign in (1.0, -1.0):
            n = sign * axes[:, k]
            nearest = geometry.support(R.T @ -n, 0.0).points[0]  # object frame
            gap = float(n @ (R @ nearest + position - box.position)) - box.half_extents[k]
            if gap > best:
                best, best_normal = gap, n
    return best, best_normal


class RetrieveBottleEnv(PrimitiveEnv):
    """Retrieve an object from a corner: tilt it to make room for a grasp, then lift (Fig. 17).

    ## Description
    A carton (nominal 6 x 6 x 15 cm, 0.3 kg; ``object_shape="cylinder"``: a 7 cm x 15 cm
    bottle; drawn per episode, see Starting State) stands flush against a wall on its +x
    side, next to a 12 cm high box on its +y side: with a narrow gap to the box no
    fingertip fits behind it, so neither grasp (across x or y) is free, and no single
    fingertip can slide it straight up -- the wall and the box have the fingertips'
    friction (0.8 nominal), so pressing the upright carton against either and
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
    ``Discrete(16)``: slot ``i = 3 g + m`` pairs placement group ``g`` of (``top``: the
    top face's centre, ``face+z``; ``top_edge``: the top face towards its ±x and ±y
    edges (the bottle: rim points), ``face+z@±x``, ``face+z@±y``; ``side``: the centres of
    the ±x, ±y sides; ``side_high``: the ±x, ±y sides towards the top, ``face±x@+z``,
    ``face±y@+z``; ``grasp``: two fingers across x or y, ``grasp+x``, ``grasp+y``) with
    motion ``m`` of (``tilt-x``: rotate 15° about the bottom -x edge, top away from the
    wall; ``tilt-y``: 15° about the bottom -y edge, away from the box; ``lift``: 3 cm
    along world +z). The groups are kinds of placement generated from the object's
    geometry (:mod:`amp_gym.sim.placements`), the same for every size and for both
    shapes; the wall and the box block the +x and +y members (and both grasps) until a
    tilt frees them. A slot holds the best-ranked feasible primitive over its group's
    free placements; ``info["placement"]`` names the one a step used.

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
    | 17 | height of the lowest point above the table | -1 | 1 | m |
    | 18 | tilt of the object's z axis from vertical | 0 | π | rad |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(ranked twist, twist to the goal) | -1 | 1 | 1 |

    Slot 15 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step (``- 0.1``
    more if invalid, ``- 1`` on a blow-up).

    The goal is a region, not a pose: the carton lifted and clear of its corner. ``goal_distance``
    (m) is the Euclidean norm of three shortfalls, each floored at 0: ``lift_height``
    (6 cm) minus the height of the lowest point; ``clearance`` minus the carton's
    distance from the wall; ``clearance`` minus its distance from the obstacle (each
    distance along the box's best separating face normal, :func:`separation`, a lower
    bound on the true distance). It is 0 exactly when the carton is ``lift_height`` up
    and ``clearance`` (0.5-3 cm, drawn) away from both boxes, where it touches no
    environment body: a distance of 0 is never a failed state (a carton at rest there
    is held). The goal pose of the observation and of the marker is the nearest upright
    pose in the region: the start pose ``lift_height`` up, ``clearance`` from the wall
    (corner -x) and ``max(0, clearance - obstacle_gap)`` away from the obstacle (corner
    -y). The desired twist ranking the slots is the translation that makes up the
    shortfalls (``sum`` of shortfall times the direction that reduces it: world +z,
    the boxes' separating normals), at least 1 cm long; a tilt that frees the carton
    from the wall earns progress.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.75, 1.25] | x nominal (0.3 kg) | carton mass |
    | ``size_x``, ``size_y`` | [0.85, 1.2] each | x nominal (6, 6 cm) | carton width, depth (a cylinder's diameter: ``size_x``) |
    | ``size_z`` | [0.85, 1.15] | x nominal (15 cm) | carton height |
    | ``object_friction`` | [0.9, 1.1] | x nominal (1.0) | carton lateral friction |
    | ``table_friction`` | [0.85, 1.15] | x nominal (0.8) | table lateral friction |
    | ``fingertip_friction`` | [0.85, 1.15] | x nominal (0.8) | fingertips' friction, also the wall's and the box's |
    | ``x``, ``y`` | [-0.1, 0.1] each | m | position of the corner (the carton's start centre) |
    | ``yaw`` | [-π, π] | rad | yaw of the corner and the carton |
    | ``obstacle_gap`` | [0, 0.03] | m | gap between the carton's +y face and the box |
    | ``clearance`` | [0.005, 0.03] | m | the goal's clearance from the wall and the box (see Rewards) |

    The carton stands upright, flush against the wall, at rest; the goal region is
    described under Rewards. A gap above about 2 cm leaves room for a fingertip behind
    the carton (a grasp across y may be free at once); a narrower one calls for a tilt
    first. ``randomize=False``: the nominal carton flush in the corner at the table
    centre, yaw 0, clearance 1.5 cm (nothing random).

    ## Episode End
    Terminated: success (checked on the state the step leaves, after the primitive and
    the settling: ``goal_distance`` <= 1 cm, touching no environment body -- neither the
    table, the wall nor the box --, held by a fingertip); fell off; diverged. Truncated:
    after 20 steps.

    ## Arguments
    :class:`RetrieveBottleOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``object_shape`` ``"box"`` or ``"cylinder"``) plus ``rotation_step``
    (rad), ``lift_step`` (m) and ``lift_height`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: the carton's size, mass, frictions, the corner's pose and the gap to the box
      are drawn per episode (``randomize``, on by default). The goal is a region clear
      of the corner (Rewards; ``clearance`` drawn last, so the other draws of a seed are
      unchanged): before, it was the start pose lifted, flush with the wall, and its
      distance (the lift still to do) reached 0 with the carton lifted along the wall,
      touching it -- a failure (the greedy agent lifted such cartons to the time limit).
    * v0: first version (flush start, wall and box friction 0.8, 6 cm lift, mass drawn
      per episode).
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(RetrieveBottleTask, render_mode=render_mode, **options)
