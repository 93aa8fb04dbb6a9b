"""The PyBullet world (dm_control's "Physics"): layout, stepping, contacts, fingertips.

One :class:`World` owns one PyBullet client (``p.DIRECT``) and converts PyBullet's
conventions once: world frame z up, table top z = 0, SI units, quaternions ``[x, y, z, w]``,
contact read-outs in the object frame with normals into the object; it renders through
:attr:`World.camera` and reports divergence by :meth:`World.step` raising
:class:`~amp_gym.errors.SimulationError` (docs/simulation.md#sim-world).
"""

from __future__ import annotations

import contextlib
import math
import tempfile
import weakref
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from amp_gym.quiet import c_output_silenced

with c_output_silenced(1, 2):  # PyBullet prints its build time on C's stderr
    import pybullet as p

from amp_gym.errors import InvalidOption, SimulationError
from amp_gym.scene import STANDARD_GRAVITY, HandContact, Scene
from amp_gym.sim.bullet import (
    CONTACT_DISTANCE,
    CONTACT_FRICTION_1,
    CONTACT_FRICTION_2,
    CONTACT_FRICTION_DIR_1,
    CONTACT_FRICTION_DIR_2,
    CONTACT_NORMAL_FORCE,
    CONTACT_NORMAL_ON_B,
    CONTACT_POSITION_ON_A,
    dynamics_info,
)
from amp_gym.sim.camera import Camera
from amp_gym.sim.contacts import (
    TOUCH_DISTANCE,
    EnvironmentContact,
    build_scene,
    combined_friction,
    combined_spinning_friction,
    contact_patch,
    hand_contact,
    snap_pose,
)
from amp_gym.sim.geometry import EnvironmentBox, Geometry, box_geometry
from amp_gym.sim.placements import (
    PLACEMENT_CLEARANCE,
    Placement,
    candidate_placements,
    free_placements,
)
from amp_gym.sim.specs import Layout
from amp_gym.sim.transforms import (
    quaternion_conjugate,
    quaternion_multiply,
    rotation_matrix,
    transform_points,
    yaw_quaternion,
)
from amp_gym.sim.urdf import box_urdf, object_urdf, sphere_urdf
from amp_gym.sim.validation import check_friction, check_positive, check_vector
from amp_gym.types import FloatArray
from amp_gym.validation import finite_number
from amp_gym.vec import cross3

__all__ = ["World", "DEFAULT_TIMESTEP", "STANDARD_GRAVITY"]

#: Physics time step (s): PyBullet's default, 240 Hz.
DEFAULT_TIMESTEP = 1.0 / 240.0
_N_SOLVER_ITERATIONS = 50  # PyBullet's default; stated so a change is deliberate
_LOAD_FLAGS = (
    p.URDF_USE_INERTIA_FROM_FILE  # our URDFs carry the exact inertia of the geometry
    | p.URDF_INITIALIZE_SAT_FEATURES  # face-based manifolds for the mesh (rhomboid)
    | p.URDF_USE_IMPLICIT_CYLINDER  # a true cylinder, not a hull of sampled points
)
_PARK_HEIGHT = 1.0  # m above the table: parked fingertips are out of every task's reach
_PARK_SPACING = 0.1  # m between parked fingertips (along world y)
# Divergence limits: beyond any motion the tasks produce, well short of a blow-up.
_FALL_DEPTH = 0.5  # m: object centre this far below the table top = fell off the table
_MAX_DISTANCE = 3.0  # m: object centre this far from the table centre = flew away
_MAX_SPEED = 20.0  # m/s
_MAX_ANGULAR_SPEED = 200.0  # rad/s


@dataclass
class _Fingertip:
    body: int
    constraint: int
    radius: float
    target: FloatArray  # world frame (m)
    max_force: float  # N


@dataclass(frozen=True)
class _Snapshot:
    targets: tuple[FloatArray, ...]
    max_forces: tuple[float, ...]
    time: float


