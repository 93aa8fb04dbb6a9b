"""Action slots and how AMP fills them: the scene read from the World, libraries, ranking.

A slot is a fixed pair *(placement group, desired object motion)* (docs/env_contract.md):
the group is a task's choice of placements by kind and face
(:class:`~amp_gym.sim.placements.PlacementGroup`, e.g. "off-centre on a side face, towards
a vertical edge"), never coordinates, so a slot means the same on every object size of an
env ("push off-centre on a side to turn yaw+"). Every env step, :class:`AmpRunner` reads
the object-frame scene from the World, enumerates the environment contact modes **once**,
runs AMP (Alg. 5) for every free placement of the task's groups (each placement's
sticking fingertips as hand contacts), and :func:`fill_slots` puts in each slot the
best-ranked feasible primitive over *all* the free placements of its group whose
ranked twist has a positive dot product with the slot's motion (AMP §7 ranking: unit
certificate · desired twist, in the length-scaled coordinates ``[v, L w]``). A mode with
no strict row (every contact contacting and sticking, e.g. a block tilted on its edge) has
a zero certificate but may move in its velocity subspace ``V``; it is ranked for each
motion ``d`` by ``P_V d``, the twist the executor then holds (:mod:`amp_gym.amp.subspace`).
The fill records which concrete placement won (``SlotFill.placement``; the step's
``info["placement"]``) and the unit twist it was ranked by (``SlotFill.unit_twist``, the
observation's per-slot twist rows).

Why groups and not one slot per placement: AMP runs once per free placement per step, and
the geometry generates ~80-90 placements per shape; a slot per (placement, motion) would
make the action space several hundred wide and its meaning depend on coordinates. A group
per *kind of contact* keeps the action space at (groups x motions) and AMP's cost at the
number of free placements the task's groups contain (a task picks the kinds that matter).

Scenes are snapped to a grid before AMP (points and normals to 1e-6, gravity to 1e-4 of
its magnitude), so AMP's answer is a function of the snapped scene. That makes the
optional memo cache (``amp_cache=True``: identical snapped scenes reuse their modes and
libraries) exact: a cached answer is the answer AMP would compute again.
"""

from __future__ import annotations

import json
import time
import warnings
import weakref
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from amp_gym.amp import Primitive, PrimitiveLibrary, generate_libraries, ranking_twists
from amp_gym.envs.task import Motion
from amp_gym.errors import AmpGymError, InvalidOption
from amp_gym.modes import ContactModes, enumerate_modes
from amp_gym.scene import HandContact, Scene, make_contacts, make_scene, scene_to_dict
from amp_gym.sim import Placement, PlacementGroup, World, combined_friction
from amp_gym.types import FloatArray, Twist

__all__ = [
    "Slot",
    "SlotFill",
    "AmpRunner",
    "fill_slots",
    "make_slots",
    "scaled_twist",
    "snap_gravity",
]

_POINT_DECIMALS = 6  # m: contact points and normals snapped to 1e-6
_GRAVITY_DECIMALS = 4  # gravity direction snapped to 1e-4 (relative to ‖g‖)
_SCORE_TOL = 1e-6  # aligned: cos(unit ranked twist, motion) > this (absorbs round-off)
_CACHE_SIZE = 256  # snapped scenes kept by the memo cache


@dataclass(frozen=True)
class Slot:
    """One action slot.

    Attributes:
        index: Action index.
        group: The placements the slot may use (by kind and face, fixed).
        motion: The desired object motion.
    """

    index: int
    group: PlacementGroup
    motion: Motion

    @property
    def name(self) -> str:
        """``"<group>/<motion>"``."""
        return f"{self.group.name}/{self.motion.name}"


