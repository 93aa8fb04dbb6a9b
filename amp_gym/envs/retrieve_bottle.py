"""RetrieveBottle: tilt an object out of a corner to make room for a grasp, then lift (Fig. 17)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.pick_up_book import lowest_height
from amp_gym.envs.task import Motion, ObservationRow, Task
from amp_gym.envs.variation import Range, object_variation
from amp_gym.errors import InvalidOption
from amp_gym.sim import BoxSpec, Layout, ObjectSpec, PlacementGroup, TableSpec, World
from amp_gym.sim.placements import SIDE_FACES
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["RetrieveBottleTask", "RetrieveBottleEnv"]

# The wall and the obstacle have the fingertips' lateral friction (a rubber-lined shelf;
# Bullet multiplies it by the object's), drawn with it: the fingertip-object friction then
# equals the wall-object one, so a fingertip pressing the upright carton against the wall
# (or the obstacle) with a normal force f_n cannot slide it up: the finger's friction
# (<= mu f_n) at best cancels the wall's (mu f_n) and nothing is left to carry the weight.
_SUCCESS_MARGIN = 0.01  # m: success once the lowest point is this close to lift_height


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
    }
    options: Mapping[str, Any] = {
        "rotation_step": math.radians(15.0),  # rad per tilt
        "lift_step": 0.03,  # m per lift
        "lift_height": 0.06,  # m: the lowest point's target height above the table
    }

    @classmethod
    def check_options(cls, settings: Mapping[str, Any]) -> None:
        """Positive step sizes and lift height."""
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
        return np.asarray(self.object.geometry().extents) / 2.0  # this episode's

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
            position = tuple(float(c) for c in origin + R @ np.asarray(centre))
            return BoxSpec(name, size, position, yaw=p["yaw"], lateral_friction=mu)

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
        """Upright in the corner (the layout's pose); goal: its lowest point ``lift_height`` up."""
        p = self.parameters
        h = world.object_geometry.half_height
        q = yaw_quaternion(p["yaw"])
        world.set_object_pose([p["x"], p["y"], h], q)
        self.goal = {
            "position": np.array([p["x"], p["y"], h + float(self.settings["lift_height"])]),
            "quaternion": q,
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
    more if invalid, ``- 1`` on a blow-up); ``goal_distance = max(0, lift_height - lowest
    point height)`` (m), ``lift_height`` = 6 cm: tilting earns nothing by itself.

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

    The carton stands upright, flush against the wall, at rest; the goal is its start
    pose ``lift_height`` up. A gap above about 2 cm leaves room for a fingertip behind
    the carton (a grasp across y may be free at once); a narrower one calls for a tilt
    first. ``randomize=False``: the nominal carton flush in the corner at the table
    centre, yaw 0 (nothing random).

    ## Episode End
    Terminated: success (the lowest point within 1 cm of ``lift_height``, i.e. >= 5 cm
    above the table -- two lifts --, touching nothing but the fingertips); fell off;
    diverged. Truncated: after 20 steps.

    ## Arguments
    :data:`~amp_gym.envs.base.COMMON_OPTIONS` (``object_shape`` ``"box"`` or
    ``"cylinder"``) plus ``rotation_step``
    (rad), ``lift_step`` (m) and ``lift_height`` (m).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v1: the carton's size, mass, frictions, the corner's pose and the gap to the box
      are drawn per episode (``randomize``, on by default).
    * v0: first version (flush start, wall and box friction 0.8, 6 cm lift, mass drawn
      per episode).
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(RetrieveBottleTask, render_mode=render_mode, **options)
