"""The feasibility flags a lattice walk (Alg. 4 or Alg. 5) puts on a scene's contact modes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from amp_gym.amp.dynamics import split_mode
from amp_gym.types import FloatArray, ModeString

__all__ = ["ModeFeasibility"]


@dataclass(frozen=True, eq=False)
class ModeFeasibility:
    """Quasi-static feasibility of every contact mode of one (scene, hand contacts).

    Attributes:
        algorithm: ``"amp"`` (Alg. 5) or ``"full"`` (Alg. 4).
        cs: cs-mode -> feasible (AMP Def. 7.4.1: some ss-mode of it is feasible).
        ss: cs-mode -> ss-mode -> feasible, for every mode of the lattices walked.
        forces: Full mode ``"cs|ss"`` -> generator weights ``λ`` (N), shape (n_gen,),
            for every feasible mode: its own LP solution, or (AMP) that of a higher
            feasible mode it inherited by Prop. 7.2 (a higher mode's active set is a
            subset of a lower one's, so its ``λ`` solves the lower mode's Problem 7.1).
        solved: Full modes decided by an LP, in the order they were solved.
        lp_solves: Number of LP solves (Solve-Feasibility calls).
        n_cold_fallbacks: Hot-start answers that failed verification and were re-solved.
        lp_time_ms: Wall time spent solving LPs (ms).
    """

    algorithm: str
    cs: Mapping[ModeString, bool]
    ss: Mapping[ModeString, Mapping[ModeString, bool]]
    forces: Mapping[ModeString, FloatArray]
    solved: tuple[ModeString, ...] = ()
    lp_solves: int = 0
    n_cold_fallbacks: int = 0
    lp_time_ms: float = 0.0
    _feasible: tuple[ModeString, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        feasible = sorted(
            f"{cs}|{ss}" for cs, flags in self.ss.items() for ss, ok in flags.items() if ok
        )
        object.__setattr__(self, "_feasible", tuple(feasible))

    @property
    def n_modes(self) -> int:
        """Number of full contact modes flagged."""
        return sum(len(flags) for flags in self.ss.values())

    @property
    def n_feasible(self) -> int:
        """Number of feasible full contact modes."""
        return len(self._feasible)

    def feasible_modes(self) -> list[ModeString]:
        """Feasible full modes ``"cs|ss"``, sorted."""
        return list(self._feasible)

    def is_feasible(self, mode: ModeString) -> bool:
        """Whether the full mode ``"cs|ss"`` is feasible.

        Raises:
            KeyError: The mode is not one of the scene's contact modes.
        """
        cs, ss = split_mode(mode)
        try:
            return self.ss[cs][ss]
        except KeyError:
            raise KeyError(f"no contact mode {mode!r} in this scene") from None