@dataclass(frozen=True, eq=False)
class SlotFill:
    """What a slot holds this step.

    Attributes:
        slot: The slot.
        primitive: The best-ranked feasible primitive aligned with the motion over the
            group's free placements, or None.
        library: Its placement's library (the scene with the placement's hand contacts),
            or None for an empty slot.
        placement: The concrete placement of the group that holds the primitive (object
            frame), or None for an empty slot.
        score: Unit twist · the slot's motion twist (scaled, m), > 0 when filled.
        progress: Unit twist · the desired twist towards the goal (scaled, m);
            ``-inf`` for an empty slot (the contract's ``slot_progress``).
        unit_twist: The twist the primitive was ranked by for the slot's motion, in
            ``[v, L w]`` coordinates, normalized, shape (6,): its certificate, or for a
            mode without strict rows the projection ``P_V d`` of the motion onto its
            velocity subspace (:func:`~amp_gym.amp.ranking_twists`); zeros for an empty
            slot.
    """

    slot: Slot
    primitive: Primitive | None = None
    library: PrimitiveLibrary | None = None
    placement: Placement | None = None
    score: float = 0.0
    progress: float = -np.inf
    unit_twist: FloatArray = field(default_factory=lambda: np.zeros(6))

    @property
    def filled(self) -> bool:
        """Whether the slot holds a feasible primitive."""
        return self.primitive is not None


def scaled_twist(twist: Twist, length_scale: float) -> FloatArray:
    """Physical twist ``[v, w]`` -> ``[v, L w]`` (m/s or m, the ranking's coordinates)."""
    out = np.array(twist, dtype=np.float64, copy=True)
    out[3:] *= length_scale
    return out


