"""Hand-written primitives (RAPS/MAPLE style): the AMP env's slots as fixed fingertip motions.

:class:`HandWrittenEnv` takes any :class:`~amp_gym.envs.task.Task` and keeps the AMP env's
slots, observation, reward, termination, info keys, snapshots and variation, but executes
each slot *(placement group, motion)* without AMP: no mode enumeration, no Problem 7.1, no
mode along the plan. The slot's placement is the group's free placement whose fingers push
hardest along the motion (:func:`push_score`), the fingertips follow the contact points of
the object moving rigidly by the slot's motion (:func:`~amp_gym.envs.executor.nominal_plan`,
tracked by the executor's :func:`~amp_gym.envs.executor.track_plan`), and the fingers keep
holding exactly when the object's centre of mass is not over its support polygon
(:func:`rests_on_support`, a geometric rule in place of the LP) (docs/simulation.md#baselines).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.executor import ExecutionResult, nominal_plan, track_plan
from amp_gym.envs.slots import Slot, SlotFill, scaled_twist
from amp_gym.envs.task import Task
from amp_gym.errors import InvalidOption
from amp_gym.scene import Scene
from amp_gym.sim import Layout, Placement, World
from amp_gym.types import FloatArray, Twist

__all__ = [
    "HAND_WRITTEN",
    "HandWrittenEnv",
    "HandWrittenFill",
    "nominal_fills",
    "push_score",
    "read_nominal_fills",
    "rests_on_support",
    "task_class",
]

#: ``info["primitive"]`` of an executed hand-written slot (there is no contact mode).
HAND_WRITTEN = "hand-written"

_SUPPORT_MARGIN = 1e-4  # m: the centre of mass must be this far inside the support polygon
_RANK_TOL = 1e-9  # m²: projected contact points spanning less area than this are collinear


@dataclass(frozen=True, eq=False)
class HandWrittenFill(SlotFill):
    """What a hand-written slot holds this step: its placement, no primitive.

    ``primitive`` and ``library`` are None; ``placement`` is the chosen free placement
    (None when the group has none free now), ``unit_twist`` the slot's motion in
    ``[v, L w]`` normalized, ``score`` its :func:`push_score`, ``progress`` the unit
    twist · the goal twist (scaled, m).
    """

    @property
    def filled(self) -> bool:
        """Whether the slot can execute now: its group has a free placement."""
        return self.placement is not None


def task_class(spec: str | type[Task]) -> type[Task]:
    """The task class of ``"module:Class"`` (e.g. ``"amp_gym.envs.push_box:PushBoxTask"``).

    Args:
        spec: An import path, or a :class:`~amp_gym.envs.task.Task` subclass (returned).

    Raises:
        InvalidOption: Not ``"module:Class"``, a module or class that does not exist, or
            not a Task subclass.
    """
    if isinstance(spec, type):
        cls: object = spec
    else:
        module, _, name = str(spec).partition(":")
        if not module or not name:
            raise InvalidOption(f"task: expected 'module:TaskClass', got {spec!r}")
        try:
            cls = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError) as exc:
            raise InvalidOption(f"task: cannot import {spec!r} ({exc})") from None
    if not (isinstance(cls, type) and issubclass(cls, Task)):
        raise InvalidOption(f"task: expected a Task subclass, got {spec!r}")
    return cls


def push_score(placement: Placement, displacement: Twist) -> float:
    """How hard a placement's fingers push along a motion: Σ_i n_i · (v + w × p_i) (m).

    The hand-written choice of a slot's placement: a fingertip can push, not pull, so the
    placement whose contact points move most into the object under the motion is the one
    a hand-written push, press or pivot uses (a grasp scores about 0 for a lift: its
    fingers squeeze and move along the faces).

    Args:
        placement: Contact points and inward normals, each shape (n_fingers, 3), object
            frame (m).
        displacement: Displacement twist ``[v, w]``, shape (6,), object frame (m, rad).

    Returns:
        The score (m); larger pushes harder.
    """
    xi = np.asarray(displacement, dtype=np.float64)
    moves = xi[:3] + np.cross(xi[3:], np.asarray(placement.points, dtype=np.float64))
    return float(np.sum(np.asarray(placement.normals, dtype=np.float64) * moves))


def nominal_fills(
    slots: Sequence[Slot],
    free: Sequence[Placement],
    motion_twists: Mapping[str, Twist],
    goal_twist: Twist,
    length_scale: float,
) -> list[HandWrittenFill]:
    """The hand-written slots now: each one's placement and its motion as the ranked twist.

    Per slot: among the free placements of its group, the one with the largest
    :func:`push_score` for the slot's motion (ties: the earlier in ``free``); the unit
    twist is the motion itself, ``[v, L w]`` normalized, and the progress its dot product
    with the goal twist (the AMP env's ``slot_progress`` with the motion in place of a
    certificate). No mode, no LP.

    Args:
        slots: The env's slots.
        free: The free placements (object frame), in tie-breaking order.
        motion_twists: Motion name -> displacement twist, shape (6,), object frame (m, rad).
        goal_twist: Displacement twist towards the goal, shape (6,), object frame (m, rad).
        length_scale: ``L`` (m) of the ``[v, L w]`` coordinates.

    Returns:
        One :class:`HandWrittenFill` per slot, in slot order.
    """
    goal = scaled_twist(goal_twist, length_scale)
    fills = []
    for slot in slots:
        motion = np.asarray(motion_twists[slot.motion.name], dtype=np.float64)
        members = [p for p in free if slot.group.contains(p)]
        if not members:
            fills.append(HandWrittenFill(slot))
            continue
        scores = [push_score(p, motion) for p in members]
        best = int(np.argmax(scores))  # first of the largest
        unit = scaled_twist(motion, length_scale)
        size = float(np.linalg.norm(unit))
        unit = unit / size if size > 0.0 else unit
        fills.append(
            HandWrittenFill(
                slot,
                placement=members[best],
                score=scores[best],
                progress=float(unit @ goal),
                unit_twist=unit,
            )
        )
    return fills


def rests_on_support(scene: Scene) -> bool:
    """Whether the centre of mass is over the support polygon of the upward contacts.

    The hand-written stability rule (no friction, no LP): the environment contacts whose
    normal has a component against gravity carry weight; projected along gravity, their
    convex hull must hold the centre of mass at least ``_SUPPORT_MARGIN`` inside. Fewer
    than three non-collinear support points (a point or an edge) do not support.

    Args:
        scene: Environment scene (no hand contacts), object frame: contact points (m)
            and normals (into the object), ``com`` (m) and ``gravity`` (m/s²).

    Returns:
        True when the object would rest there alone by this rule.
    """
    g = np.asarray(scene.gravity, dtype=np.float64)
    g_norm = float(np.linalg.norm(g))
    if g_norm == 0.0 or scene.n_contacts == 0:
        return False
    down = g / g_norm
    points = np.array([c.point for c in scene.contacts if float(np.dot(c.normal, -down)) > 0.0])
    if points.shape[0] < 3:
        return False
    e1 = np.cross(down, np.eye(3)[int(np.argmin(np.abs(down)))])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(down, e1)
    basis = np.stack([e1, e2], axis=1)  # (3, 2): the plane normal to gravity
    flat = points @ basis  # (n_support, 2), m
    centred = flat - flat.mean(axis=0)
    if float(np.linalg.det(centred.T @ centred)) <= _RANK_TOL**2:
        return False  # collinear: an edge
    try:
        hull = ConvexHull(flat)
    except QhullError:
        return False
    com = np.asarray(scene.com, dtype=np.float64) @ basis
    # hull.equations: [normal, offset] with normal · x + offset <= 0 inside, normal unit
    return bool(np.all(hull.equations[:, :2] @ com + hull.equations[:, 2] <= -_SUPPORT_MARGIN))


class HandWrittenEnv(PrimitiveEnv):
    """A task's AMP slots executed as hand-written fixed fingertip motions, without AMP.

    ## Description
    The same task, world, variation and slots as the task's AMP env
    (``amp_gym/<Task>-v1``), with RAPS/MAPLE-style hand-written primitives in place of
    AMP's: a slot *(placement group, motion)* always runs, with the group's free
    placement of the largest :func:`push_score`; the fingertips approach it from
    pre-contact and follow its contact points along the object's *nominal* rigid
    motion (the slot's displacement over the horizon, :func:`nominal_plan
    <amp_gym.envs.executor.nominal_plan>`), pressing ``press_depth`` into the surface,
    with the executor's tracking (:func:`track_plan
    <amp_gym.envs.executor.track_plan>`). Whether the object really moves that way is
    left to the physics: no contact mode, feasibility LP or mode check is computed,
    ever (no AMP runner call).

    After a slot the fingers keep holding exactly when :func:`rests_on_support` says the
    object could not rest alone (its centre of mass is not over the support polygon of
    its upward contacts); the release slot then opens them.

    ## Action Space
    ``Discrete(n_slots)``, the AMP env's slots in its order, the release action last.
    There are no masks: :meth:`action_masks` is all True, so PPO and MaskablePPO see the
    same action space. Two choices do nothing: a slot whose group has no placement free
    of the environment now, and the release action while nothing is held; both are the
    AMP env's no-op (``info["invalid_action"] = True``, its penalty).

    ## Observation Space
    The AMP env's rows (the task's docstring table), with each slot's rows filled from
    its hand-written motion: mask bit 1 when the group has a free placement, the
    motion's unit twist ``[v, L w] / ‖·‖`` (object frame) and its cosine with the twist to
    the goal.

    ## Rewards, Starting State, Episode End
    As the AMP env's (the same reward function of ``goal_distance``, the same success,
    failure and time limit).

    ## Info
    The AMP env's keys. ``primitive`` is ``"hand-written"`` (``"release"`` for the
    release action), ``certificate`` zeros, ``primitive_feasible`` True (not checked),
    ``plan_knots`` the knots of the nominal plan, ``library_size`` 0.

    ## Arguments
    ``gym.make("amp_gym/<Task>HandWritten-v1", **options)`` with the task's options.

    ## Version History
    * v1: first version (over the v1 tasks).

    Args:
        task: The task: its class or ``"module:Class"`` (:func:`task_class`).
        render_mode: As the AMP env's.
        world_factory: Builds the world from a layout (default :class:`~amp_gym.sim.World`).
        **options: The task's options.

    Raises:
        InvalidOption: A bad task, an unknown option or a bad value.
    """

    def __init__(
        self,
        task: str | type[Task],
        render_mode: str | None = None,
        *,
        world_factory: Callable[[Layout], World] = World,
        **options: Any,
    ) -> None:
        super().__init__(
            task_class(task), render_mode=render_mode, world_factory=world_factory, **options
        )

    def action_masks(self) -> np.ndarray:
        """Bool, shape (n_slots,): all True (hand-written primitives have no masks)."""
        return np.ones(self.n_slots, dtype=bool)

    def stands_alone(self) -> bool:
        """Whether the object rests alone by :func:`rests_on_support` (no LP)."""
        return rests_on_support(self.world.scene(hand_contacts=()))

    def _fill_slots(
        self, free: list[Placement], goal_twist: FloatArray
    ) -> tuple[Scene, list[SlotFill], int, dict[str, float]]:
        return read_nominal_fills(self, free, goal_twist)

    def _step_primitive(self, fill: SlotFill) -> tuple[str, FloatArray]:
        return HAND_WRITTEN, np.zeros(6)

    def _execute(
        self, fill: SlotFill, fingers: list[int], in_contact: bool, handover: tuple[int, ...]
    ) -> ExecutionResult:
        assert fill.placement is not None
        world = self.world
        displacement = fill.slot.motion.displacement(world.object_pose()[1])
        return track_plan(
            world,
            nominal_plan(world, fill.placement, displacement, self.execution),
            fill.placement,
            self.execution,
            fingers=fingers,
            in_contact=in_contact,
            handover=handover,
            release=self.stands_alone,
            on_substep=self._frame_hook(),
        )


def read_nominal_fills(
    env: PrimitiveEnv, free: Sequence[Placement], goal_twist: Twist
) -> tuple[Scene, list[SlotFill], int, dict[str, float]]:
    """An env's environment scene and :func:`nominal_fills` now, as the slot-filling step.

    Args:
        env: The env (its world, task motions and slots).
        free: The free placements (object frame).
        goal_twist: Displacement twist towards the goal, shape (6,), object frame (m, rad).

    Returns:
        ``(scene, fills, library_size, timing_ms)`` as :class:`PrimitiveEnv
        <amp_gym.envs.base.PrimitiveEnv>`'s slot filling returns them: the scene read
        from the world without hand contacts (object frame), one fill per slot, 0 (no
        library) and no stage times.

    Raises:
        SceneError: The world's state makes no valid scene (e.g. NaN).
    """
    scene = env.world.scene(hand_contacts=())
    quaternion = env.world.object_pose()[1]
    motions = {m.name: m.displacement(quaternion) for m in env.task.motions}
    fills: list[SlotFill] = list(
        nominal_fills(env.slots, free, motions, goal_twist, scene.length_scale)
    )
    return scene, fills, 0, {}
