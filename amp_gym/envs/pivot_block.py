"""PivotBlock: rotate a tall block onto its side by pivoting it on a bottom edge (Fig. 19)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.task import Motion, ObservationRow, Task, rotation_vector
from amp_gym.errors import InvalidOption
from amp_gym.sim import Geometry, Layout, ObjectSpec, TableSpec, World
from amp_gym.sim.transforms import rotation_matrix
from amp_gym.types import FloatArray

__all__ = ["PivotBlockTask", "PivotBlockEnv"]

_SUCCESS_ANGLE = math.radians(10.0)  # rad between the block's z axis and the goal's
_REST_SPEED = 0.02  # m/s: the block must be (nearly) at rest to count as lying


class PivotBlockTask(Task):
    """Tip a standing block (height = 2 x width) onto its ±x side."""

    name = "PivotBlock"
    shapes = ("block", "rhomboid")
    placements = ("side-x_high", "side+x_high", "top_edge-x", "top_edge+x", "side-x", "side+x")
    table_friction = 0.8
    options: Mapping[str, Any] = {
        "rotation_step": math.radians(15.0),  # rad per step
        "translation_step": 0.025,  # m per step
        "goal_side": None,  # +1 (lie on the +x side), -1, or None: sampled per episode
    }

    @classmethod
    def check_options(cls, settings: Mapping[str, Any]) -> None:
        """Step sizes positive; ``goal_side`` one of +1, -1, None."""
        for key in ("rotation_step", "translation_step"):
            value = settings[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
                raise InvalidOption(f"{key}: expected a positive number, got {value!r}")
        if settings["goal_side"] not in (None, 1, -1):
            raise InvalidOption(f"goal_side: expected 1, -1 or None, got {settings['goal_side']!r}")

    def make_motions(self) -> tuple[Motion, ...]:
        """Pivots about the bottom ±x edges (object y axis) and slides along ±x."""
        a = float(self.settings["rotation_step"])
        d = float(self.settings["translation_step"])
        plus, minus = self._edges()
        return (
            Motion("pivot+x", angular=(0.0, a, 0.0), pivot=plus),
            Motion("pivot-x", angular=(0.0, -a, 0.0), pivot=minus),
            Motion("+x", linear=(d, 0.0, 0.0)),
            Motion("-x", linear=(-d, 0.0, 0.0)),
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
        shape = self.settings.get("object_shape") or self.shapes[0]
        return ObjectSpec(shape=shape, size=self.settings.get("object_size"))

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The block standing alone on the table."""
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            fingertips=tuple(fingertips),
        )

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Block upright at the centre; goal: lying on the +x or -x side."""
        world.set_object_pose([0.0, 0.0, world.object_geometry.half_height], [0, 0, 0, 1.0])
        side = self.settings["goal_side"]
        if side is None:
            side = 1 if rng.uniform() < 0.5 else -1
        geometry = world.object_geometry  # this episode's (size randomization)
        angle = self._lying_angle(side, geometry)
        q = np.array([0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)])
        edge = np.array(self._edges(geometry)[0 if side > 0 else 1])
        # lying on the side face: rotated about the bottom edge until that face is flat
        R = rotation_matrix(q)
        position = edge - R @ edge  # x: the centre after turning about the edge
        lowest = world.object_geometry.support(R.T @ np.array([0, 0, -1.0]), 0.0).points @ R.T
        position[2] = -float(lowest[:, 2].min())  # resting on the side face
        self.goal = {"position": position, "quaternion": q, "side": np.array(float(side))}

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

    def goal_distance(self, world: World) -> float:
        """``ℓ × angle`` between the block's z axis and the goal's (m), ℓ = half height."""
        return self.length_scale * self._angle_error(world)

    @property
    def length_scale(self) -> float:
        """Half the block's height (m)."""
        return float(self._spec().geometry().extents[2]) / 2.0

    def desired_twist(self, world: World) -> FloatArray:
        """The rotation to the goal about the goal-side bottom edge, object frame."""
        q = world.object_pose()[1]
        R = rotation_matrix(q)
        rv = R.T @ rotation_vector(q, self.goal["quaternion"])
        edges = self._edges(world.object_geometry)
        edge = np.array(edges[0 if float(self.goal["side"]) > 0 else 1])
        return np.concatenate([-np.cross(rv, edge), rv])

    def is_success(self, world: World) -> bool:
        """Within 10° of lying on the goal side, and at rest."""
        linear, _ = world.object_velocity()
        resting = float(np.linalg.norm(linear)) < _REST_SPEED
        return bool(self._angle_error(world) < _SUCCESS_ANGLE and resting)

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """The tilt about world y and the goal side."""
        return (
            ObservationRow("tilt of the block's z axis towards world +x", -math.pi, math.pi, "rad"),
            ObservationRow("goal side (+1: lie on +x, -1: on -x)", -1.0, 1.0, "1"),
        )

    def extra_observation(self, world: World) -> FloatArray:
        """Tilt (rad) and goal side."""
        R = rotation_matrix(world.object_pose()[1])
        return np.array([math.atan2(R[0, 2], R[2, 2]), float(self.goal["side"])])

    def camera(self) -> dict[str, Any]:
        """From the front (world -y), the pivot plane."""
        return {"distance": 0.5, "yaw": 0.0, "pitch": -20.0, "target": (0.0, 0.0, 0.05)}


