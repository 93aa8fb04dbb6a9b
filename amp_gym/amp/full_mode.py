"""The full-mode baseline: one feasibility LP per contact mode (AMP Alg. 4).

FULL-MODE takes the enumerated lattices and solves Problem 7.1 for every element, in the
lattices' fixed order (cs-modes sorted, then their ss-modes sorted). It propagates
nothing, so its LP count is the number of contact modes; it is the baseline AMP (Alg. 5)
is measured against, and the oracle it is tested against.
"""

from __future__ import annotations

from amp_gym.amp.feasibility import ModeFeasibility
from amp_gym.amp.lp import FeasibilitySolver
from amp_gym.modes import ContactModes
from amp_gym.types import FloatArray

__all__ = ["full_mode"]


def full_mode(modes: ContactModes, solver: FeasibilitySolver) -> ModeFeasibility:
    """Flag every contact mode feasible or not, one LP each (Alg. 4).

    Args:
        modes: The scene's environment contact modes (cs lattice and ss lattices).
        solver: The Problem 7.1 solver of the scene with its hand contacts.

    Returns:
        The :class:`ModeFeasibility`; ``lp_solves`` counts this call's solves only.
    """
    solves0, fallbacks0, time0 = solver.n_solves, solver.n_cold_fallbacks, solver.time_s
    cs_flags: dict[str, bool] = {}
    ss_flags: dict[str, dict[str, bool]] = {}
    forces: dict[str, FloatArray] = {}
    solved: list[str] = []
    for cs in modes.cs.signs:
        flags: dict[str, bool] = {}
        for ss in modes.ss[cs].signs:
            result = solver.solve(cs, ss)
            flags[ss] = result.feasible
            solved.append(f"{cs}|{ss}")
            if result.forces is not None:
                forces[f"{cs}|{ss}"] = result.forces
        ss_flags[cs] = flags
        cs_flags[cs] = any(flags.values())
    return ModeFeasibility(
        algorithm="full",
        cs=cs_flags,
        ss=ss_flags,
        forces=forces,
        solved=tuple(solved),
        lp_solves=solver.n_solves - solves0,
        n_cold_fallbacks=solver.n_cold_fallbacks - fallbacks0,
        lp_time_ms=1e3 * (solver.time_s - time0),
    )
