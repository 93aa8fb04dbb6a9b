"""Autogeneration of manipulation primitives by a lattice walk (AMP Alg. 5).

AMP-CS walks the contacting–separating lattice bottom-up from its minimal elements,
breadth-first, and for each cs-mode not known infeasible AMP-SS walks its sliding–sticking
lattice bottom-up, depth-first, solving Problem 7.1 only where feasibility is still unknown
and propagating it by Prop. 7.2 (feasible downwards, infeasible upwards); it flags every
mode as the full-mode baseline (Alg. 4) does (docs/algorithms.md#amp-amp).

- Departure: parents are the higher (super-) modes, children the lower ones, the reverse of Alg. 5's listing (docs/algorithms.md#amp-amp).
- Departure: an infeasible cs-mode marks those above it infeasible only when it has the all-sticking ss-mode; ``paper_cs_propagation=True`` restores the literal rule (docs/algorithms.md#amp-amp).
"""

from __future__ import annotations

import weakref
from collections import deque
from dataclasses import dataclass, field

from amp_gym.amp.dynamics import ModeColumns
from amp_gym.amp.feasibility import ModeFeasibility
from amp_gym.amp.lp import FeasibilitySolver
from amp_gym.modes import ContactModes, Lattice
from amp_gym.types import FloatArray, ModeString

__all__ = ["amp", "amp_ss"]


def amp(
    modes: ContactModes, solver: FeasibilitySolver, *, paper_cs_propagation: bool = False
) -> ModeFeasibility:
    """Flag every contact mode feasible or not with as few LPs as Prop. 7.2 allows (AMP-CS).

    Args:
        modes: The scene's environment contact modes (cs lattice and ss lattices).
        solver: The Problem 7.1 solver of the scene with its hand contacts.
        paper_cs_propagation: Propagate an infeasible cs-mode to the cs-modes above it
            even when it has no all-sticking ss-mode, as the paper's listing does (not
            exact; see the module docstring).

    Returns:
        The :class:`ModeFeasibility` (every mode flagged, not only those visited);
        ``lp_solves`` counts this call's solves only.
    """
    solves0, fallbacks0, time0 = solver.n_solves, solver.n_cold_fallbacks, solver.time_s
    L_cs = modes.cs
    cs_plan = _walk_plan(L_cs, None)
    state: list[bool | None] = [None] * len(L_cs)
    ss_flags: dict[ModeString, dict[ModeString, bool]] = {}
    forces: dict[ModeString, FloatArray] = {}
    solved: list[ModeString] = []

    up = cs_plan.up
    visited = cs_plan.visited.copy()
    queue = deque(cs_plan.atoms)
    while queue:
        u = queue.popleft()
        if state[u] is False:  # Not-Feasible(u): marked by an infeasible sub-mode
            continue
        cs = cs_plan.signs[u]
        L_ss = modes.ss[cs]
        flags, cs_forces, cs_solved = amp_ss(cs, L_ss, solver)
        ss_flags[cs] = flags
        forces.update(cs_forces)
        solved.extend(cs_solved)
        state[u] = feasible = cs_forces != {}  # a feasible ss-mode has its λ
        conclusive = paper_cs_propagation or _walk_plan(L_ss, cs).sticking is not None
        if feasible or not conclusive:
            for v in up[u]:
                if not visited[v]:
                    queue.append(v)
                    visited[v] = True
        if not feasible and conclusive:
            _set_parents_infeasible(L_cs, u, state)

    cs_flags: dict[ModeString, bool] = {}
    for i, cs in enumerate(cs_plan.signs):
        cs_flags[cs] = bool(state[i])
        if cs not in ss_flags:  # never walked: infeasible by propagation
            ss_flags[cs] = dict.fromkeys(modes.ss[cs].signs, False)
    return ModeFeasibility(
        algorithm="amp",
        cs=cs_flags,
        ss={cs: ss_flags[cs] for cs in cs_plan.signs},
        forces=forces,
        solved=tuple(solved),
        lp_solves=solver.n_solves - solves0,
        n_cold_fallbacks=solver.n_cold_fallbacks - fallbacks0,
        lp_time_ms=1e3 * (solver.time_s - time0),
    )