class AmpRunner:
    """Scene reading and AMP for an env, with per-stage timing and an optional memo cache.

    Args:
        cs_method: cs-mode enumeration method (``"hull"`` or ``"brute"``).
        ss_method: ss-mode enumeration method (``"arrangement"``, ``"zonotope"``, ``"brute"``).
        cache: Reuse modes and libraries of identical snapped scenes (module docstring).
        model_mass: Mass (kg) AMP assumes, or None for the simulator's.
        model_fingertip_friction: Fingertip lateral friction AMP assumes, or None for the
            simulator's (the contact's coefficient is its product with the object's).
        lp_backend: Problem 7.1 back end (:func:`~amp_gym.amp.generate_primitives`):
            ``"daqp"`` (DAQP first, HiGHS when its answer fails its check) or ``"highs"``;
            the flags are the same, DAQP is faster.

    Attributes:
        timing_ms: Time of the last :meth:`run` per stage: ``"contacts"`` (reading the
            scene), ``"enumeration"``, ``"amp"`` (Problem 7.1 and the lattice walks),
            ``"slots"`` (ranking and filling).
        n_cache_hits: Libraries served from the cache (cumulative).
        n_fallbacks: Scenes on which the configured cs method raised an unexpected
            exception and the brute-force oracle enumerated them instead (cumulative;
            each one also raises a ``RuntimeWarning`` with the scene's JSON).
    """

    def __init__(
        self,
        cs_method: str = "hull",
        ss_method: str = "arrangement",
        cache: bool = False,
        model_mass: float | None = None,
        model_fingertip_friction: float | None = None,
        lp_backend: str = "daqp",
    ) -> None:
        self.cs_method = cs_method
        self.lp_backend = lp_backend
        self.ss_method = ss_method
        self.cache = cache
        self.model_mass = model_mass
        self.model_fingertip_friction = model_fingertip_friction
        self.timing_ms: dict[str, float] = {}
        self.n_cache_hits = 0
        self.n_fallbacks = 0
        self._modes: OrderedDict[bytes, ContactModes] = OrderedDict()
        self._libraries: OrderedDict[bytes, PrimitiveLibrary] = OrderedDict()

    # ------------------------------------------------------------------ scene

    def read_scene(self, world: World) -> Scene:
        """The snapped environment scene (no hand contacts), object frame.

        Raises:
            SceneError: The world's state makes no valid scene (e.g. NaN).
        """
        scene = world.scene(hand_contacts=())
        contacts = make_contacts(  # tangents derived again from the snapped normals
            _snap_rows([c.point for c in scene.contacts]),
            _snap_rows([c.normal for c in scene.contacts]),
            [c.mu for c in scene.contacts],
        )
        return make_scene(
            contacts,
            name=scene.name,
            k=scene.k,
            mass=scene.mass if self.model_mass is None else float(self.model_mass),
            com=np.round(scene.com, _POINT_DECIMALS) + 0.0,
            gravity=snap_gravity(scene.gravity),
        )

    def hand_contacts(self, world: World, placement: Placement) -> tuple[HandContact, ...]:
        """A placement's hand contacts with the model's friction and the force limits."""
        hands = world.placement_hand_contacts(placement)
        if self.model_fingertip_friction is None:
            return hands
        mu = combined_friction(world.lateral_friction("object"), self.model_fingertip_friction)
        # the world's hand contacts carry the fingertips' force limits (never None)
        forces = [cast(float, h.max_normal_force) for h in hands]
        return placement.hand_contacts([mu] * placement.n_fingers, forces)

    # ------------------------------------------------------------------ AMP

    def run(
        self, world: World, placements: Sequence[Placement]
    ) -> tuple[Scene, ContactModes, dict[str, PrimitiveLibrary]]:
        """Read the scene and generate one library per placement (modes enumerated once).

        Args:
            world: The world.
            placements: Free placements to run AMP for (object frame).

        Returns:
            ``(scene, modes, libraries)``: the environment scene, its contact modes, and
            placement name -> library.
        """
        t0 = time.perf_counter()
        scene = self.read_scene(world)
        hands = [self.hand_contacts(world, p) for p in placements]
        t1 = time.perf_counter()
        modes = self._enumerate(scene)
        t2 = time.perf_counter()
        libraries: dict[str, PrimitiveLibrary] = {}
        todo: list[int] = []
        keys: list[bytes] = []
        for i, (placement, hand) in enumerate(zip(placements, hands, strict=True)):
            if not self.cache:  # no memo: no key to build
                todo.append(i)
                continue
            key = _library_key(scene, hand)
            keys.append(key)
            if key in self._libraries:
                self._libraries.move_to_end(key)
                libraries[placement.name] = self._libraries[key]
                self.n_cache_hits += 1
            else:
                todo.append(i)
        if todo:
            fresh = generate_libraries(
                scene, [hands[i] for i in todo], modes=modes, lp_backend=self.lp_backend
            )
            for i, lib in zip(todo, fresh, strict=True):
                libraries[placements[i].name] = lib
                if self.cache:
                    self._remember(self._libraries, keys[i], lib)
        t3 = time.perf_counter()
        self.timing_ms = {
            "contacts": 1e3 * (t1 - t0),
            "enumeration": 1e3 * (t2 - t1),
            "amp": 1e3 * (t3 - t2),
        }
        return scene, modes, libraries

    def _enumerate(self, scene: Scene) -> ContactModes:
        key = _modes_key(scene)
        if self.cache and key in self._modes:
            self._modes.move_to_end(key)
            return self._modes[key]
        try:
            modes = enumerate_modes(scene, cs_method=self.cs_method, ss_method=self.ss_method)
        except AmpGymError:
            raise
        except Exception as error:  # noqa: BLE001 -- a bug in a fast method: use the oracle
            # An env step must not die mid-training on a bug in the fast method, but the
            # bug must not pass silently either: warn, count, and answer with the oracle.
            self.n_fallbacks += 1
            warnings.warn(
                f"cs method {self.cs_method!r} raised {type(error).__name__}: {error}; the "
                f"brute-force oracle enumerated this scene instead (scene: "
                f"{json.dumps(scene_to_dict(scene))})",
                RuntimeWarning,
                stacklevel=2,
            )
            modes = enumerate_modes(scene, cs_method="brute", ss_method=self.ss_method)
        if self.cache:
            self._remember(self._modes, key, modes)
        return modes

    @staticmethod
    def _remember(store: OrderedDict[bytes, Any], key: bytes, value: Any) -> None:
        store[key] = value
        while len(store) > _CACHE_SIZE:
            store.popitem(last=False)


def snap_gravity(gravity: FloatArray) -> FloatArray:
    """Gravity with its direction snapped to the grid of :meth:`AmpRunner.read_scene`.

    Args:
        gravity: Shape (3,) (or (2,)), any frame (m/s²).

    Returns:
        The same magnitude, direction rounded to 1e-4 per component.
    """
    g = np.asarray(gravity, dtype=np.float64)
    g_norm = float(np.linalg.norm(g))
    if g_norm == 0.0:
        return g.copy()
    return np.round(g / g_norm, _GRAVITY_DECIMALS) * g_norm + 0.0


