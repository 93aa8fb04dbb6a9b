"""The task side of an env (dm_control's ``Task``): motions, goals, observation extras, reward.

A :class:`Task` defines what an env asks for (motions, goals, observation extras, reward)
and reads only :class:`~amp_gym.sim.World` read-outs, stepping the physics only in
:meth:`Task.initialize_episode`; motions are small object-frame displacement twists
``ξ = [v, w]`` (m, rad) held for the primitive's horizon, world frame z up with the table
top at z = 0 (docs/simulation.md#envs-task).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from amp_gym.envs.moved import moved_names
from amp_gym.envs.options import CommonOptions
from amp_gym.envs.variation import (
    OBJECT_KEYS,
    Range,
    nominal_parameters,
    object_variation,
    scaled_object,
)
from amp_gym.errors import InvalidOption, did_you_mean
from amp_gym.sim import Layout, ObjectSpec, Placement, PlacementGroup, TableSpec, World
from amp_gym.sim.transforms import quaternion_conjugate, quaternion_multiply, rotation_matrix
from amp_gym.types import FloatArray

if TYPE_CHECKING:
    from amp_gym.envs.observation import ObservationRow

__all__ = ["Motion", "Task", "rotation_vector", "yaw_of", "wrap_angle"]

__getattr__ = moved_names(__name__)

_LENGTH_SCALE = 0.05  # m: the default size that converts angle errors into metres


@dataclass(frozen=True)
class Motion:
    """A desired object motion for one env step (the second half of a slot).

    Attributes:
        name: Short name, e.g. ``"+x"``, ``"yaw+"``, ``"pivot+x"``, ``"lift"``.
        linear: Displacement of the pivot point (or the object origin without pivot),
            shape (3,), in ``frame`` (m).
        angular: Rotation vector, shape (3,), in ``frame`` (rad).
        frame: ``"object"`` or ``"world"``.
        pivot: A point fixed in the object frame, shape (3,) (m), that moves by
            ``linear``; None for the object origin.
        separating: Only primitives that separate every environment contact (cs-mode
            all ``'+'``) fill the slot: a lift off the environment, never a lever that
            keeps an edge or a corner down.
    """

    name: str
    linear: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frame: str = "object"
    pivot: tuple[float, float, float] | None = None
    separating: bool = False

    def displacement(self, quaternion: FloatArray) -> FloatArray:
        """The displacement twist of this motion at an object orientation.

        Args:
            quaternion: Object orientation, shape (4,), xyzw, world frame.

        Returns:
            ``ξ = [v, w]``, shape (6,), object frame (m, rad): ``v`` is the displacement
            of the object origin, ``w`` the rotation vector.
        """
        v = np.asarray(self.linear, dtype=np.float64)
        w = np.asarray(self.angular, dtype=np.float64)
        if self.frame == "world":
            R = rotation_matrix(quaternion)
            v, w = R.T @ v, R.T @ w
        if self.pivot is not None:
            v = v - np.cross(w, np.asarray(self.pivot, dtype=np.float64))
        return np.concatenate([v, w])


class Task:
    """Base task: the problem an env poses on a :class:`~amp_gym.sim.World`.

    Subclasses set the class attributes and override the methods marked as such.

    Attributes:
        name: Task name (the env id is ``amp_gym/<name>-v1``).
        shapes: Object shapes the task accepts; the first is the default.
        placements: The placement groups the slots use: kinds and faces of the
            placements generated from the object's geometry
            (:func:`~amp_gym.sim.candidate_placements`), never coordinates.
        motions: The desired motions of the slots (built by :meth:`make_motions`).
        table_friction: Default lateral friction of the table.
        slot_pairs: ``(group name, motion name)`` pairs, or None for every combination
            (groups outer, motions inner).
        options_class: The task's options: :class:`~amp_gym.envs.options.CommonOptions`
            or a subclass with the task's own fields (``gym.make`` keyword arguments).
        variation: The quantities drawn per episode, in draw order
            (:mod:`amp_gym.envs.variation`): the seven object factors plus the task's own
            (the base class: the seven fixed at 1, nothing varies).
        goal: The episode's goal, set by :meth:`initialize_episode`: a dict of arrays.
        options: The resolved env options (an ``options_class`` instance, frozen);
            ``options.randomize`` holds the active ranges ``{key: (low, high)}``.
        parameters: This episode's drawn quantities ``{key: value}`` (every key of
            :attr:`variation`; nominal before the first reset).
        object: This episode's object (the nominal one scaled by :attr:`parameters`).

    Args:
        options: The resolved env options
            (:func:`~amp_gym.envs.options.resolve_options`).
    """

    name = "Task"
    shapes: tuple[str, ...] = ("box",)
    placements: tuple[PlacementGroup, ...] = ()
    slot_pairs: tuple[tuple[str, str], ...] | None = None
    options_class: type[CommonOptions] = CommonOptions
    variation: Mapping[str, Range] = object_variation(**dict.fromkeys(OBJECT_KEYS, (1.0, 1.0)))
    table_friction: float = 0.5

    def __init__(self, options: CommonOptions) -> None:
        self.options = options
        self.goal: dict[str, FloatArray] = {}
        self.parameters: dict[str, float] = nominal_parameters(self.variation)
        self.object: ObjectSpec = scaled_object(self.nominal_object(), self.parameters)
        self.motions: tuple[Motion, ...] = self.make_motions()

    def begin_episode(self, parameters: Mapping[str, float]) -> ObjectSpec:
        """Take an episode's drawn quantities: set :attr:`parameters`, :attr:`object`, motions.

        Motions that pivot about an edge follow the episode's size.

        Args:
            parameters: ``{key: value}`` for every key of :attr:`variation`.

        Returns:
            The episode's object spec.
        """
        self.parameters = dict(parameters)
        self.object = scaled_object(self.nominal_object(), self.parameters)
        self.motions = self.make_motions()
        return self.object

    def nominal_object(self) -> ObjectSpec:
        """The object of the options, the task's defaults filled in, before any variation.

        From ``object_shape``, ``object_size``, ``object_mass``, ``object_friction``.

        Raises:
            InvalidOption: A shape the task does not accept.
        """
        s = self.options
        shape = s.object_shape or self.shapes[0]
        if shape not in self.shapes:
            more = did_you_mean(shape, self.shapes)
            raise InvalidOption(
                f"object_shape: expected one of {', '.join(self.shapes)} for {self.name}, "
                f"got {shape!r}{more}"
            )
        return ObjectSpec(
            shape=shape,
            size=s.object_size or self.default_size(shape),
            mass=s.object_mass or self.default_mass(shape),
            lateral_friction=float(s.object_friction),
        )

    def make_motions(self) -> tuple[Motion, ...]:
        """The desired motions of the slots, from :attr:`options` (override)."""
        return ()

    def default_size(self, shape: str) -> tuple[float, float, float] | None:
        """Object size (m) when the ``object_size`` option is None (None: the shape's)."""
        return None

    def default_mass(self, shape: str) -> float | None:
        """Object mass (kg) when the ``object_mass`` option is None (None: the shape's)."""
        return None

    def camera(self) -> dict[str, Any]:
        """Keyword arguments of :meth:`World.render` (distance, yaw, pitch, target)."""
        return {"distance": 0.6, "yaw": 45.0, "pitch": -35.0, "target": (0.0, 0.0, 0.03)}

    def is_failure(self, world: World) -> bool:
        """Whether the episode failed beyond repair (default: the object fell off the table)."""
        return bool(world.object_pose()[0][2] < 0.0)

    def layout(self, obj: ObjectSpec, table_friction: float, fingertips: Sequence[Any]) -> Layout:
        """The world layout for an object: by default the object alone on the table.

        Task-specific drawn quantities (e.g. an obstacle's gap) are in :attr:`parameters`.

        Args:
            obj: The object spec (shape, size, mass, friction already chosen).
            table_friction: PyBullet lateral friction of the table.
            fingertips: The fingertip specs.
        """
        return Layout(
            object=obj,
            table=TableSpec(lateral_friction=table_friction),
            fingertips=tuple(fingertips),
        )

    # ------------------------------------------------------------- to override

    def initialize_episode(self, world: World, rng: np.random.Generator) -> None:
        """Place the object (at :attr:`parameters`' pose) and sample :attr:`goal` (override).

        ``rng`` is the env's ``np_random``, for what the task samples beyond
        :attr:`variation` (e.g. a goal; it stays random under ``randomize=False``).
        """
        raise NotImplementedError

    def goal_pose(self, world: World) -> tuple[FloatArray, FloatArray]:
        """Goal pose of the object frame: position (3,) world (m), quaternion (4,) xyzw."""
        return self.goal["position"], self.goal["quaternion"]

    def goal_distance(self, world: World) -> float:
        """Weighted pose error to the goal (m; angles times the object's size) (override)."""
        raise NotImplementedError

    def desired_twist(self, world: World) -> FloatArray:
        """Displacement twist towards the goal, shape (6,), object frame (m, rad) (override)."""
        raise NotImplementedError

    def is_success(self, world: World) -> bool:
        """Whether the goal is reached (override)."""
        raise NotImplementedError

    def extra_rows(self) -> tuple[ObservationRow, ...]:
        """Task-specific observation rows (override with :meth:`extra_observation`)."""
        return ()

    def extra_observation(self, world: World) -> FloatArray:
        """Values of :meth:`extra_rows`, shape (n_extra,)."""
        return np.zeros(0)

    def placement_allowed(self, world: World, placement: Placement) -> bool:
        """A task-level filter of free placements (e.g. a gripper aperture limit)."""
        return True

    def release_after(self, cs_mode: str) -> bool | None:
        """Whether the fingertips let go after a primitive with this cs-mode (override).

        None (the default): the env's physical rule -- keep holding exactly when the
        object cannot rest on its environment contacts alone at the pose it reached
        (:meth:`PrimitiveEnv.stands_alone <amp_gym.envs.base.PrimitiveEnv.stands_alone>`).
        True / False force letting go / holding for this cs-mode; a task may force only
        what the physics of the mode motivates (e.g. a lift must hold), never from the
        goal.
        """
        return None

    # ------------------------------------------------------------- shared

    def get_state(self) -> dict[str, Any]:
        """The task's episode state (the goal), copied, for env snapshots."""
        return {k: np.array(v, copy=True) for k, v in self.goal.items()}

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore :meth:`get_state`'s result."""
        self.goal = {k: np.array(v, copy=True) for k, v in state.items()}

    def slot_list(self) -> list[tuple[PlacementGroup, Motion]]:
        """The slots: ``(placement group, motion)`` in a fixed order."""
        if self.slot_pairs is None:
            return [(g, m) for g in self.placements for m in self.motions]
        groups = {g.name: g for g in self.placements}
        by_name = {m.name: m for m in self.motions}
        return [(groups[g], by_name[m]) for g, m in self.slot_pairs]

    @property
    def length_scale(self) -> float:
        """The object's size ℓ (m) that converts angle errors into metres (default 5 cm)."""
        return _LENGTH_SCALE


# --------------------------------------------------------------------------- helpers


def rotation_vector(q_from: FloatArray, q_to: FloatArray) -> FloatArray:
    """Rotation vector of ``q_to ⊗ q_from⁻¹`` (world frame), shape (3,) (rad, norm <= π)."""
    q = quaternion_multiply(np.asarray(q_to), quaternion_conjugate(np.asarray(q_from)))
    if q[3] < 0.0:
        q = -q
    s = float(np.linalg.norm(q[:3]))
    if s < 1e-12:
        return np.zeros(3)
    angle = 2.0 * math.atan2(s, float(q[3]))
    return q[:3] / s * angle


def yaw_of(quaternion: FloatArray) -> float:
    """Yaw (rad, in (-π, π]) of an orientation: the heading of the object x axis."""
    R = rotation_matrix(quaternion)
    return math.atan2(R[1, 0], R[0, 0])


def wrap_angle(angle: float) -> float:
    """An angle wrapped into (-π, π] (rad)."""
    return math.atan2(math.sin(angle), math.cos(angle))
