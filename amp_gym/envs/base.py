"""The Gymnasium env owning the loop: AMP every step, slots, execution, snapshots.

:class:`PrimitiveEnv` pairs a :class:`~amp_gym.envs.task.Task` with a
:class:`~amp_gym.sim.World` (from a factory) and implements docs/env_contract.md: every step
it runs AMP for the task's free placements, fills the slots, builds the observation, and on
an action executes and scores the slot's primitive; after a primitive the fingers keep
holding exactly when the object could not stand alone (:meth:`PrimitiveEnv.stands_alone`),
and options are the task's option dataclass fields (docs/simulation.md#envs-base).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from amp_gym.envs.amp_runner import AmpRunner
from amp_gym.envs.executor import (
    ExecutionResult,
    ExecutionSettings,
    execute_primitive,
    release_fingertips,
    settle,
)
from amp_gym.envs.frames import FrameRecorder, HumanWindow, episode_camera
from amp_gym.envs.moved import moved_names
from amp_gym.envs.observation import COMMON_ROWS, ObservationLayout, observe
from amp_gym.envs.options import resolve_options
from amp_gym.envs.reward import step_reward
from amp_gym.envs.slots import Slot, SlotFill, fill_slots, make_slots
from amp_gym.envs.snapshots import EnvSnapshot, SnapshotStore
from amp_gym.envs.task import Task
from amp_gym.envs.variation import draw_parameters
from amp_gym.errors import AmpGymError, InvalidOption, SceneError, SimulationError
from amp_gym.scene import Scene
from amp_gym.sim import FingertipSpec, Layout, Placement, World
from amp_gym.types import FloatArray

__all__ = ["PrimitiveEnv", "RELEASE_SLOT"]

#: Name of the last action slot: open the holding fingers (park them) and let the physics
#: go on. Valid (mask True) exactly while fingertips hold the object; its
#: ``slot_progress`` is 0 then (no planned motion), ``-inf`` otherwise.
RELEASE_SLOT = "held/release"

_RESET_SETTLE_SUBSTEPS = 30  # physics steps after placing the object at reset

__getattr__ = moved_names(__name__)


class PrimitiveEnv(gym.Env):
    """A Gymnasium env whose actions are AMP primitives in fixed slots (base class).

    Subclasses pass their :class:`~amp_gym.envs.task.Task` class; see the task envs
    (:class:`~amp_gym.envs.push_box.PushBoxEnv`, ...) for the documented spaces.

    Args:
        task_cls: The task class.
        render_mode: ``"rgb_array"`` (TinyRenderer frames) or ``"human"`` (a matplotlib
            window), or None. When set, the goal pose is drawn as a translucent green
            copy of the object; with ``"rgb_array"``, :meth:`step` also records a frame
            every ``render_substeps`` physics steps while the primitive executes
            (:meth:`take_frames`). With None, nothing is rendered.
        world_factory: Builds the world from the episode's layout (default:
            :class:`~amp_gym.sim.World`); a test passes a fake world's class.
        **options: The fields of the task's ``options_class`` (common and task-specific).

    Attributes:
        options: The resolved options (frozen; :mod:`amp_gym.envs.options`).
        observation_layout: Rows, offsets and bounds of the observation.
        render_camera: Overrides of the camera (keys of :meth:`World.render
            <amp_gym.sim.World.render>`: ``distance``, ``yaw``, ``pitch``, ``target``); by
            default each episode frames the object's start and its goal (the midpoint as
            target, a distance from the object's size and the goal's offset) seen from the
            task's ``camera()`` yaw and pitch.

    Raises:
        InvalidOption: An unknown option (named, with a did-you-mean) or a bad value.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}

    def __init__(
        self,
        task_cls: type[Task],
        render_mode: str | None = None,
        *,
        world_factory: Callable[[Layout], World] = World,
        **options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidOption(
                f"render_mode: expected one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        self.render_mode = render_mode
        self.options = resolve_options(task_cls, options)
        self.task = task_cls(self.options)
        s = self.options
        self._layout = self._episode_layout()
        self.world = world_factory(self._layout)
        self.execution = ExecutionSettings(horizon=float(s.horizon))
        self.runner = AmpRunner(
            cs_method=s.cs_method,
            ss_method=s.ss_method,
            cache=bool(s.amp_cache),
            model_mass=s.model_mass,
            model_fingertip_friction=s.model_fingertip_friction,
        )
        self.slots = self._make_slots()
        self.slot_names = (*(slot.name for slot in self.slots), RELEASE_SLOT)
        self.n_slots = len(self.slots) + 1
        self.release_action = self.n_slots - 1
        self._groups = tuple(dict.fromkeys(slot.group for slot in self.slots))
        layout = ObservationLayout((*COMMON_ROWS, *self.task.extra_rows()), self.n_slots)
        self.observation_layout = layout
        self.observation_rows = layout.rows
        self.observation_space = spaces.Box(layout.low, layout.high, dtype=np.float32)
        self.action_space = spaces.Discrete(self.n_slots)
        self._fills: list[SlotFill] | None = None
        self._obs = np.zeros(self.observation_space.shape, dtype=np.float32)
        self._info: dict[str, Any] = {}
        self._distance = 0.0
        self._n_steps = 0
        self._holding: tuple[str, tuple[int, ...]] | None = None
        self._snapshots = SnapshotStore()
        self.timing_ms: dict[str, float] = {}
        self._refresh_ms: dict[str, float] = {}  # stages of the last _refresh (ms)
        #: Steps whose planning raised an AmpGymError (a no-op) since the env was made;
        #: neither reset nor restore_state rewinds it. ``info["n_planning_errors"]``.
        self.n_planning_errors = 0
        self.render_camera: dict[str, Any] = {}
        self._camera: dict[str, Any] = dict(self.task.camera())
        self._recorder = FrameRecorder(self._render_frame, every=int(s.render_substeps))
        self._window = HumanWindow(self.task.name, self.metadata["render_fps"])

    # ------------------------------------------------------------------ gym API

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: draw the world's variation, build it, place the object, AMP.

        The task's :attr:`~amp_gym.envs.task.Task.variation` is drawn first (the active
        ranges of the ``randomize`` option, in declaration order; :attr:`parameters`),
        then the task places the object and samples its goal.

        Args:
            seed: Seeds :attr:`np_random` (the only randomness source).
            options: Not used; must be None or empty.

        Returns:
            ``(observation, info)``.

        Raises:
            InvalidOption: Non-empty ``options``.
        """
        super().reset(seed=seed)
        if options:
            raise InvalidOption(
                f"reset options: this env takes none, got {sorted(options)}; "
                "pass env options to gym.make instead"
            )
        self._drop_snapshots()
        rng = self.np_random
        self.task.begin_episode(
            draw_parameters(self.task.variation, self.options.randomize, rng)
        )
        self.slots = self._make_slots()  # motions pivoting about an edge follow the size
        # A fresh simulation every episode: restoreState leaves Bullet's warm-start
        # caches as they were, so a restored start is not bit-identical to a fresh one.
        self._layout = self._episode_layout()
        self.world.load(self._layout)
        with self.world.reset_context():
            self.task.initialize_episode(self.world, rng)
        self.world.step(_RESET_SETTLE_SUBSTEPS)
        settle(self.world, self.execution)
        self._n_steps = 0
        self._holding = None
        self._refresh()
        self._distance = float(self._info["goal_distance"])
        self._recorder.clear()
        if self.render_mode is not None:
            self._start_rendering()
        return self._obs.copy(), self._public_info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Execute the primitive in slot ``action`` (a no-op if masked or out of range).

        Returns:
            ``(observation, reward, terminated, truncated, info)``; ``truncated`` is
            always False (the time limit is the ``TimeLimit`` wrapper of ``gym.make``).

        Raises:
            gymnasium.error.ResetNeeded: ``step`` before the first ``reset``.
        """
        if self._fills is None:
            raise gym.error.ResetNeeded("Call reset before using step method.")
        t0 = time.perf_counter()
        self._n_steps += 1
        self._recorder.clear()
        index = _as_index(action, self.n_slots)
        if index == self.release_action and self._holding is not None:
            return self._release_step(t0)
        fill = self._fills[index] if index is not None and index < len(self._fills) else None
        step_info: dict[str, Any] = {
            "primitive": "",
            "placement": "",
            "certificate": np.zeros(6),
            "primitive_feasible": bool(fill is not None and fill.filled),
            "invalid_action": fill is None or not fill.filled,
            "diverged": False,
            "plan_knots": 0,
            "execution_error": "",
            "n_planning_errors": self.n_planning_errors,
        }
        timing: dict[str, float] = {}
        if step_info["invalid_action"]:
            reward = step_reward(invalid=True)
            self._info = {**self._info, **step_info}
            self.timing_ms = {"total": 1e3 * (time.perf_counter() - t0)}
            self._record_final_frame()
            return self._obs.copy(), float(reward), False, False, self._public_info()
        assert fill is not None and fill.placement is not None
        primitive, certificate = self._step_primitive(fill)
        step_info.update(
            primitive=primitive, placement=fill.placement.name, certificate=certificate
        )
        try:
            fingers, in_contact, handover = self._finger_plan(fill.placement)
            result = self._execute(fill, fingers, in_contact, handover)
            if result.executed or not in_contact:
                self._holding = None if result.released else (fill.placement.name, result.fingers)
            step_info["plan_knots"] = int(result.n_knots_feasible)
            timing.update(result.timing_ms)
            self._refresh()
        except (SimulationError, SceneError) as exc:
            step_info["diverged"] = True
            step_info["execution_error"] = str(exc).splitlines()[0]
        except AmpGymError as exc:  # planning failed (solver, geometry): nothing moved
            step_info["execution_error"] = str(exc).splitlines()[0]
            self.n_planning_errors += 1
            step_info["n_planning_errors"] = self.n_planning_errors
            if self.n_planning_errors == 1:  # once per env; info counts the rest
                gym.logger.warn(
                    f"{type(self).__name__}: planning a step failed, executed as a no-op "
                    f"(counted in info['n_planning_errors']): {step_info['execution_error']}"
                )
            try:
                self._refresh()
            except (SimulationError, SceneError) as inner:
                step_info["diverged"] = True
                step_info["execution_error"] = str(inner).splitlines()[0]
        return self._finish_step(step_info, timing, t0)

    def _finish_step(
        self, step_info: dict[str, Any], timing: dict[str, float], t0: float
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Reward, termination, info, timing and the final frame of an executed step."""
        if step_info["diverged"]:
            reward = step_reward(diverged=True)
            terminated = True
            self._info = {**self._info, **step_info, "is_success": False}
        else:
            distance = float(self._info["goal_distance"])
            success = bool(self._info["is_success"])
            reward = step_reward(
                distance_before=self._distance, distance_after=distance, success=success
            )
            self._distance = distance
            terminated = success or bool(self._info["failure"])
            self._info = {**self._info, **step_info}
        timing.update(self._refresh_ms)
        timing["total"] = 1e3 * (time.perf_counter() - t0)
        self.timing_ms = timing
        if not step_info["diverged"]:
            self._record_final_frame()
        return self._obs.copy(), float(reward), terminated, False, self._public_info()

    def _release_step(self, t0: float) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The release action: the holding fingertips back off and park; physics goes on."""
        assert self._holding is not None
        name, tips = self._holding
        placement = {p.name: p for p in self.world.candidate_placements()}[name]
        step_info: dict[str, Any] = {
            "primitive": "release",
            "placement": name,
            "certificate": np.zeros(6),
            "primitive_feasible": True,
            "invalid_action": False,
            "diverged": False,
            "plan_knots": 0,
            "execution_error": "",
        }
        timing: dict[str, float] = {}
        t1 = time.perf_counter()
        try:
            release_fingertips(self.world, tips, placement, self.execution, self._frame_hook())
            timing["physics"] = 1e3 * (time.perf_counter() - t1)
            self._holding = None
            self._refresh()
        except (SimulationError, SceneError) as exc:
            step_info["diverged"] = True
            step_info["execution_error"] = str(exc).splitlines()[0]
        return self._finish_step(step_info, timing, t0)

    def render(self) -> np.ndarray | None:  # type: ignore[override]  # gymnasium: unbound TypeVar
        """An RGB frame (``"rgb_array"``) or a window update (``"human"``); None otherwise.

        The frame shows the current state (the end of the last step), the goal marker
        and the fingertips still holding the object, if any.

        Returns:
            Shape (render_height, render_width, 3), uint8, for ``"rgb_array"``.
        """
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to gym.make")
            return None
        frame = self._render_frame()
        if self.render_mode == "rgb_array":
            return frame
        self._window.show(frame)
        return None

    def close(self) -> None:
        """Free the PyBullet client (and the window). Idempotent."""
        self._window.close()
        if not self.world.closed:
            self._snapshots.clear()
            self.world.close()

    @property
    def camera(self) -> dict[str, Any]:
        """The render camera now: the episode's framing with :attr:`render_camera` over it.

        Keys of :meth:`World.render <amp_gym.sim.World.render>`: ``distance`` (m), ``yaw``
        and ``pitch`` (degrees), ``target`` (world frame, m).
        """
        return {**self._camera, **self.render_camera}

    def take_frames(self) -> list[np.ndarray]:
        """The frames recorded by the last :meth:`reset` or :meth:`step`, then forgotten.

        With ``render_mode="rgb_array"``: after :meth:`reset`, its one frame; after
        :meth:`step`, a frame every ``render_substeps`` physics steps while the primitive
        executed (fingertips approaching, moving the object, settling), then the final
        state (what :meth:`render` returns), so at least one frame. Each call to
        :meth:`reset` or :meth:`step` starts a new list, so frames not taken are dropped
        (memory stays bounded). Empty for other render modes, or once taken.

        Returns:
            Frames of shape (render_height, render_width, 3), uint8, in time order.
        """
        return self._recorder.take()

    # ------------------------------------------------------------------ contract

    def action_masks(self) -> np.ndarray:
        """Bool, shape (n_slots,): the filled slots now, then the release action.

        The release action's bit is True while fingertips hold the object.
        """
        if self._fills is None:
            return np.zeros(self.n_slots, dtype=bool)
        return np.array([*(f.filled for f in self._fills), self._holding is not None])

    def stands_alone(self) -> bool:
        """Whether the object can rest on its environment contacts alone, now.

        Problem 7.1 (AMP's quasi-static model) for the scene read from the world without
        hand contacts, in the mode where every environment contact sticks: some contact
        forces in the friction cones balance gravity. False without environment
        contacts. Reads no goal (:meth:`AmpRunner.stands_alone
        <amp_gym.envs.amp_runner.AmpRunner.stands_alone>`).
        """
        return self.runner.stands_alone(self.world)

    def save_state(self) -> int:
        """Snapshot the whole env (physics, step count, goal, RNG, slots); returns a token.

        Tokens are valid until :meth:`remove_state` or the next :meth:`reset`.
        """
        if self._fills is None:
            raise gym.error.ResetNeeded("Call reset before save_state.")
        return self._snapshots.add(
            EnvSnapshot(
                world=self.world.save_state(),
                n_steps=self._n_steps,
                task=self.task.get_state(),
                rng=copy.deepcopy(self.np_random.bit_generator.state),
                fills=self._fills,
                obs=self._obs.copy(),
                info=dict(self._info),
                distance=self._distance,
                holding=self._holding,
            )
        )

    def restore_state(self, token: int) -> None:
        """Return to a snapshot of :meth:`save_state` (the token stays valid).

        Raises:
            InvalidOption: Unknown or removed token.
        """
        snap = self._snapshots.get(token)
        self.world.restore_state(snap.world)
        self._n_steps = snap.n_steps
        self.task.set_state(snap.task)
        self.np_random.bit_generator.state = copy.deepcopy(snap.rng)
        self._fills = snap.fills
        self._obs = snap.obs.copy()
        self._info = dict(snap.info)
        self._distance = snap.distance
        self._holding = snap.holding

    def remove_state(self, token: int) -> None:
        """Free a snapshot.

        Raises:
            InvalidOption: Unknown or removed token.
        """
        self.world.remove_state(self._snapshots.get(token).world)
        self._snapshots.pop(token)

    @property
    def parameters(self) -> dict[str, float]:
        """This episode's drawn quantities ``{key: value}`` (factors, m, rad).

        Every key of the task's :attr:`~amp_gym.envs.task.Task.variation`, in its order;
        nominal values for the ones that do not vary.
        """
        return dict(self.task.parameters)

    @property
    def fills(self) -> tuple[SlotFill, ...]:
        """What each slot holds now (primitive, placement, library), slot order."""
        return tuple(self._fills or ())

    # ------------------------------------------------------------------ rendering

    def _start_rendering(self) -> None:
        """At reset: goal marker, camera framing the object and its goal, first frame."""
        world = self.world
        goal_position, goal_quaternion = self.task.goal_pose(world)
        goal_position = np.asarray(goal_position, dtype=np.float64)
        world.camera.set_goal_marker(goal_position, goal_quaternion)
        size = float(np.mean(world.object_geometry.extents))
        self._camera = episode_camera(
            self.task.camera(), world.object_pose()[0], goal_position, size
        )
        if self.render_mode == "rgb_array":
            self._recorder.record(world.time)
        else:
            self.render()

    def _render_frame(self) -> np.ndarray:
        return self.world.render(
            int(self.options.render_width), int(self.options.render_height), **self.camera
        )

    def _frame_hook(self) -> Callable[[], None] | None:
        """The executor's ``on_substep``: records frames while rendering, else None."""
        if self.render_mode != "rgb_array":
            return None
        world = self.world
        return self._recorder.hook(lambda: world.time, world.timestep)

    def _record_final_frame(self) -> None:
        """After a step: the final state as the last frame (or the window update)."""
        if self.render_mode == "human":
            self.render()
        elif self.render_mode == "rgb_array":
            self._recorder.record_final(self.world.time)

    # ------------------------------------------------------------------ internals

    def _fill_slots(
        self, free: list[Placement], goal_twist: FloatArray
    ) -> tuple[Scene, list[SlotFill], int, dict[str, float]]:
        """AMP for the free placements, then the slots.

        Args:
            free: The free placements the slots' groups may use (object frame).
            goal_twist: Displacement twist towards the goal, shape (6,), object frame (m, rad).

        Returns:
            ``(scene, fills, library_size, timing_ms)``: the environment scene read (object
            frame), one fill per slot, the number of primitives over all libraries and the
            time (ms) of each stage (:attr:`AmpRunner.timing_ms
            <amp_gym.envs.amp_runner.AmpRunner.timing_ms>`, then ``"slots"``).
        """
        world = self.world
        scene, _, libraries = self.runner.run(world, free)
        t1 = time.perf_counter()
        quaternion = world.object_pose()[1]
        motion_twists = {m.name: m.displacement(quaternion) for m in self.task.motions}
        fills = fill_slots(
            self.slots,
            libraries,
            {p.name: p for p in free},
            motion_twists,
            goal_twist,
            min_alignment=float(self.options.min_alignment),
        )
        timing = {**self.runner.timing_ms, "slots": 1e3 * (time.perf_counter() - t1)}
        return scene, fills, int(sum(len(lib) for lib in libraries.values())), timing

    def _step_primitive(self, fill: SlotFill) -> tuple[str, FloatArray]:
        """``info["primitive"]`` and ``info["certificate"]`` of executing a filled slot."""
        assert fill.primitive is not None
        return fill.primitive.mode, np.array(fill.primitive.certificate, dtype=np.float64)

    def _execute(
        self, fill: SlotFill, fingers: list[int], in_contact: bool, handover: tuple[int, ...]
    ) -> ExecutionResult:
        """Execute a filled slot's primitive with the fingertips of :meth:`_finger_plan`."""
        assert fill.primitive is not None and fill.library is not None
        assert fill.placement is not None
        return execute_primitive(
            self.world,
            fill.primitive,
            fill.library.scene,
            fill.placement,
            fill.slot.motion.displacement(self.world.object_pose()[1]),
            self.execution,
            fingers=fingers,
            in_contact=in_contact,
            handover=handover,
            release=self._release_rule(fill.primitive.cs_mode),
            on_substep=self._frame_hook(),
        )

    def _release_rule(self, cs_mode: str) -> bool | Callable[[], bool]:
        """Whether the fingers let go after a primitive of this cs-mode.

        The task's forced choice, else the physical default rule: let go iff
        :meth:`stands_alone` at the end of the hold.
        """
        forced = self.task.release_after(cs_mode)
        return self.stands_alone if forced is None else bool(forced)

    def _finger_plan(self, placement: Any) -> tuple[list[int], bool, tuple[int, ...]]:
        """Which fingertips execute a placement: ``(fingers, in_contact, handover)``.

        Continuing at the held placement keeps the fingers in contact; a one-finger
        placement while one finger holds uses the other fingertip and hands over; any
        other change parks the holding fingers first.
        """
        n = placement.n_fingers
        if self._holding is None:
            return list(range(n)), False, ()
        name, held = self._holding
        if name == placement.name and len(held) == n:
            return list(held), True, ()
        if n == 1 and len(held) == 1 and self.world.n_fingertips > 1:
            return [1 - held[0]], False, held
        return list(range(n)), False, ()

    def _refresh(self) -> None:
        """Read the scene, run AMP for the free placements, fill slots, build obs and info."""
        world, task = self.world, self.task
        t0 = time.perf_counter()
        wanted = [
            p for p in world.candidate_placements() if any(g.contains(p) for g in self._groups)
        ]
        free = [p for p in world.free_placements(wanted) if task.placement_allowed(world, p)]
        t_free = time.perf_counter()
        goal_twist = task.desired_twist(world)
        scene, self._fills, library_size, timing = self._fill_slots(free, goal_twist)
        timing["contacts"] = timing.get("contacts", 0.0) + 1e3 * (t_free - t0)
        self._refresh_ms = timing
        self._obs = self._observation(scene, goal_twist)
        release = 0.0 if self._holding is not None else -np.inf
        progress = np.array([*(f.progress for f in self._fills), release], dtype=np.float32)
        self._info = {
            "action_mask": self.action_masks(),
            "slot_progress": progress,
            "slot_names": self.slot_names,
            "goal_distance": float(task.goal_distance(world)),
            "is_success": bool(task.is_success(world)),
            "failure": bool(task.is_failure(world)),
            "library_size": library_size,
            "n_env_contacts": int(scene.n_contacts),
        }

    def _observation(self, scene: Scene, goal_twist: FloatArray) -> np.ndarray:
        world, task = self.world, self.task
        position, quaternion = world.object_pose()
        goal_position, goal_quaternion = task.goal_pose(world)
        return observe(
            self.observation_layout,
            position=position,
            quaternion=quaternion,
            goal_position=goal_position,
            goal_quaternion=goal_quaternion,
            goal_distance=task.goal_distance(world),
            normals=np.array([c.normal for c in scene.contacts]).reshape(-1, 3),
            extra=task.extra_observation(world),
            fills=self._fills or (),
            holding=self._holding is not None,
            goal_twist=goal_twist,
            length_scale=scene.length_scale,
        )

    def _public_info(self) -> dict[str, Any]:
        info = dict(self._info)
        info["action_mask"] = np.array(info["action_mask"], dtype=bool, copy=True)
        info["slot_progress"] = np.array(info["slot_progress"], dtype=np.float32, copy=True)
        return info

    def _episode_layout(self) -> Layout:
        """The layout of the task's current :attr:`~amp_gym.envs.task.Task.parameters`."""
        s, p = self.options, self.task.parameters
        fingertips = tuple(
            FingertipSpec(
                lateral_friction=s.fingertip_friction * p["fingertip_friction"],
                max_force=s.fingertip_max_force,
                spinning_friction=s.fingertip_torsional_friction,
            )
            for _ in range(2)
        )
        table_friction = cast(float, s.table_friction)  # resolved: the task's if not given
        return self.task.layout(self.task.object, table_friction * p["table_friction"], fingertips)

    def _make_slots(self) -> tuple[Slot, ...]:
        return make_slots(
            self.task.slot_list(), self.world.candidate_placements(), self.task.object.shape
        )

    def _drop_snapshots(self) -> None:
        for snap in self._snapshots.clear():
            try:
                self.world.remove_state(snap.world)
            except InvalidOption:  # dropped by a world.load
                pass


# --------------------------------------------------------------------------- helpers


def _as_index(action: Any, n: int) -> int | None:
    """The slot index of an action, or None when it is not an integer in [0, n)."""
    try:
        arr = np.asarray(action)
    except Exception:  # noqa: BLE001 -- anything unusable is an invalid action
        return None
    if arr.shape not in ((), (1,)) or not np.issubdtype(arr.dtype, np.integer):
        if arr.shape in ((), (1,)) and np.issubdtype(arr.dtype, np.floating):
            value = float(arr.reshape(()))
            if value.is_integer() and 0 <= value < n:
                return int(value)
        return None
    value = int(arr.reshape(()))
    return value if 0 <= value < n else None
