"""Action slots and how AMP's libraries fill them: the ranking of primitives against motions.

A slot is a fixed pair *(placement group, desired object motion)* (docs/env_contract.md);
:func:`fill_slots` puts in each slot the best-ranked feasible primitive over all the free
placements of its group whose ranked twist has a positive dot product with the slot's
motion (AMP §7 ranking, subspace modes by ``P_V d``), recording the winning placement and
unit twist (docs/simulation.md#envs-slots).
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from amp_gym.amp import Primitive, PrimitiveLibrary, primitive_arrays, ranking_twists
from amp_gym.envs.moved import moved_names
from amp_gym.envs.task import Motion
from amp_gym.errors import InvalidOption
from amp_gym.sim import Placement, PlacementGroup
from amp_gym.types import FloatArray, Twist

__all__ = ["Slot", "SlotFill", "fill_slots", "make_slots", "scaled_twist"]

__getattr__ = moved_names(__name__)

_SCORE_TOL = 1e-6  # aligned: cos(unit ranked twist, motion) > this (absorbs round-off)
#: Cosines within this of the best are a tie, broken by order (placement, then primitive).
#: Exact ties are common (symmetric placements and modes); without a tolerance the last
#: bits of the products, which differ between CPUs' BLAS kernels, would pick the winner.
_TIE_TOL = 1e-9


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
    Ties (cosines within ``1e-9`` of the best) go to the earlier placement (``placements``
    order), then the earlier primitive (libraries are sorted by mode string), so that
    round-off, which differs from CPU to CPU, never picks the winner.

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
            # per motion, the first primitive whose aligned cosine ties the largest (-inf:
            # none), among all and among those separating every contact
            best = []
            for m in (masked[rows], masked_separating[rows]):
                i = np.argmax(m >= m.max(axis=0) - _TIE_TOL, axis=0)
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
            if choice is None or value[j] > choice[0] + _TIE_TOL:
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
        arrays = primitive_arrays(lib.primitives)  # builds no Primitive for a library's own
        C = np.array(arrays.certificates, dtype=np.float64)
        C[:, 3:] *= lib.scene.length_scale  # scaled_twist of every certificate at once
        separating = np.array(
            ["0" not in mode.partition("|")[0] for mode in arrays.modes], dtype=bool
        )
        cached = (C, list(arrays.subspaces), separating)
        _LIBRARY_ARRAYS[lib] = cached
    return cached