def make_slots(
    pairs: Sequence[tuple[PlacementGroup, Motion]],
    candidates: Sequence[Placement],
    shape: str,
) -> tuple[Slot, ...]:
    """The env's slots, in order, checked against the object's candidate placements.

    Args:
        pairs: ``(group, motion)`` per slot, in action order (:meth:`Task.slot_list`).
        candidates: The object's candidate placements (any size of the shape).
        shape: The object's shape (for the message).

    Returns:
        ``Slot(i, group, motion)`` for each pair.

    Raises:
        InvalidOption: A group has no placement on this shape, or two slots share a name.
    """
    slots = tuple(Slot(i, group, motion) for i, (group, motion) in enumerate(pairs))
    for group in dict.fromkeys(slot.group for slot in slots):
        if not group.select(candidates):
            raise InvalidOption(
                f"placements: group {group.name!r} selects no placement of a {shape}"
            )
    names = [slot.name for slot in slots]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InvalidOption(f"slot_pairs: slots {dup} appear more than once")
    return slots


def fill_slots(
    slots: Sequence[Slot],
    libraries: Mapping[str, PrimitiveLibrary],
    placements: Mapping[str, Placement],
    motion_twists: Mapping[str, Twist],
    goal_twist: Twist,
    min_alignment: float = 0.0,
) -> list[SlotFill]:
    """Fill every slot with the best-ranked aligned feasible primitive of its group.

    For each slot, every free placement of its group with a library competes; among all
    their primitives whose ranked twist has a cosine with the slot's motion above
    ``min_alignment`` (and that separate every environment contact, for a separating
    motion), the one with the largest score (unit twist · motion, AMP §7) wins. The
    ranked twist is the certificate, or ``P_V d`` for a mode without strict rows
    (:func:`~amp_gym.amp.ranking_twists`).
    Ties go to the earlier placement (``placements`` order), then the earlier primitive
    (libraries are sorted by mode string).

    Args:
        slots: The env's slots.
        libraries: Placement name -> library, for the free placements only.
        placements: Placement name -> placement (object frame), the free ones, in the
            order that breaks ties.
        motion_twists: Motion name -> displacement twist, shape (6,), object frame (m, rad).
        goal_twist: Displacement twist towards the goal, shape (6,), object frame (m, rad).
        min_alignment: A primitive fills a slot only if the cosine between its ranking
            twist and the slot's motion exceeds this (0: the paper's positive dot product).

    Returns:
        One :class:`SlotFill` per slot, in slot order.
    """
    motion_index = {name: j for j, name in enumerate(motion_twists)}
    threshold = max(min_alignment, 0.0) + _SCORE_TOL
    motions = np.array([np.asarray(t, dtype=np.float64) for t in motion_twists.values()])
    columns = np.arange(len(motions))
    # Libraries with the same length scale share the scaled motions: their primitives are
    # ranked in one stack, row by row with the same arithmetic as one library at a time
    # (libraries with and without subspace modes apart: ranking_twists' array layout, a
    # view or a copy, changes the round-off of the products below).
    by_scale: dict[tuple[float, bool], list[str]] = {}
    for name in placements:  # placements order: it breaks ties
        lib = libraries.get(name)
        if lib is not None and len(lib) > 0:
            strict = all(s is None for s in _library_arrays(lib)[1])
            by_scale.setdefault((lib.scene.length_scale, strict), []).append(name)
    ranked: dict[str, _Ranked] = {}
    for (L, _), names in by_scale.items():
        arrays = [_library_arrays(libraries[name]) for name in names]
        D = motions.copy()
        D[:, 3:] *= L  # scaled_twist of every motion at once
        sizes = np.linalg.norm(D, axis=1)  # (n_motions,)
        unit = ranking_twists(
            np.vstack([C for C, _, _ in arrays]), [s for _, subs, _ in arrays for s in subs], D
        )
        cosines = np.einsum("pmd,md->pm", unit, D) / np.where(sizes > 0.0, sizes, 1.0)
        progress = unit @ scaled_twist(goal_twist, L)
        aligned = cosines > threshold
        masked = np.where(aligned, cosines, -np.inf)
        masked_separating = np.where(
            aligned & np.concatenate([sep for _, _, sep in arrays])[:, None], cosines, -np.inf
        )
        end = 0
        for name, (C, _, _) in zip(names, arrays, strict=True):
            rows = slice(end, end + len(C))
            end += len(C)
            # per motion, the first primitive with the largest aligned cosine (-inf: none),
            # among all and among those separating every contact
            best = []
            for m in (masked[rows], masked_separating[rows]):
                i = np.argmax(m, axis=0)
                best.append((i.tolist(), m[i, columns].tolist()))
            ranked[name] = _Ranked(
                unit=unit[rows],
                progress=progress[rows],
                sizes=sizes,
                best=best[0],
                best_separating=best[1],
            )
    ranked = {name: ranked[name] for name in placements if name in ranked}  # tie order
    members = {
        group: [name for name in ranked if group.contains(placements[name])]
        for group in dict.fromkeys(slot.group for slot in slots)
    }
    fills: list[SlotFill] = []
    for slot in slots:
        j = motion_index[slot.motion.name]
        choice: tuple[float, str, int] | None = None
        for name in members[slot.group]:
            # cosines, comparable across placements (each library has its own length scale)
            r = ranked[name]
            index, value = r.best_separating if slot.motion.separating else r.best
            if value[j] == -np.inf:  # no primitive aligned with the motion
                continue
            if choice is None or value[j] > choice[0]:
                choice = (value[j], name, index[j])
        if choice is None:
            fills.append(SlotFill(slot))
            continue
        cosine, name, i = choice
        r = ranked[name]
        fills.append(
            SlotFill(
                slot,
                primitive=libraries[name].primitives[i],
                library=libraries[name],
                placement=placements[name],
                score=cosine * float(r.sizes[j]),
                progress=float(r.progress[i, j]),
                unit_twist=r.unit[i, j].copy(),
            )
        )
    return fills


