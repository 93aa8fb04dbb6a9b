"""Autogeneration of manipulation primitives by a lattice walk (AMP Alg. 5).

AMP-CS walks the contacting–separating lattice bottom-up from its minimal elements (the
paper's *atoms*), breadth-first; for each cs-mode not already known infeasible it runs
AMP-SS, which walks that cs-mode's sliding–sticking lattice bottom-up, depth-first
(super-modes pushed to the front), solving Problem 7.1 only at modes whose feasibility is
still unknown. Feasibility is propagated by Prop. 7.2:

- a feasible mode makes every *lower* mode feasible (a lower mode has a superset of the
  active generators, so the same ``λ`` solves it; AMP records that ``λ`` for it), and
- an infeasible mode makes every *higher* mode infeasible.

Two departures from the paper's listing, both forced by the paper's own argument:

1. Alg. 5's SET-PARENTS-AS-INFEASIBLE walks "Sub-Modes" and SET-CHILDREN-AS-FEASIBLE
   walks "Super-Modes". Taken literally that would mark *lower* modes infeasible and
   *higher* modes feasible, the opposite of Prop. 7.2 and of the proof of Thm. 7.4.3
   ("when the function encounters an infeasible u, it marks all v such that u <= v as
   infeasible"). Here parents are the higher (super-) modes, children the lower ones.
2. In the cs lattice, Prop. 7.2 is proved through the all-sticking ss-mode ``0…0`` of
   the lower cs-mode ("0 is always a valid contact mode"), whose active set contains
   that of every ss-mode of every higher cs-mode. That mode does not always exist: when
   the contacting contacts of a cs-mode pin the object (e.g. a planar block touching
   the ground at one corner and a wall, its other ground corner lifting: ``+00``), every
   twist of the cs-mode slides, and the cs-mode can be infeasible while a higher one
   (``+0+``, pivoting on the corner) is feasible. Propagating there loses feasible
   primitives (the tests keep such a scene). So an infeasible cs-mode marks the
   cs-modes above it infeasible only when it has the all-sticking ss-mode, which is
   exactly the proof's premise; otherwise the walk goes on through its super-modes, as
   it does through a feasible one. ``paper_cs_propagation=True`` restores the literal
   rule (for comparison only: it is not exact).

With these, AMP flags every mode as the full-mode baseline (Alg. 4) does.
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