class PivotBlockEnv(PrimitiveEnv):
    """Rotate a tall block onto its side by pivoting about a bottom edge (paper Fig. 19).

    ## Description
    A 5 x 8 x 10 cm block (0.3 kg; height = 2 x width in the x-z plane) stands on a
    table with friction 0.8 (high, so the pivot edge sticks). The goal is to lay it on
    its +x or -x side face (sampled per episode). The library holds pivots about a
    bottom edge pushed from near the top of a side, tipping past the balance point,
    lowering with a finger on the other side, and slides. With ``object_shape="rhomboid"``
    the block's sides lean (0.3 rad, top shifted towards +x), as in Fig. 19; the goal
    then lays the leaning side face flat on the table, a turn of π/2 - 0.3 rad onto +x
    (with the lean) or π/2 + 0.3 rad onto -x (against it).

    ## Action Space
    ``Discrete(25)``: slot ``i = 4 p + m`` pairs placement ``p`` of (``side-x_high``,
    ``side+x_high``, ``top_edge-x``, ``top_edge+x``, ``side-x``, ``side+x``) with motion
    ``m`` of (``pivot+x``: rotate by ``rotation_step`` = 15° about the bottom +x edge,
    top towards +x; ``pivot-x``: the mirror; ``+x``, ``-x``: slide 2.5 cm along the
    block's x axis). Masked / out-of-range actions are no-ops with
    ``info["invalid_action"] = True``.

    The last slot, ``24`` (``held/release``), opens the fingers: the holding
    fingertips back off and park and the physics goes on (the object may fall back
    or drop). It is valid exactly while fingertips hold the object. After a
    primitive the fingers keep holding exactly when the object could not rest on
    its environment contacts alone (AMP's quasi-static model; no goal is read).

    ## Observation Space
    ``Box(float32, (219,))``: rows 0-16 as in :class:`~amp_gym.envs.push_box.PushBoxEnv`
    (goal position error in world and object frames (m), rotation vector to the goal
    (world, rad), goal_distance (m), number of environment contacts, six face-contact
    flags), then:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 17 | tilt of the block's z axis towards world +x | -π | π | rad |
    | 18 | goal side (+1: on +x, -1: on -x) | -1 | 1 | 1 |
    | 19 + 8i | slot i: mask bit | 0 | 1 | flag |
    | 20-25 + 8i | slot i: unit certificate ``[v, L w] / ‖·‖`` | -1 | 1 | object |
    | 26 + 8i | slot i: cos(certificate, twist to the goal) | -1 | 1 | 1 |

    Slot 24 (release): mask bit = fingertips hold the object; certificate and cosine 0.

    ## Rewards
    ``10 × (goal_distance before - after) + 10`` on success ``- 0.01`` per step
    (``- 0.1`` more if invalid, ``- 1`` on a blow-up); ``goal_distance`` = half the
    block's height (m) × the angle between its z axis and the goal's.

    ## Starting State
    The block upright at the table centre; the goal side uniform in {+x, -x} (option
    ``goal_side`` fixes it).

    ## Episode End
    Terminated: the block lies within 10° of the goal and is at rest; it fell off the
    table; the physics diverged. Truncated: after 20 steps.

    ## Arguments
    :data:`~amp_gym.envs.base.COMMON_OPTIONS` (``object_shape`` ``"block"`` or
    ``"rhomboid"``, ...) plus ``rotation_step`` (rad), ``translation_step`` (m),
    ``goal_side`` (+1, -1 or None).

    ## Info
    docs/env_contract.md's keys, plus ``failure``, ``diverged``, ``execution_error``,
    ``plan_knots``, ``n_env_contacts``.

    ## Version History
    * v0: first version. The rhomboid's goal was first a ±π/2 turn, which leaves it on
      an edge (unreachable within 10°); it now lays the side face flat.
    """

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(PivotBlockTask, render_mode=render_mode, **options)