# --------------------------------------------------------------------------- helpers


@dataclass(frozen=True, eq=False)
class _Ranked:
    """One library's primitives, ranked against every motion (shapes: n_primitives rows)."""

    unit: FloatArray  # (n_primitives, n_motions, 6): unit ranked twists in [v, L w]
    progress: FloatArray  # (n_primitives, n_motions): unit twist · goal twist (scaled, m)
    sizes: FloatArray  # (n_motions,): norm of each scaled motion twist (m)
    # per motion: (primitive index, its cosine) of the best aligned primitive, -inf if none;
    # among all primitives and among those whose cs-mode separates every contact
    best: tuple[list[int], list[float]]
    best_separating: tuple[list[int], list[float]]


#: Per library (weakly held): certificates in [v, L w], shape (n, 6), the subspaces, and
#: whether each cs-mode separates every contact, shape (n,) -- fixed for a library.
_LIBRARY_ARRAYS: weakref.WeakKeyDictionary[
    PrimitiveLibrary, tuple[FloatArray, list[FloatArray | None], FloatArray]
] = weakref.WeakKeyDictionary()


def _library_arrays(
    lib: PrimitiveLibrary,
) -> tuple[FloatArray, list[FloatArray | None], FloatArray]:
    cached = _LIBRARY_ARRAYS.get(lib)
    if cached is None:
        C = np.array([p.certificate for p in lib.primitives], dtype=np.float64)
        C[:, 3:] *= lib.scene.length_scale  # scaled_twist of every certificate at once
        separating = np.array(["0" not in p.cs_mode for p in lib.primitives], dtype=bool)
        cached = (C, [p.subspace for p in lib.primitives], separating)
        _LIBRARY_ARRAYS[lib] = cached
    return cached


def _snap_rows(vectors: Sequence[FloatArray]) -> FloatArray:
    """3-vectors rounded to the scene grid (1e-6), shape (n, 3), without -0.0."""
    return np.round(np.array(vectors, dtype=np.float64).reshape(-1, 3), _POINT_DECIMALS) + 0.0


def _modes_key(scene: Scene) -> bytes:
    parts = [np.array([scene.k, scene.n_contacts], dtype=np.float64)]
    parts += [np.concatenate([c.point, c.normal]) for c in scene.contacts]
    return np.concatenate(parts).tobytes()


def _library_key(scene: Scene, hands: Sequence[HandContact]) -> bytes:
    parts = [np.frombuffer(_modes_key(scene), dtype=np.float64)]
    parts.append(np.array([c.mu for c in scene.contacts], dtype=np.float64))
    parts.append(np.array([scene.mass, *scene.com, *scene.gravity], dtype=np.float64))
    for h in hands:
        limit = -1.0 if h.max_normal_force is None else h.max_normal_force
        parts.append(np.array([*h.point, *h.normal, *h.tangent, h.mu, limit], dtype=np.float64))
    return np.concatenate(parts).tobytes()