class World:
    """A PyBullet world with a table, fixed boxes, one object and floating fingertips.

    Args:
        layout: What to build; the default is a box on the table and two fingertips.
        timestep: Physics time step (s), fixed.
        gravity: Magnitude of gravity (m/s^2), along world -z.

    Raises:
        InvalidOption: A non-positive timestep or a negative gravity.
        SimulationError: PyBullet could not start or refused to load a body.

    Example:
        >>> with World(Layout(object=ObjectSpec("book"))) as world:  # doctest: +SKIP
        ...     world.step(240)
        ...     scene = world.scene()
    """

    def __init__(
        self,
        layout: Layout | None = None,
        *,
        timestep: float = DEFAULT_TIMESTEP,
        gravity: float = STANDARD_GRAVITY,
    ) -> None:
        self._timestep = check_positive(timestep, "timestep", "s")
        self._gravity = finite_number(gravity, "gravity")
        if self._gravity < 0.0:
            raise InvalidOption(f"gravity: expected a magnitude >= 0 (m/s^2), got {gravity!r}")
        client = p.connect(p.DIRECT)
        if client < 0:
            raise SimulationError("pybullet: could not connect a DIRECT physics client")
        self._client: int | None = client
        self._finalizer = weakref.finalize(self, _disconnect, client)
        self._states: dict[int, _Snapshot] = {}
        self._tips: list[_Fingertip] = []
        self._env: list[tuple[int, EnvironmentBox, Geometry]] = []
        self._time = 0.0
        # the object pose read-outs since the last physics change (see _object_frame)
        self._base_pose: tuple[Any, Any] | None = None  # Bullet's (com, q_com)
        self._frame: tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None = None
        self.load(Layout() if layout is None else layout)

    # ----------------------------------------------------------------------- lifecycle

    def load(self, layout: Layout) -> None:
        """(Re)build the world from a layout: fingertips parked, object resting on the table.

        Every saved state is dropped (it described other bodies); the state right after
        loading is what :meth:`reset_context` returns to. Time restarts at 0.

        Args:
            layout: What to build.

        Raises:
            InvalidOption: ``layout`` is not a :class:`Layout`.
            SimulationError: PyBullet refused a body.
        """
        if not isinstance(layout, Layout):
            raise InvalidOption(f"layout: expected a Layout, got {type(layout).__name__}")
        cid = self._cid
        self._drop_states()
        p.resetSimulation(physicsClientId=cid)
        self._object_moved()
        p.setTimeStep(self._timestep, physicsClientId=cid)
        p.setGravity(0.0, 0.0, -self._gravity, physicsClientId=cid)
        p.setPhysicsEngineParameter(
            deterministicOverlappingPairs=1,
            numSolverIterations=_N_SOLVER_ITERATIONS,
            numSubSteps=0,
            physicsClientId=cid,
        )
        self._layout = layout
        self._time = 0.0
        self._env = []
        self._tips = []
        self._names: dict[str, int] = {}
        self._frictions: dict[int, float] = {}  # body -> lateral friction, as PyBullet holds it
        self._spinning: dict[int, float] = {}  # body -> spinning friction (m), likewise
        with tempfile.TemporaryDirectory(prefix="amp_gym_urdf_") as tmp:
            directory = Path(tmp)
            table = layout.table
            size = np.array([*table.size, table.thickness])
            table_box = EnvironmentBox(
                "table", size / 2.0, np.array([0.0, 0.0, -table.thickness / 2.0]), yaw_quaternion(0)
            )
            self._add_fixed(directory, table_box, box_urdf("table", size, kind="table"))
            self._set_friction("table", table.lateral_friction)
            for spec in layout.boxes:
                box = EnvironmentBox(
                    spec.name,
                    np.array(spec.size) / 2.0,
                    np.array(spec.position),
                    yaw_quaternion(spec.yaw),
                )
                self._add_fixed(directory, box, box_urdf(spec.name, spec.size))
                self._set_friction(spec.name, spec.lateral_friction)
            urdf, mesh = object_urdf(layout.object, mesh_filename="object.obj")
            if mesh is not None:
                (directory / "object.obj").write_text(mesh)
            self._object = self._load_urdf(directory / "object.urdf", urdf, fixed=False)
            self._names["object"] = self._object
            self._object_geometry = layout.object.geometry()
            self._set_friction("object", layout.object.lateral_friction)
            for i, tip in enumerate(layout.fingertips):
                body = self._load_urdf(
                    directory / f"fingertip{i}.urdf",
                    sphere_urdf(f"fingertip{i}", tip.radius, tip.mass),
                    fixed=False,
                )
                self._names[f"fingertip{i}"] = body
                self._set_friction(f"fingertip{i}", tip.lateral_friction, tip.spinning_friction)
                park = self._park_position(i)
                constraint = p.createConstraint(
                    parentBodyUniqueId=body,
                    parentLinkIndex=-1,
                    childBodyUniqueId=-1,
                    childLinkIndex=-1,
                    jointType=p.JOINT_FIXED,
                    jointAxis=[0.0, 0.0, 0.0],
                    parentFramePosition=[0.0, 0.0, 0.0],
                    childFramePosition=park.tolist(),
                    physicsClientId=cid,
                )
                self._tips.append(_Fingertip(body, constraint, tip.radius, park, tip.max_force))
        self._movers = (self._object, *(tip.body for tip in self._tips))  # divergence checks
        # Local inertial frame of the object's link (Bullet's base frame is the inertial one).
        info = dynamics_info(self._object, cid)
        self._inertial_position = np.array(info.local_inertial_position, dtype=np.float64)
        self._inertial_quaternion = np.array(info.local_inertial_orientation, dtype=np.float64)
        self._mass = float(info.mass)
        self._inertial_conjugate = quaternion_conjugate(self._inertial_quaternion)
        self.park_fingertips()
        position = np.array([*layout.object_xy, self._object_geometry.half_height])
        self.set_object_pose(position, yaw_quaternion(layout.object_yaw))
        self._camera = Camera(cid, self._names, self._object_geometry, self._movers)
        self._initial_state = self.save_state()

    def close(self) -> None:
        """Disconnect the PyBullet client. Idempotent; the world is unusable afterwards."""
        if self._client is None:
            return
        self._states.clear()
        self._client = None
        self._object_moved()
        self._finalizer()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._client is None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ----------------------------------------------------------------------- stepping

    @property
    def layout(self) -> Layout:
        """The layout the world was built from (fingertip and friction changes not included)."""
        return self._layout

    @property
    def timestep(self) -> float:
        """Physics time step (s)."""
        return self._timestep

    @property
    def time(self) -> float:
        """Simulated time since :meth:`load` (s); restored with a saved state."""
        return self._time

    def step(self, n_substeps: int = 1) -> None:
        """Advance the physics by ``n_substeps`` time steps, then check for divergence.

        Args:
            n_substeps: Number of physics steps (>= 1), each :attr:`timestep` long.

        Raises:
            InvalidOption: ``n_substeps`` is not a positive integer.
            SimulationError: The simulation diverged (see :meth:`divergence`).
        """
        if isinstance(n_substeps, bool) or not isinstance(n_substeps, (int, np.integer)):
            raise InvalidOption(f"n_substeps: expected a positive integer, got {n_substeps!r}")
        if n_substeps < 1:
            raise InvalidOption(f"n_substeps: expected a positive integer, got {n_substeps}")
        cid, step = self._cid, p.stepSimulation
        self._object_moved()
        for _ in range(int(n_substeps)):
            step(physicsClientId=cid)
        self._time += n_substeps * self._timestep
        reason = self.divergence()
        if reason is not None:
            raise SimulationError(f"physics diverged at t = {self._time:.4f} s: {reason}")

    def divergence(self) -> str | None:
        """Why the simulation counts as diverged, or None if it does not.

        Diverged: a non-finite pose or velocity of the object or a fingertip; an object
        speed above 20 m/s or 200 rad/s; the object's centre of mass more than 0.5 m below
        the table top (fell off) or more than 3 m from the table centre (flew away).
        Fingertips are not speed-checked: a far target is legitimately covered fast.
        """
        cid = self._cid
        get_pose, get_velocity = p.getBasePositionAndOrientation, p.getBaseVelocity
        object_position: tuple[float, ...] = ()
        isfinite = math.isfinite
        for index, body in enumerate(self._movers):
            # plain floats: this runs after every physics step
            position, quaternion = get_pose(body, physicsClientId=cid)
            linear, angular = get_velocity(body, physicsClientId=cid)
            # a finite sum has finite terms; an infinite one (NaN, inf, or an overflow of
            # finite terms) is looked at term by term
            if not isfinite(sum(position) + sum(quaternion) + sum(linear) + sum(angular)):
                values = (*position, *quaternion, *linear, *angular)
                if not all(map(isfinite, values)):
                    name = "object" if index == 0 else f"fingertip{index - 1}"
                    return f"{name} pose or velocity: expected finite values, got {list(values)}"
            if index == 0:
                object_position = position
                self._object_moved()  # read afresh: what the pose read-outs start from
                self._base_pose = (position, quaternion)
                speed, spin = math.hypot(*linear), math.hypot(*angular)
                if speed > _MAX_SPEED or spin > _MAX_ANGULAR_SPEED:
                    return (
                        f"object velocity: expected at most {_MAX_SPEED} m/s and "
                        f"{_MAX_ANGULAR_SPEED} rad/s, got {speed:.3g} m/s and {spin:.3g} rad/s"
                    )
        if object_position[2] < -_FALL_DEPTH:
            return (
                f"object position: fell off the table (z = {object_position[2]:.3f} m, "
                f"expected above {-_FALL_DEPTH} m)"
            )
        distance = math.hypot(*object_position)
        if distance > _MAX_DISTANCE:
            return (
                f"object position: flew away ({distance:.3f} m from the "
                f"table centre, expected within {_MAX_DISTANCE} m)"
            )
        return None

    def check_divergence(self) -> None:
        """Raise if the simulation diverged.

        Raises:
            SimulationError: With :meth:`divergence`'s reason and the simulated time.
        """
        reason = self.divergence()
        if reason is not None:
            raise SimulationError(f"physics diverged at t = {self._time:.4f} s: {reason}")

    # ----------------------------------------------------------------------- states

    def save_state(self) -> int:
        """Snapshot the simulation in memory (bodies, velocities, contacts, fingertip targets).

        Returns:
            A state id for :meth:`restore_state`; free it with :meth:`remove_state`.
        """
        state_id = int(p.saveState(physicsClientId=self._cid))
        self._states[state_id] = _Snapshot(
            targets=tuple(tip.target.copy() for tip in self._tips),
            max_forces=tuple(tip.max_force for tip in self._tips),
            time=self._time,
        )
        return state_id

    def restore_state(self, state_id: int) -> None:
        """Return to a saved state, re-issuing the fingertip targets saved with it.

        Args:
            state_id: From :meth:`save_state` (of this world, since the last :meth:`load`).

        Raises:
            InvalidOption: ``state_id`` is unknown or was removed.
        """
        snapshot = self._snapshot(state_id)
        p.restoreState(stateId=state_id, physicsClientId=self._cid)
        self._object_moved()
        # restoreState does not restore constraint targets: re-issue them.
        for tip, target, max_force in zip(
            self._tips, snapshot.targets, snapshot.max_forces, strict=True
        ):
            tip.target, tip.max_force = target.copy(), max_force
            self._issue_target(tip)
        self._time = snapshot.time

    def remove_state(self, state_id: int) -> None:
        """Free a saved state (the state :meth:`reset_context` uses cannot be removed).

        Raises:
            InvalidOption: ``state_id`` is unknown, already removed, or the initial state.
        """
        self._snapshot(state_id)
        if state_id == self._initial_state:
            raise InvalidOption(
                f"state_id: {state_id} is the world's initial state (used by reset_context)"
            )
        p.removeState(state_id, physicsClientId=self._cid)
        del self._states[state_id]

    @contextlib.contextmanager
    def reset_context(self) -> Iterator[World]:
        """Context manager: return to the state right after :meth:`load`.

        Inside the block the caller places things (object pose, fingertips); on exit,
        the fingertip targets are re-issued and divergence is checked.

        Yields:
            This world.

        Raises:
            SimulationError: The state set up in the block is diverged.
        """
        self.restore_state(self._initial_state)
        yield self
        for tip in self._tips:
            self._issue_target(tip)
        self.check_divergence()

    # ----------------------------------------------------------------------- object

    @property
    def object_geometry(self) -> Geometry:
        """The object's geometry, object frame."""
        return self._object_geometry

    def object_pose(self) -> tuple[FloatArray, FloatArray]:
        """Pose of the object frame.

        Returns:
            ``(position, quaternion)``: origin, shape (3,), world frame (m), and
            orientation, shape (4,), xyzw, world frame.
        """
        position, quaternion, _, _ = self._object_frame()
        return position.copy(), quaternion.copy()

    def _object_frame(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Object frame origin (3,), quaternion (4,), its rotation (3, 3) and the com (3,), world.

        Computed once per physics change (:meth:`_object_moved`) from Bullet's base pose,
        itself read once (the divergence check after a step reads it already); the arrays
        are shared: callers copy what they hand out.
        """
        frame = self._frame
        if frame is not None:
            self._cid  # noqa: B018  (raises once the client is closed)
            return frame
        raw = self._base_pose
        if raw is None:
            raw = p.getBasePositionAndOrientation(self._object, physicsClientId=self._cid)
        com, q_com = raw
        quaternion = quaternion_multiply(q_com, self._inertial_conjugate)
        R = rotation_matrix(quaternion)
        com = np.array(com)
        frame = self._frame = (com - R @ self._inertial_position, quaternion, R, com)
        return frame

    def _object_moved(self) -> None:
        """Forget the object pose read-outs: the physics changed (step, restore, teleport)."""
        self._base_pose = None
        self._frame = None

    def set_object_pose(
        self, position: FloatArray | Sequence[float], quaternion: FloatArray | Sequence[float]
    ) -> None:
        """Place the object frame (teleport) and zero its velocity.

        Args:
            position: Origin, shape (3,), world frame (m).
            quaternion: Orientation, shape (4,), xyzw, world frame (normalized here).

        Raises:
            InvalidOption: Wrong shape, non-finite values, or a zero quaternion.
        """
        position = check_vector(position, "position", 3, "m")
        quaternion = check_vector(quaternion, "quaternion", 4, "xyzw")
        norm = float(np.linalg.norm(quaternion))
        if norm == 0.0:
            raise InvalidOption("quaternion: expected a non-zero quaternion, got [0, 0, 0, 0]")
        quaternion = quaternion / norm
        q_com = quaternion_multiply(quaternion, self._inertial_quaternion)
        com = position + rotation_matrix(quaternion) @ self._inertial_position
        cid = self._cid
        self._object_moved()
        p.resetBasePositionAndOrientation(
            self._object, com.tolist(), q_com.tolist(), physicsClientId=cid
        )
        p.resetBaseVelocity(self._object, [0.0] * 3, [0.0] * 3, physicsClientId=cid)

    def object_velocity(self) -> tuple[FloatArray, FloatArray]:
        """Velocity of the object.

        Returns:
            ``(linear, angular)``: velocity of the object frame's origin, shape (3,),
            world frame (m/s), and angular velocity, shape (3,), world frame (rad/s).
        """
        linear, angular = p.getBaseVelocity(self._object, physicsClientId=self._cid)
        w = np.array(angular)
        position, _, R, _ = self._object_frame()
        com = position + R @ self._inertial_position  # as the pose read-out rounds it
        return np.array(linear) + cross3(w, position - com), w

    def object_mass(self) -> float:
        """The object's mass (kg)."""
        self._cid  # noqa: B018  (raises once the client is closed)
        return self._mass

    def set_object_mass(self, mass: float) -> None:
        """Change the object's mass (kg, > 0), scaling its inertia with it.

        Raises:
            InvalidOption: ``mass`` is not a positive number.
        """
        mass = check_positive(mass, "mass", "kg")
        self._object_moved()  # the inertial frame stays; forgotten all the same
        info = dynamics_info(self._object, self._cid)
        inertia = np.array(info.local_inertia_diagonal) * (mass / info.mass)
        p.changeDynamics(
            self._object,
            -1,
            mass=mass,
            localInertiaDiagonal=inertia.tolist(),
            physicsClientId=self._cid,
        )
        self._mass = float(dynamics_info(self._object, self._cid).mass)  # as PyBullet holds it

    def to_world(self, points: FloatArray) -> FloatArray:
        """Object-frame points, shape (n, 3) or (3,), to the world frame (m)."""
        return transform_points(points, *self.object_pose())

    # ----------------------------------------------------------------------- friction

    @property
    def body_names(self) -> tuple[str, ...]:
        """Names of the bodies: ``table``, the boxes, ``object``, ``fingertip0``, ..."""
        return tuple(self._names)

    def lateral_friction(self, body: str) -> float:
        """PyBullet lateral friction coefficient of a body (see :attr:`body_names`)."""
        self._cid  # noqa: B018  (raises once the client is closed)
        return self._frictions[self._body(body)]

    def set_lateral_friction(self, body: str, mu: float) -> None:
        """Change a body's lateral friction (>= 0); contacts use the product of two bodies'.

        The body's spinning friction stays as it is.

        Raises:
            InvalidOption: Unknown body name or a negative / non-finite ``mu``.
        """
        self._set_friction(body, check_friction(mu, "mu"), self.spinning_friction(body))

    def spinning_friction(self, body: str) -> float:
        """PyBullet spinning friction of a body (m; the fingertips' from their specs, else 0)."""
        self._cid  # noqa: B018  (raises once the client is closed)
        return self._spinning[self._body(body)]

    def torsional_friction(self, i: int) -> float:
        """Soft-finger ``γ`` (m) of fingertip ``i`` on the object, as Bullet combines it.

        :func:`~amp_gym.sim.combined_spinning_friction` of the two bodies: the object has
        no spinning friction of its own, so ``γ = s_tip · μ_obj``.
        """
        tip = f"fingertip{i}"
        return combined_spinning_friction(
            self.lateral_friction("object"),
            self.spinning_friction("object"),
            self.lateral_friction(tip),
            self.spinning_friction(tip),
        )

    # ----------------------------------------------------------------------- fingertips

    @property
    def n_fingertips(self) -> int:
        """Number of fingertips."""
        return len(self._tips)

    def fingertip_radius(self, i: int) -> float:
        """Radius (m) of fingertip ``i``."""
        return self._tip(i).radius

    def fingertip_position(self, i: int) -> FloatArray:
        """Centre of fingertip ``i``, shape (3,), world frame (m)."""
        position, _ = p.getBasePositionAndOrientation(self._tip(i).body, physicsClientId=self._cid)
        return np.array(position)

    def fingertip_target(self, i: int) -> FloatArray:
        """Where fingertip ``i`` is being driven, shape (3,), world frame (m)."""
        return self._tip(i).target.copy()

    def move_fingertip(self, i: int, position: FloatArray, max_force: float | None = None) -> None:
        """Drive fingertip ``i`` towards ``position``; the motion happens as :meth:`step` runs.

        The fingertip follows a fixed constraint whose world pivot is the target, with at
        most ``max_force``: a large jump is covered at whatever speed that force allows
        (metres per second for a few centimetres), so controllers should send nearby
        waypoints every step and use :meth:`teleport_fingertip` for free-space moves.

        Args:
            i: Fingertip index.
            position: Target centre, shape (3,), world frame (m).
            max_force: New force limit (N), or None to keep the current one.

        Raises:
            InvalidOption: Bad index, non-finite position, non-positive force.
        """
        tip = self._tip(i)
        tip.target = _finite_point(position)
        if max_force is not None:
            tip.max_force = check_positive(max_force, "max_force", "N")
        self._issue_target(tip)

    def teleport_fingertip(self, i: int, position: FloatArray) -> None:
        """Put fingertip ``i`` at ``position`` at rest and make it its target (no motion).

        Args:
            i: Fingertip index.
            position: Centre, shape (3,), world frame (m).

        Raises:
            InvalidOption: Bad index or non-finite position.
        """
        tip = self._tip(i)
        tip.target = check_vector(position, "position", 3, "m")
        cid = self._cid
        p.resetBasePositionAndOrientation(
            tip.body, tip.target.tolist(), [0.0, 0.0, 0.0, 1.0], physicsClientId=cid
        )
        p.resetBaseVelocity(tip.body, [0.0] * 3, [0.0] * 3, physicsClientId=cid)
        self._issue_target(tip)

    def park_fingertips(self) -> None:
        """Teleport every fingertip to its parking spot, 1 m above the table."""
        for i in range(len(self._tips)):
            self.park_fingertip(i)

    def park_fingertip(self, i: int) -> None:
        """Teleport fingertip ``i`` to its parking spot: 1 m above the table, at y = 0.1 i m.

        Raises:
            InvalidOption: Bad index.
        """
        self._tip(i)
        self.teleport_fingertip(i, self._park_position(i))

    def fingertip_normal_force(self, i: int) -> float:
        """Total normal force (N, >= 0) between fingertip ``i`` and the object, last step."""
        points = p.getContactPoints(
            bodyA=self._object, bodyB=self._tip(i).body, physicsClientId=self._cid
        )
        return float(sum(q[CONTACT_NORMAL_FORCE] for q in points))

    def fingertip_contact_force(self, i: int) -> FloatArray:
        """Force fingertip ``i`` applied on the object during the last step.

        Returns:
            Shape (3,), world frame (N): normal plus friction force, summed over the
            manifold points.
        """
        force = np.zeros(3)
        for q in p.getContactPoints(
            bodyA=self._object, bodyB=self._tip(i).body, physicsClientId=self._cid
        ):
            # Normal: +normalForce along contactNormalOnB (B -> A) acts on A, the object.
            # Friction: PyBullet does not flip the friction directions when it swaps the
            # pair to match the query; they act (+) on the pair's first body, the one
            # created first -- the object, loaded before the fingertips in load(). Pinned
            # by test_fingertip_friction_force_on_the_object_points_along_the_drag.
            force += (
                q[CONTACT_NORMAL_FORCE] * np.array(q[CONTACT_NORMAL_ON_B])
                + q[CONTACT_FRICTION_1] * np.array(q[CONTACT_FRICTION_DIR_1])
                + q[CONTACT_FRICTION_2] * np.array(q[CONTACT_FRICTION_DIR_2])
            )
        return force

    # ----------------------------------------------------------------------- contacts

    def environment_boxes(self) -> tuple[EnvironmentBox, ...]:
        """The fixed bodies (table first, then the layout's boxes), world frame."""
        return tuple(box for _, box, _ in self._env)

    def environment_contacts(self) -> tuple[EnvironmentContact, ...]:
        """Contacts between the object and the fixed bodies, from the last step.

        Per touching body, the contact polygon of :func:`~amp_gym.sim.contacts.contact_patch`
        (its corners, counter-clockwise about the normal), cut at the object's pose
        relative to the touching bodies snapped by :func:`~amp_gym.sim.contacts.snap_pose`;
        bodies in :meth:`environment_boxes` order.

        Returns:
            Contacts in the object frame, normals into the object, ``mu`` = product of the
            two lateral frictions.
        """
        cid = self._cid
        position, _, R_obj, _ = self._object_frame()  # shared arrays: read only
        mu_obj = self.lateral_friction("object")
        touching = []
        for body, box, geometry in self._env:
            # A = object, B = environment: contactNormalOnB points from B into A already.
            manifold = [
                q
                for q in p.getContactPoints(bodyA=self._object, bodyB=body, physicsClientId=cid)
                if q[CONTACT_DISTANCE] <= TOUCH_DISTANCE
            ]
            if manifold:
                touching.append((box, geometry, manifold))
        points = [  # world -> object frame, as inverse_transform_points
            (np.array([q[CONTACT_POSITION_ON_A] for q in m]) - position) @ R_obj
            for _, _, m in touching
        ]
        normals = [np.array([q[CONTACT_NORMAL_ON_B] for q in m]) @ R_obj for _, _, m in touching]
        rotations, positions, normals = snap_pose(
            self._object_geometry,
            [geometry for _, geometry, _ in touching],
            [R_obj.T @ box.rotation for box, _, _ in touching],
            [R_obj.T @ (box.position - position) for box, _, _ in touching],
            normals,
        )
        out: list[EnvironmentContact] = []
        for (box, geometry, _), x, n, R_env, t_env in zip(
            touching, points, normals, rotations, positions, strict=True
        ):
            patch, normal = contact_patch(self._object_geometry, geometry, R_env, t_env, x, n)
            mu = combined_friction(mu_obj, self.lateral_friction(box.name))
            out.extend(EnvironmentContact(box.name, c, normal.copy(), mu) for c in patch)
        return tuple(out)

    def fingertip_contact(self, i: int) -> HandContact | None:
        """Fingertip ``i``'s contact with the object from the last step, or None.

        Returns:
            A hand contact in the object frame: normal from the fingertip into the object,
            ``mu`` = product of the two lateral frictions, ``max_normal_force`` = the
            fingertip's force limit, ``torsional_friction`` = :meth:`torsional_friction`.
        """
        tip = self._tip(i)
        manifold = [
            q
            for q in p.getContactPoints(
                bodyA=self._object, bodyB=tip.body, physicsClientId=self._cid
            )
            if q[CONTACT_DISTANCE] <= TOUCH_DISTANCE
        ]
        if not manifold:
            return None
        position, _, R, _ = self._object_frame()  # shared arrays: read only
        # world -> object frame, as inverse_transform_points
        points = (np.array([q[CONTACT_POSITION_ON_A] for q in manifold]) - position) @ R
        normals = np.array([q[CONTACT_NORMAL_ON_B] for q in manifold]) @ R
        mu = combined_friction(
            self.lateral_friction("object"), self.lateral_friction(f"fingertip{i}")
        )
        return hand_contact(points, normals, mu, tip.max_force, self.torsional_friction(i))

    def hand_contacts(self) -> tuple[HandContact, ...]:
        """The contacts of the fingertips now touching the object, in fingertip order."""
        contacts = (self.fingertip_contact(i) for i in range(len(self._tips)))
        return tuple(c for c in contacts if c is not None)

    def scene(
        self,
        hand_contacts: Sequence[HandContact] | None = None,
        *,
        name: str = "pybullet",
        k: int = 2,
    ) -> Scene:
        """The current AMP scene in the object frame (DESIGN.md conventions).

        Args:
            hand_contacts: Fingertip contacts to include (object frame), e.g. from
                :meth:`placement_hand_contacts`; None takes :meth:`hand_contacts`.
            name: Scene name.
            k: Tangent dividing planes per contact.

        Returns:
            A validated scene: :meth:`environment_contacts`, the object's mass and centre
            of mass, and gravity rotated into the object frame.

        Raises:
            SceneError: The state cannot make a valid scene (e.g. a diverged simulation).
        """
        R = self._object_frame()[2]
        gravity = R.T @ np.array([0.0, 0.0, -self._gravity])
        return build_scene(
            self.environment_contacts(),
            self.hand_contacts() if hand_contacts is None else hand_contacts,
            mass=self.object_mass(),
            com=self._inertial_position,
            gravity=gravity,
            name=name,
            k=k,
        )

    # ----------------------------------------------------------------------- placements

    def candidate_placements(self) -> tuple[Placement, ...]:
        """The object's candidate placements, object frame (:mod:`~amp_gym.sim.placements`)."""
        return candidate_placements(self._layout.object)

    def free_placements(
        self,
        placements: Sequence[Placement] | None = None,
        clearance: float = PLACEMENT_CLEARANCE,
    ) -> tuple[Placement, ...]:
        """The placements whose fingertips would start clear of the environment now.

        Args:
            placements: Candidates (object frame); None takes those of
                :meth:`candidate_placements` that need no more fingertips than the world has.
            clearance: Required gap (m) between each fingertip sphere and every fixed body.

        Raises:
            InvalidOption: A placement needs more fingertips than the world has.
        """
        if placements is None:
            placements = tuple(
                c for c in self.candidate_placements() if c.n_fingers <= len(self._tips)
            )
        for placement in placements:
            if placement.n_fingers > len(self._tips):
                raise InvalidOption(
                    f"placement {placement.name!r}: needs {placement.n_fingers} fingertips, "
                    f"the world has {len(self._tips)}"
                )
        position, quaternion = self.object_pose()
        radii = [tip.radius for tip in self._tips]
        return free_placements(
            placements, position, quaternion, self.environment_boxes(), radii, clearance
        )

    def placement_hand_contacts(self, placement: Placement) -> tuple[HandContact, ...]:
        """A placement as hand contacts with the fingertips' friction and force limits.

        Finger j of the placement is fingertip j; its ``torsional_friction`` is
        :meth:`torsional_friction` (0 unless the fingertip has spinning friction).
        """
        mu_obj = self.lateral_friction("object")
        n = placement.n_fingers
        mus = [combined_friction(mu_obj, self.lateral_friction(f"fingertip{j}")) for j in range(n)]
        forces = [self._tip(j).max_force for j in range(n)]
        gammas = [self.torsional_friction(j) for j in range(n)]
        return placement.hand_contacts(mus, forces, gammas)

    def placement_targets(self, placement: Placement, standoff: float = 0.0) -> FloatArray:
        """World positions of the fingertip centres for a placement at the current pose.

        Args:
            placement: The placement (object frame); finger j is fingertip j.
            standoff: Extra distance (m) along each outward normal (pre-contact).

        Returns:
            Shape (n_fingers, 3), world frame (m).
        """
        radii = [self._tip(j).radius for j in range(placement.n_fingers)]
        return self.to_world(placement.fingertip_centres(radii, standoff))

    # ----------------------------------------------------------------------- rendering

    @property
    def camera(self) -> Camera:
        """This load's :class:`~amp_gym.sim.camera.Camera` (images and the goal marker).

        Raises:
            SimulationError: The world is closed.
        """
        self._cid  # noqa: B018  (raises once the client is closed)
        return self._camera

    def render(self, width: int = 320, height: int = 240, **view: Any) -> np.ndarray:
        """An RGB image, shape (height, width, 3) uint8 (``view``: ``Camera.render``'s keywords)."""
        return self.camera.render(width, height, **view)

    # ----------------------------------------------------------------------- helpers

    @property
    def _cid(self) -> int:
        if self._client is None:
            raise SimulationError("world: the PyBullet client is closed (World.close was called)")
        return self._client

    def _load_urdf(self, path: Path, text: str, *, fixed: bool, pose: Any = None) -> int:
        path.write_text(text)
        position, quaternion = pose if pose is not None else ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
        try:
            body = p.loadURDF(
                str(path),
                basePosition=list(position),
                baseOrientation=list(quaternion),
                useFixedBase=fixed,
                flags=_LOAD_FLAGS,
                physicsClientId=self._cid,
            )
        except p.error as exc:
            raise SimulationError(f"pybullet: cannot load {path.name} ({exc})") from None
        if not fixed:
            p.changeDynamics(
                body,
                -1,
                activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                physicsClientId=self._cid,
            )
        return body

    def _add_fixed(self, directory: Path, box: EnvironmentBox, urdf: str) -> None:
        body = self._load_urdf(
            directory / f"env{len(self._env)}.urdf",
            urdf,
            fixed=True,
            pose=(box.position.tolist(), box.quaternion.tolist()),
        )
        self._names[box.name] = body
        self._env.append((body, box, box_geometry(2.0 * box.half_extents)))

    def _set_friction(self, name: str, mu: float, spinning: float = 0.0) -> None:
        body = self._body(name)
        p.changeDynamics(
            body,
            -1,
            lateralFriction=mu,
            spinningFriction=spinning,
            rollingFriction=0.0,
            restitution=0.0,
            physicsClientId=self._cid,
        )
        # read back once: the values PyBullet holds (restoreState leaves dynamics alone)
        info = dynamics_info(body, self._cid)
        self._frictions[body] = float(info.lateral_friction)
        self._spinning[body] = float(info.spinning_friction)

    def _body(self, name: str) -> int:
        if name not in self._names:
            raise InvalidOption(f"body: expected one of {', '.join(self._names)}, got {name!r}")
        return self._names[name]

    def _tip(self, i: int) -> _Fingertip:
        if (
            isinstance(i, bool)
            or not isinstance(i, (int, np.integer))
            or not 0 <= i < len(self._tips)
        ):
            raise InvalidOption(
                f"i: expected a fingertip index in 0..{len(self._tips) - 1}, got {i!r}"
            )
        return self._tips[int(i)]

    def _park_position(self, i: int) -> FloatArray:
        return np.array([0.0, _PARK_SPACING * i, _PARK_HEIGHT])

    def _issue_target(self, tip: _Fingertip) -> None:
        p.changeConstraint(
            tip.constraint,
            jointChildPivot=tip.target.tolist(),
            jointChildFrameOrientation=[0.0, 0.0, 0.0, 1.0],
            maxForce=tip.max_force,
            physicsClientId=self._cid,
        )

    def _snapshot(self, state_id: int) -> _Snapshot:
        if state_id not in self._states:
            raise InvalidOption(
                f"state_id: expected a state saved since the last load and not removed, "
                f"got {state_id!r}"
            )
        return self._states[state_id]

    def _drop_states(self) -> None:
        for state_id in self._states:
            p.removeState(state_id, physicsClientId=self._cid)
        self._states.clear()


def _finite_point(position: Any) -> FloatArray:
    """A fingertip target as a new (3,) float64 array (m), validated as ``check_vector`` does.

    A (3,) float64 array of finite values (what the controllers send on every physics
    step) is checked with three float tests; anything else goes through ``check_vector``
    for its error messages.

    Raises:
        InvalidOption: Not 3 finite numbers (naming ``position``).
    """
    if (
        isinstance(position, np.ndarray)
        and position.dtype == np.float64
        and position.shape == (3,)
        and math.isfinite(float(position[0]) + float(position[1]) + float(position[2]))
    ):
        return position.copy()
    return check_vector(position, "position", 3, "m").copy()


def _disconnect(client: int) -> None:
    """Disconnect a client (run once, by close() or when the World is garbage-collected)."""
    if p.isConnected(physicsClientId=client):
        p.disconnect(physicsClientId=client)
