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

from collections import deque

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
    state: list[bool | None] = [None] * len(L_cs)
    ss_flags: dict[ModeString, dict[ModeString, bool]] = {}
    forces: dict[ModeString, FloatArray] = {}
    solved: list[ModeString] = []

    atoms = L_cs.minimal()
    visited = [False] * len(L_cs)
    queue = deque(atoms)
    for u in atoms:
        visited[u] = True
    while queue:
        u = queue.popleft()
        if state[u] is False:  # Not-Feasible(u): marked by an infeasible sub-mode
            continue
        cs = L_cs.signs[u]
        flags, cs_forces, cs_solved = amp_ss(cs, modes.ss[cs], solver)
        ss_flags[cs] = flags
        forces.update(cs_forces)
        solved.extend(cs_solved)
        state[u] = any(flags.values())
        conclusive = paper_cs_propagation or _all_sticking(modes.ss[cs]) is not None
        if state[u] or not conclusive:
            for v in L_cs.up[u]:
                if not visited[v]:
                    queue.append(v)
                    visited[v] = True
        if not state[u] and conclusive:
            _set_parents_infeasible(L_cs, u, state)

    cs_flags: dict[ModeString, bool] = {}
    for i, cs in enumerate(L_cs.signs):
        cs_flags[cs] = bool(state[i])
        if cs not in ss_flags:  # never walked: infeasible by propagation
            ss_flags[cs] = {ss: False for ss in modes.ss[cs].signs}
    return ModeFeasibility(
        algorithm="amp",
        cs=cs_flags,
        ss={cs: ss_flags[cs] for cs in L_cs.signs},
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
    n = len(L_ss)
    signs, up = L_ss.signs, L_ss.up
    above, below = L_ss.above_sets, L_ss.below_sets
    # Modes as bits of two sets: not yet decided, and feasible. Every decision closes an
    # up-set (infeasible) or a down-set (feasible) at once, so a mode the walk meets
    # already decided has its whole up- or down-set decided too: no second propagation.
    unknown = (1 << n) - 1
    feasible = 0
    lam: list[FloatArray | None] = [None] * n
    solved: list[ModeString] = []
    atoms = L_ss.minimal()
    visited = [False] * n
    queue = deque(atoms)
    for u in atoms:
        visited[u] = True
    while queue:
        u = queue.popleft()
        bit = 1 << u
        if unknown & bit:  # Unknown-Feasibility(u)
            result = solver.solve(cs_mode, signs[u])
            solved.append(f"{cs_mode}|{signs[u]}")
            unknown ^= bit
            if not result.feasible:
                unknown &= ~above[u]  # Set-Parents-As-Infeasible
                continue
            feasible |= bit
            lam[u] = result.forces
            lower = below[u] & unknown  # Set-Children-As-Feasible, with u's λ
            unknown ^= lower
            feasible |= lower
            while lower:
                low = lower & -lower
                lam[low.bit_length() - 1] = result.forces
                lower ^= low
        elif not feasible & bit:
            continue
        for v in up[u]:
            if not visited[v]:
                queue.appendleft(v)  # Push-Front: depth-first upward
                visited[v] = True
    flags = {s: bool(feasible >> i & 1) for i, s in enumerate(signs)}
    forces = {f"{cs_mode}|{signs[i]}": x for i, x in enumerate(lam) if x is not None}
    return flags, forces, solved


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