def amp_ss(
    cs_mode: ModeString, L_ss: Lattice, solver: FeasibilitySolver
) -> tuple[dict[ModeString, bool], dict[ModeString, FloatArray], list[ModeString]]:
    """Flag the ss-modes of one cs-mode (AMP-SS of Alg. 5).

    Args:
        cs_mode: The cs-mode.
        L_ss: Its sliding–sticking lattice.
        solver: The Problem 7.1 solver.

    Returns:
        ``(flags, forces, solved)``: ss-mode -> feasible for every element of ``L_ss``;
        full mode -> ``λ`` (N) for the feasible ones; the full modes solved by LP, in order.
    """
    plan = _walk_plan(L_ss, cs_mode)
    signs, full, up = plan.signs, plan.full, plan.up
    above, below = plan.above, plan.below
    dynamics = solver.dynamics
    shape = (dynamics.n_contacts, dynamics.k, dynamics.hand_sizes)  # soft fingers: 4k columns
    columns = plan.columns.get(shape)
    if columns is None:
        columns = plan.columns[shape] = [None] * len(signs)
    decide = solver.solve
    # Modes as bits of two sets: not yet decided, and feasible. Every decision closes an
    # up-set (infeasible) or a down-set (feasible) at once, so a mode the walk meets
    # already decided has its whole up- or down-set decided too: no second propagation.
    unknown = (1 << len(signs)) - 1
    feasible = 0
    lam: list[FloatArray | None] = [None] * len(signs)
    solved: list[ModeString] = []
    visited = plan.visited.copy()
    queue = deque(plan.atoms)
    while queue:
        u = queue.popleft()
        bit = 1 << u
        if unknown & bit:  # Unknown-Feasibility(u)
            ss = signs[u]
            mode_columns = columns[u]
            if mode_columns is None:  # raises on mode strings that do not fit the scene
                mode_columns = columns[u] = dynamics.mode_columns(cs_mode, ss)
            result = decide(cs_mode, ss, mode_columns)
            solved.append(full[u])
            unknown ^= bit
            if not result.feasible:
                unknown &= ~above[u]  # Set-Parents-As-Infeasible
                continue
            feasible |= bit
            x = lam[u] = result.forces
            lower = below[u] & unknown  # Set-Children-As-Feasible, with u's λ
            unknown ^= lower
            feasible |= lower
            while lower:
                low = lower & -lower
                lam[low.bit_length() - 1] = x
                lower ^= low
        elif not feasible & bit:
            continue
        for v in up[u]:
            if not visited[v]:
                queue.appendleft(v)  # Push-Front: depth-first upward
                visited[v] = True
    flags = dict.fromkeys(signs, False)
    forces: dict[ModeString, FloatArray] = {}
    while feasible:  # in index order, as the lattice lists its modes
        low = feasible & -feasible
        i = low.bit_length() - 1
        flags[signs[i]] = True
        forces[full[i]] = lam[i]  # type: ignore[assignment]  # set with its bit
        feasible ^= low
    return flags, forces, solved


@dataclass(frozen=True, eq=False)
class _WalkPlan:
    """What every walk over one lattice reads, built once per lattice (and cs-mode).

    The libraries of one scene (one per fingertip placement) walk the same lattices with
    different solvers: their covers, up- and down-sets, starting modes and full mode
    strings are the same for all of them.

    Attributes:
        signs: The lattice's sign vectors (index i is element i).
        full: ``"cs|ss"`` of each element (its sign vector alone for the cs lattice).
        up: Covers of each element (indices of its super-modes one rank higher).
        above: Up-set of each element as a bit set (:attr:`Lattice.above_sets`).
        below: Down-set of each element as a bit set (:attr:`Lattice.below_sets`).
        atoms: The minimal elements, where a walk starts.
        visited: Per element, whether it starts the walk (True on ``atoms``); copied.
        sticking: Index of the all-sticking mode ``0…0``, or None (always None on the cs
            lattice, whose ``above`` and ``below`` are empty: its walk does not read them).
        columns: ``(n_contacts, k, hand_sizes)`` of a solver's dynamics -> the
            :class:`~amp_gym.amp.dynamics.ModeColumns` of each element (None until a walk
            needs it); filled by the walks.
    """

    signs: tuple[ModeString, ...]
    full: tuple[ModeString, ...]
    up: tuple[tuple[int, ...], ...]
    above: tuple[int, ...]
    below: tuple[int, ...]
    atoms: tuple[int, ...]
    visited: list[bool]
    sticking: int | None
    columns: dict[tuple[int, int, tuple[int, ...]], list[ModeColumns | None]] = field(
        default_factory=dict
    )


#: Walk plans per lattice, then per cs-mode (None for the cs lattice); dropped with it.
_PLANS: weakref.WeakKeyDictionary[Lattice, dict[ModeString | None, _WalkPlan]] = (
    weakref.WeakKeyDictionary()
)


def _walk_plan(lattice: Lattice, cs_mode: ModeString | None) -> _WalkPlan:
    """The :class:`_WalkPlan` of the ss lattice of ``cs_mode``, or of the cs lattice (None)."""
    plans = _PLANS.get(lattice)
    if plans is None:
        plans = _PLANS[lattice] = {}
    plan = plans.get(cs_mode)
    if plan is None:
        signs = lattice.signs
        atoms = tuple(lattice.minimal())
        visited = [False] * len(signs)
        for u in atoms:
            visited[u] = True
        ss = cs_mode is not None
        plan = plans[cs_mode] = _WalkPlan(
            signs=signs,
            full=tuple(f"{cs_mode}|{s}" for s in signs) if ss else signs,
            up=lattice.up,
            above=lattice.above_sets if ss else (),
            below=lattice.below_sets if ss else (),
            atoms=atoms,
            visited=visited,
            sticking=_all_sticking(lattice) if ss else None,
        )
    return plan


def _all_sticking(L_ss: Lattice) -> int | None:
    """Index of the ss-mode ``0…0`` (every contacting contact sticking), or None."""
    if not L_ss.signs:
        return None
    sticking = "0" * len(L_ss.signs[0])
    return L_ss.index(sticking) if sticking in L_ss else None


def _set_parents_infeasible(lattice: Lattice, u: int, state: list[bool | None]) -> None:
    """Mark every unknown mode above ``u`` infeasible (Prop. 7.2)."""
    up = lattice.up
    queue = deque([u])
    while queue:
        for v in up[queue.popleft()]:
            if state[v] is None:
                state[v] = False
                queue.append(v)
