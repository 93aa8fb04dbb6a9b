"""PushBox: move a box on a table to a goal position and yaw with AMP primitives."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.observation import ObservationRow
from amp_gym.envs.options import CommonOptions, option, positive_number
from amp_gym.envs.task import Motion, Task, wrap_angle, yaw_of
from amp_gym.envs.variation import Range, object_variation
from amp_gym.errors import InvalidOption
from amp_gym.sim import PlacementGroup, World
from amp_gym.sim.placements import SIDE_FACES
from amp_gym.sim.transforms import rotation_matrix, yaw_quaternion
from amp_gym.types import FloatArray

__all__ = ["PushBoxTask", "PushBoxEnv", "PushBoxOptions"]

_SUCCESS_POSITION = 0.02  # m
_SUCCESS_YAW = math.radians(10.0)  # rad
_MIN_GOAL_DISTANCE = 0.04  # m: goals closer than this are not sampled


def _goal_radius(value: Any, name: str, task_cls: type[Task]) -> Any:
    value = positive_number(value, name, task_cls)
    if value <= _MIN_GOAL_DISTANCE:
        raise InvalidOption(f"{name}: expected > {_MIN_GOAL_DISTANCE} m, got {value!r}")
    return value


@dataclass(frozen=True, kw_only=True)
class PushBoxOptions(CommonOptions):
    """PushBox's options: the common ones and its own.

    Attributes:
        goal_position_range: m: goal offset radius (uniform in the ring 4 cm..range).
        goal_yaw_range: rad: goal yaw offset uniform in [-range, range].
        translation_step: m per step.
        rotation_step: rad per step.
    """

    goal_position_range: float = option(0.15, _goal_radius)
    goal_yaw_range: float = option(math.pi / 4, positive_number)
    translation_step: float = option(0.025, positive_number)
    rotation_step: float = option(math.radians(15.0), positive_number)


class PushBoxTask(Task):
    """Push, press-pull and turn a box on a table to a goal position and yaw."""

    name = "PushBox"
    shapes = ("box", "rhomboid")
    placements = (
        PlacementGroup("side", ("face-centre",), faces=SIDE_FACES),
        PlacementGroup("side_off", ("face-edge",), faces=SIDE_FACES, toward=SIDE_FACES),
        PlacementGroup("top", ("face-centre",), faces=("+z",)),
        PlacementGroup("top_edge", ("face-edge",), faces=("+z",)),
        PlacementGroup("grasp", ("grasp",), faces=SIDE_FACES),
    )
    table_friction = 0.4
    options_class = PushBoxOptions
    options: PushBoxOptions
    variation = {
        # mass 0.3-0.7 kg, sides 8-12 cm, height 4.8-7.2 cm (low enough not to tip in a
        # press-pull), table 0.3-0.5, fingertips 0.68-0.92
        **object_variation(
            mass=(0.6, 1.4),
            size_x=(0.8, 1.2),
            size_y=(0.8, 1.2),
            size_z=(0.8, 1.2),
            object_friction=(0.9, 1.1),
            table_friction=(0.75, 1.25),
            fingertip_friction=(0.85, 1.15),
        ),
        "x": Range(-0.05, 0.05, "m", "start x of the box centre", 0.0, (-0.15, 0.15)),
        "y": Range(-0.05, 0.05, "m", "start y of the box centre", 0.0, (-0.15, 0.15)),
        "yaw": Range(-math.pi, math.pi, "rad", "start yaw of the box", 0.0),
    }
    def make_motions(self) -> tuple[Motion, ...]:
        """Translations along the object's ±x, ±y and turns about its z axis."""
        d = float(self.options.translation_step)
        a = float(self.options.rotation_step)
        return (
            Motion("+x", linear=(d, 0.0, 0.0)),
            Motion("-x", linear=(-d, 0.0, 0.0)),
            Motion("+y", linear=(0.0, d, 0.0)),
            Motion("-y", linear=(0.0, -d, 0.0)),
            Motion("yaw+", angular=(0.0, 0.0, a)),
            Motion("yaw-", angular=(0.0, 0.0, -a)),
        )

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """A 10 x 10 x 6 cm box: low enough that a press-pull does not tip it."""
        return (0.10, 0.10, 0.06) if shape == "box" else None

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Box at the drawn start pose; goal offset from it in a ring, yaw offset uniform."""
        p = self.parameters
        h = world.object_geometry.half_height
        world.set_object_pose([p["x"], p["y"], h], yaw_quaternion(p["yaw"]))
        r_max = float(self.options.goal_position_range)
        r = math.sqrt(rng.uniform(_MIN_GOAL_DISTANCE**2, r_max**2))
        phi = rng.uniform(-math.pi, math.pi)
        yaw = wrap_angle(p["yaw"] + rng.uniform(-1.0, 1.0) * float(self.options.goal_yaw_range))
        self.goal = {
            "position": np.array([p["x"] + r * math.cos(phi), p["y"] + r * math.sin(phi), h]),
            "quaternion": yaw_quaternion(yaw),
            "yaw": np.array(yaw),
        }

    def _errors(self, world: World) -> tuple[FloatArray, float]:
        position, quaternion = world.object_pose()
        dxy = self.goal["position"][:2] - position[:2]
        dyaw = wrap_angle(float(self.goal["yaw"]) - yaw_of(quaternion))
        return dxy, dyaw

    def goal_distance(self, world: World) -> float:
        """``‖Δxy‖ + ℓ |Δyaw|`` (m), ℓ = half the box width (5 cm)."""
        dxy, dyaw = self._errors(world)
        return float(np.linalg.norm(dxy)) + self.length_scale * abs(dyaw)

    def desired_twist(self, world: World) -> FloatArray:
        """The planar displacement to the goal, object frame: ``[R^T Δp, R^T Δyaw e_z]``."""
        dxy, dyaw = self._errors(world)
        R = rotation_matrix(world.object_pose()[1])
        v = R.T @ np.array([dxy[0], dxy[1], 0.0])
        w = R.T @ np.array([0.0, 0.0, dyaw])
        return np.concatenate([v, w])

    def is_success(self, world: World) -> bool:
        """Within 2 cm and 10 degrees of the goal."""
        dxy, dyaw = self._errors(world)
        return bool(np.linalg.norm(dxy) < _SUCCESS_POSITION and abs(dyaw) < _SUCCESS_YAW)

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """The yaw error."""
        return (ObservationRow("goal yaw - object yaw", -math.pi, math.pi, "world z, rad"),)

    def extra_observation(self, world: World) -> FloatArray:
        """The yaw error (rad)."""
        return np.array([self._errors(world)[1]])

    def camera(self) -> dict[str, Any]:
        """Looking down at the box and its goal area."""
        return {"distance": 0.75, "yaw": 30.0, "pitch": -55.0, "target": (0.0, 0.0, 0.0)}


class PushBoxEnv(PrimitiveEnv):
    """Move a box on a table to a goal position and yaw by sequencing AMP primitives.

    ## Description
    A box (nominal 10 x 10 x 6 cm, 0.5 kg; drawn per episode, see Starting State) rests
    near the centre of a table (friction 0.4 nominal). Two floating spherical fingertips
    (1 cm radius, friction 0.8 nominal, force limit 20 N) execute
    the primitive the agent picks: every step, AMP (Alg. 5) runs on the contacts read from
    PyBullet for each free fingertip placement, and each slot is filled with the
    best-ranked feasible primitive for its *(placement, motion)*. Pushing from a side,
    press-pulling from the top and turning with a finger near a top edge are all in the
    library, as AMP finds them.

    ## Action Space
    ``Discrete(31)``: slot ``i = 6 g + m`` pairs placement group ``g`` with motion ``m``
    of (``+x``, ``-x``, ``+y``, ``-y`` by ``translation_step`` = 2.5 cm along the box's own
    axes; ``yaw+``, ``yaw-`` by ``rotation_step`` = 15° about its z axis). The groups are
    kinds of placement generated from the box's geometry (:mod:`amp_gym.sim.placements`),
    the same on every box size:

    | g | group | placements (object frame) |
    |---|-------|---------------------------|
    | 0 | ``side`` | the centres of the four side faces (``face±x``, ``face±y``): pushes |
    | 1 | ``side_off`` | the side faces off-centre towards a vertical edge (``face+x@+y`` ...; 8): off-centre pushes that turn the box, with any finger friction |
    | 2 | ``top`` | the top face's centre (``face+z``): press-pull |
    | 3 | ``top_edge`` | the top face towards each edge (``face+z@±x``, ``face+z@±y``): press-pull turns |
    | 4 | ``grasp`` | two fingers across the box (``grasp+x``, ``grasp+y``) |

    A slot holds the best-ranked feasible primitive (certificate · motion) over all free
    placements of its group; ``info["placement"]`` names the one a step used.
    ``env.unwrapped.action_masks()`` / ``info["action_mask"]`` tell the filled slots; a
    masked or out-of-range action is a no-op with ``info["invalid_action"] = True``.

    The last slot, ``30`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (266,))``:

    | Num | Observation | Min | Max | Frame, unit |
    |-----|-------------|-----|-----|-------------|
    | 0-2 | goal position - object position | -1 | 1 | world, m |
    | 3-5 | the same | -1 | 1 | object, m |
    | 6-8 | rotation vector from the object's orientation to the goal's | -π | π | world, rad |
    | 9 | goal_distance | 0 | 2 | m |
    | 10 | number of environment contacts (after merging) | 0 | 32 | count |
    | 11-16 | environment contact on face +x, -x, +y, -y, +z, -z | 0 | 1 | object, flag |
    | 17 | goal yaw - object yaw | -π | π | world z, rad |
    | 18 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 19-24 + 8i | slot i: unit ranked twist ``[v, L w] / ‖·‖`` (0 if empty) | -1 | 1 | object |
    | 25 + 8i | slot i: cos(ranked twist, twist to the goal) (0 if empty) | -1 | 1 | 1 |

    Slot 30 (release): mask bit = fingertips hold the object; twist and cosine 0.

    ``L`` is the scene's length scale (largest contact distance from the centroid, m).

    ## Rewards
    ``10 × (goal_distance before - after)`` (per metre) ``+ 10`` on success ``- 0.01``
    per step; ``- 0.1`` more for an invalid action, ``- 1`` for a physics blow-up.
    ``goal_distance = ‖Δxy‖ + 0.05 m × |Δyaw|``.

    ## Starting State
    Drawn per ``reset(seed=...)`` from ``np_random``, uniform, in this order (option
    ``randomize``; docs/env_contract.md "Variation"):

    | Key | Range | Unit | What |
    |-----|-------|------|------|
    | ``mass`` | [0.6, 1.4] | x nominal (0.5 kg) | box mass |
    | ``size_x``, ``size_y``, ``size_z`` | [0.8, 1.2] each | x nominal (10, 10, 6 cm) | box extents |
    | ``object_friction`` | [0.9, 1.1] | x nominal (1.0) | box lateral friction |
    | ``table_friction`` | [0.75, 1.25] | x nominal (0.4) | table lateral friction |
    | ``fingertip_friction`` | [0.85, 1.15] | x nominal (0.8) | fingertip lateral friction |
    | ``x``, ``y`` | [-0.05, 0.05] each | m | start position of the box centre |
    | ``yaw`` | [-π, π] | rad | start yaw |

    The box rests on its bottom face at that pose. Then the goal: offset from the start
    by a distance uniform (in area) in [4 cm, ``goal_position_range`` = 15 cm] in a
    uniform direction, its yaw the start yaw plus a turn uniform in ±``goal_yaw_range``
    (45°). ``randomize=False``: the nominal box at the centre, yaw 0; the goal is still
    sampled.

    ## Episode End
    Terminated: success (within 2 cm and 10° of the goal), the box fell off the table,
    or the physics diverged (``info["diverged"]``). Truncated: after 30 steps (the
    ``TimeLimit`` of ``gym.make``).

    ## Arguments
    ``gym.make("amp_gym/PushBox-v1", **options)`` with the fields of
    :class:`PushBoxOptions`: those of :class:`~amp_gym.envs.options.CommonOptions`
    (``object_shape`` ``"box"`` or ``"rhomboid"``, ``object_mass``, ``table_friction``,
    ``fingertip_friction``, ``randomize``, ``model_mass``, ``cs_method``, ``ss_method``,
    ``render_width``, ...) and ``goal_position_range`` (m), ``goal_yaw_range`` (rad),
    ``translation_step`` (m), ``rotation_step`` (rad). ``render_mode="rgb_array"``
    renders with the TinyRenderer.

    ## Info
    docs/env_contract.md's keys, plus ``failure`` (the box fell), ``diverged``,
    ``execution_error`` (message, or ``""``), ``plan_knots`` (feasible shooting knots of
    the executed primitive), ``n_env_contacts``.

    ## Version History
    * v1: the box's size, mass, frictions and start pose are drawn per episode (the
      goal is relative to the start); ``randomize`` is on by default.
    * v0: first version.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(PushBoxTask, render_mode=render_mode, **options)
