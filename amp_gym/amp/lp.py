"""Quasi-static feasibility of a contact mode by linear programming (AMP Problem 7.1).

Problem 7.1 (``B^T λ + w_ext = 0``, ``0 <= λ <= u(mode)``, hand force bounds) with the
mode as column upper bounds, so that between modes only bounds change: the cached solver
keeps one HiGHS model per (scene, hand contacts) and hot-starts it (:class:`SolverCache`
keeps solvers across calls), optionally asking DAQP first; every answer is checked (``λ``
against the constraints, infeasibility against a Farkas certificate) and re-solved down a
chain of fallbacks when it fails (docs/algorithms.md#amp-lp). Scenes are immutable: mutating
a scene's arrays after a solver was built for it leaves that solver stale.
"""

from __future__ import annotations

import functools
import math
import operator
import time
from collections import OrderedDict, deque
from dataclasses import dataclass
from typing import Any

import daqp
import highspy
import numpy as np

from amp_gym.amp.dynamics import ContactDynamics, ModeColumns, SceneDynamics, contact_dynamics
from amp_gym.bitsets import bits, unbits
from amp_gym.errors import InvalidOption, SolverError
from amp_gym.highs import INF, new_highs
from amp_gym.scene import Scene
from amp_gym.tolerances import DAQP_PRIMAL_TOL, LP_FEAS_TOL
from amp_gym.types import FloatArray, ModeString

__all__ = [
    "FeasibilityResult",
    "FeasibilitySolver",
    "CachedFeasibilitySolver",
    "UncachedFeasibilitySolver",
    "make_solver",
    "solve_feasibility",
    "SolverCache",
    "SOLVER_CACHE",
    "LP_BACKENDS",
]

#: LP back ends of the cached solver: HiGHS alone, or DAQP first with HiGHS behind it.
LP_BACKENDS = ("highs", "daqp")

_OPTIMAL = highspy.HighsModelStatus.kOptimal
_INFEASIBLE = highspy.HighsModelStatus.kInfeasible
#: The one ``Highs`` the uncached solves pass their fresh models to (made on first use).
_SHARED_HIGHS: list[highspy.Highs] = []


@dataclass(frozen=True, eq=False)
class FeasibilityResult:
    """The verified answer of Problem 7.1 for one contact mode.

    Attributes:
        feasible: Whether the mode is quasi-statically feasible.
        forces: Generator weights ``λ`` (N), shape (n_gen,), column order of
            :class:`~amp_gym.amp.ContactDynamics`; None when infeasible.
        violation: Largest violation of Problem 7.1 by ``forces``, relative to the force
            scale (0 when infeasible).
        cold_fallback: True when the first answer failed its check and this one comes
            from a re-solve.
    """

    feasible: bool
    forces: FloatArray | None
    violation: float = 0.0
    cold_fallback: bool = False


class FeasibilitySolver:
    """Solves Problem 7.1 for the modes of one (scene, hand contacts); counts LP solves.

    This base class is the uncached solver: a fresh HiGHS model per mode.

    Args:
        dynamics: Generators and external wrench (:func:`~amp_gym.amp.contact_dynamics`).

    Attributes:
        dynamics: The dynamics solved for.
        n_solves: Number of :meth:`solve` calls (one per mode tested: the paper's
            Solve-Feasibility count).
        n_cold_fallbacks: Re-solves after an answer failed its check.
        time_s: Wall time spent in :meth:`solve` (s).
    """

    cached = False

    def __init__(self, dynamics: ContactDynamics) -> None:
        self.dynamics = dynamics
        self.n_solves = 0
        self.n_cold_fallbacks = 0
        self.time_s = 0.0
        S, limit = dynamics.hand_rows
        # rows: B^T λ = -w_ext (d equalities), then S λ <= limit (max normal force)
        self._A = np.vstack([dynamics.B.T, S])  # shape (d + n_limited, n_gen)
        self._A_T = np.ascontiguousarray(self._A.T)  # shape (n_gen, d + n_limited)
        self._A_values = self._A_T.reshape(-1)  # column-wise values for HiGHS
        self._row_lower = np.concatenate([-dynamics.w_ext, np.full(limit.shape, -INF)])
        self._row_upper = np.concatenate([-dynamics.w_ext, limit])
        self._rhs: list[float] = self._row_upper.tolist()
        self._n_rows, self._d, self._n_gen = self._A.shape[0], dynamics.d, dynamics.n_gen
        # (z = ±Aᵀy, tol) of the last verified Farkas ray: see _certifies_infeasible
        self._ray: tuple[FloatArray, float] | None = None
        self._ray_bad = 0  # bit set of the columns where that ray's z > tol

    def solve(self, cs_mode: ModeString, ss_mode: ModeString) -> FeasibilityResult:
        """Decide the quasi-static feasibility of one contact mode.

        Args:
            cs_mode: One ``'0'``/``'+'`` per environment contact.
            ss_mode: k characters per contacting contact.

        Returns:
            The verified :class:`FeasibilityResult`.

        Raises:
            SolverError: No HiGHS set-up gave an answer that passes verification.
            DegenerateGeometryError: The mode strings do not fit the scene.
        """
        columns = self.dynamics.mode_columns(cs_mode, ss_mode)
        t0 = time.perf_counter()
        try:
            if self._n_gen == 0:  # no contact at all: feasible iff w_ext = 0
                violation = float(np.abs(self.dynamics.w_ext).max(initial=0.0))
                if violation <= LP_FEAS_TOL:
                    return FeasibilityResult(True, np.zeros(0), violation)
                return FeasibilityResult(False, None)
            return self._solve(columns, (cs_mode, ss_mode))
        finally:
            self.n_solves += 1
            self.time_s += time.perf_counter() - t0

    # ------------------------------------------------------------------ internals
    def _solve(self, columns: ModeColumns, what: tuple[str, str]) -> FeasibilityResult:
        upper = columns.upper
        h = self._fresh_model(upper, shared=True)
        h.run()
        result = self._verified(h, upper)
        if result is not None:
            return result
        return self._fallback(upper, what, h)

    def _fallback(
        self, upper: FloatArray, what: tuple[str, str], h: highspy.Highs
    ) -> FeasibilityResult:
        """Re-solve in fresh models until an answer verifies (after a failed check).

        First with presolve on (it removes duplicate and dominated columns, which is what
        makes nearly parallel generators hard for the simplex), then as the elastic LP
        ``min t`` s.t. ``‖B^T λ + w_ext‖_∞ <= t``, ``S λ <= F_max + t``: always feasible
        and bounded, so HiGHS returns an optimal basis. Its optimum ``t*`` is the smallest
        violation any admissible ``λ`` achieves: ``t* <= LP_FEAS_TOL`` gives a ``λ`` that
        passes the feasible check, and otherwise its row duals (``‖y‖₁ = 1``,
        ``yᵀb = t*``) are a Farkas certificate with margin ``t*`` -- so the two checks
        leave no gap but float round-off at ``t* ≈ LP_FEAS_TOL``.
        """
        statuses = [h.modelStatusToString(h.getModelStatus())]
        self.n_cold_fallbacks += 1
        h = self._fresh_model(upper, {"presolve": "on"})
        h.run()
        statuses.append(h.modelStatusToString(h.getModelStatus()))
        result = self._verified(h, upper)
        if result is None:
            self.n_cold_fallbacks += 1
            h = self._elastic_model(upper)
            h.run()
            statuses.append(h.modelStatusToString(h.getModelStatus()) + " (elastic)")
            result = self._verified_elastic(h, upper)
        if result is None:
            raise SolverError(
                f"Problem 7.1 for mode {what[0]}|{what[1]}: no HiGHS set-up gave a verified answer "
                f"(model statuses {', '.join(repr(s) for s in statuses)}; an 'Optimal' or "
                f"'Infeasible' here failed its check)"
            )
        return FeasibilityResult(result.feasible, result.forces, result.violation, True)

    def _elastic_model(self, upper: FloatArray) -> highspy.Highs:
        d = self.dynamics.d
        n_gen = self.dynamics.n_gen
        n_hand = self._A.shape[0] - d
        B_T, S = self._A[:d], self._A[d:]
        ones = np.ones((d, 1))
        # columns [λ, t]; rows  B^T λ - t <= -w,  B^T λ + t >= -w,  S λ - t <= F_max
        A = np.vstack(
            [np.hstack([B_T, -ones]), np.hstack([B_T, ones]), np.hstack([S, -np.ones((n_hand, 1))])]
        )
        n_row, n_col = A.shape
        b = self._row_upper[:d]
        lp = highspy.HighsLp()
        lp.num_col_ = n_col
        lp.num_row_ = n_row
        lp.col_cost_ = np.concatenate([np.zeros(n_gen), [1.0]])
        lp.col_lower_ = np.zeros(n_col)
        lp.col_upper_ = np.concatenate([upper, [INF]])
        lp.row_lower_ = np.concatenate([np.full(d, -INF), b, np.full(n_hand, -INF)])
        lp.row_upper_ = np.concatenate([b, np.full(d, INF), self._row_upper[d:]])
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.num_col_ = n_col
        lp.a_matrix_.num_row_ = n_row
        lp.a_matrix_.start_ = np.arange(0, n_col * n_row + 1, max(n_row, 1), dtype=np.int32)
        lp.a_matrix_.index_ = np.tile(np.arange(n_row, dtype=np.int32), n_col)
        lp.a_matrix_.value_ = np.ascontiguousarray(A.T).reshape(-1)
        h = new_highs()
        h.passModel(lp)
        return h

    def _verified_elastic(self, h: highspy.Highs, upper: FloatArray) -> FeasibilityResult | None:
        if h.getModelStatus() != _OPTIMAL:
            return None
        solution = h.getSolution()
        n_gen = self.dynamics.n_gen
        lam = np.clip(np.asarray(solution.col_value, dtype=np.float64)[:n_gen], 0.0, upper)
        violation = self.dynamics.violation(lam)
        if violation <= LP_FEAS_TOL:
            return FeasibilityResult(True, lam * self.dynamics.force_scale, violation)
        dual = np.asarray(solution.row_dual, dtype=np.float64)
        d = self.dynamics.d
        y = np.concatenate([dual[:d] + dual[d : 2 * d], dual[2 * d :]])  # original rows
        if self._certifies_infeasible(y, upper):
            return FeasibilityResult(False, None)
        return None

    def _fresh_model(
        self, upper: FloatArray, options: dict[str, str] | None = None, shared: bool = False
    ) -> highspy.Highs:
        """A new model of the mode, in a new ``Highs`` or (``shared``) in the kept one.

        ``passModel`` drops the kept instance's previous model and basis: its answers are
        those of a new ``Highs`` bit for bit (``tests/amp/test_lp_shared_highs.py``).
        Options other than the defaults always get a new ``Highs``.
        """
        n_gen = self.dynamics.n_gen
        n_row = self._A.shape[0]
        lp = highspy.HighsLp()
        lp.num_col_ = n_gen
        lp.num_row_ = n_row
        lp.col_cost_ = np.zeros(n_gen)
        lp.col_lower_ = np.zeros(n_gen)
        lp.col_upper_ = np.asarray(upper, dtype=np.float64)
        lp.row_lower_ = self._row_lower
        lp.row_upper_ = self._row_upper
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.num_col_ = n_gen
        lp.a_matrix_.num_row_ = n_row
        lp.a_matrix_.start_ = np.arange(0, n_gen * n_row + 1, max(n_row, 1), dtype=np.int32)
        lp.a_matrix_.index_ = np.tile(np.arange(n_row, dtype=np.int32), n_gen)
        lp.a_matrix_.value_ = self._A_values
        if shared and not options:
            if not _SHARED_HIGHS:
                _SHARED_HIGHS.append(new_highs())
            h = _SHARED_HIGHS[0]
        else:
            h = new_highs()
        for key, value in (options or {}).items():
            h.setOptionValue(key, value)
        h.passModel(lp)
        return h

    def _verified(self, h: highspy.Highs, upper: FloatArray) -> FeasibilityResult | None:
        """The answer of a solved model if it passes its check, else None."""
        status = h.getModelStatus()
        if status == _OPTIMAL:
            lam = np.clip(np.asarray(h.getSolution().col_value, dtype=np.float64), 0.0, upper)
            violation = self.dynamics.violation(lam)  # bounds hold exactly after clipping
            if violation <= LP_FEAS_TOL:
                return FeasibilityResult(True, lam * self.dynamics.force_scale, violation)
            return None
        if status == _INFEASIBLE:
            _, has_ray, ray = h.getDualRay()  # type: ignore[attr-defined]  # not in highspy's stubs
            ray = np.asarray(ray, dtype=np.float64)
            if has_ray and self._certifies_infeasible(ray, upper):
                return FeasibilityResult(False, None)
        return None

    def _certifies_infeasible(
        self,
        y: FloatArray,
        upper: FloatArray,
        free: int | None = None,
        ys: list[float] | None = None,
        y_norm: float | None = None,
    ) -> bool:
        """Whether ``y`` (or ``-y``) is a Farkas certificate with margin ``LP_FEAS_TOL``.

        The rows are ``B^T λ = -w_ext`` (d equalities) and ``S λ <= F_max`` (hand rows);
        a column is either free above (``upper = INF``) or fixed at 0. With ``z = Aᵀy``,
        ``y`` certifies infeasibility when ``z <= 0`` on the free columns, ``y <= 0`` on the
        hand rows and ``min_r yᵀr = -yᵀw_ext + Σ_h y_h F_max(h) > LP_FEAS_TOL · ‖y‖₁``:
        then ``yᵀ(Aλ - r) < -LP_FEAS_TOL · ‖y‖₁`` for every admissible ``λ`` and row value
        ``r``, so every ``λ`` misses the rows by more than ``LP_FEAS_TOL`` in the ∞-norm --
        infeasible within the tolerance a feasible answer is held to. Entries on the wrong
        side by no more than the ray's round-off (``LP_FEAS_TOL · ‖y‖₁``) count as zero.
        On success the certificate is kept (see :meth:`_ray_still_certifies`), with the bit
        set of its columns where ``z > tol`` (:attr:`_ray_bad`, what the bank stores).
        ``free`` is the bit set of ``upper == INF`` when the caller has it, ``ys`` and
        ``y_norm`` ``y.tolist()`` and ``Σ|y_i|`` (summed in that order).
        """
        certificate = self._ray_certificate(y, ys, y_norm)
        if certificate is None:
            return False
        bad = _bits_above(*certificate)
        if bad & (bits(upper == INF) if free is None else free):
            return False
        self._ray = certificate
        self._ray_bad = bad
        return True

    def _ray_certificate(
        self, y: FloatArray, ys: list[float] | None = None, y_norm: float | None = None
    ) -> tuple[FloatArray, float] | None:
        """The mode-independent part of the check: ``(z, tol)`` of the valid orientation."""
        if y.shape[0] != self._n_rows:
            return None
        if ys is None:  # m = d + n_limited <= ~10 numbers: plain floats beat numpy calls
            ys = y.tolist()
        if y_norm is None:
            y_norm = sum(map(abs, ys))
        if not math.isfinite(y_norm) or y_norm == 0.0:
            return None
        tol = LP_FEAS_TOL * y_norm
        d = self._d
        eq = sum(map(operator.mul, ys[:d], self._rhs[:d]))
        hand = ys[d:]
        if not hand:  # no hand rows: min_r yᵀr = ±yᵀ(-w_ext)
            if eq > tol:
                return np.dot(self._A_T, y), tol
            if -eq > tol:
                return -np.dot(self._A_T, y), tol
            return None
        limit = self._rhs[d:]
        if max(hand) <= tol:  # y itself
            if eq + sum(map(operator.mul, map(_negative_part, hand), limit)) > tol:
                return np.dot(self._A_T, y), tol
        if min(hand) >= -tol:  # -y
            if -eq - sum(map(operator.mul, map(_positive_part, hand), limit)) > tol:
                return -np.dot(self._A_T, y), tol
        return None

    def _ray_still_certifies(self, upper: FloatArray) -> bool:
        """Whether the last kept Farkas certificate also proves this mode infeasible."""
        return self._ray is not None and not self._ray_bad & bits(upper == INF)


class UncachedFeasibilitySolver(FeasibilitySolver):
    """Builds and solves a fresh HiGHS model for every mode (the paper's "no cache")."""


class CachedFeasibilitySolver(FeasibilitySolver):
    """Keeps one HiGHS model and re-solves it from the previous basis (hot start).

    Between modes only the column upper bounds change (``changeColsBounds``, on the
    columns whose bound differs). Every answer is verified; one that fails is re-solved
    cold (``clearSolver``) in the same model, then as the uncached solver would.

    With ``reuse_certificates`` the solver also keeps a bank of the verified certificates
    it has found -- feasible ``λ`` and Farkas rays, the latest :data:`BANK_SIZE` of each --
    and checks them against the new mode's bounds before running HiGHS: a ``λ`` that is
    zero on every generator the new mode makes inactive solves it (the equality rows do
    not change between modes), and a ray that still certifies infeasibility under the new
    bounds (the same check as for a HiGHS answer) proves it infeasible. The lattice
    propagation of Prop. 7.2 only reaches comparable modes; the bank also answers modes
    that are not comparable with the one a certificate came from. Such answers count as
    solves, and in ``n_reused``; they are as verified as any other.

    With ``lp_backend="daqp"`` a mode the bank does not answer goes to DAQP first
    (:class:`_ConeProjection`, one workspace per solver whose constraint bounds change
    between modes as the HiGHS column bounds do); its answer, verified like any other,
    counts in ``n_daqp``, and one that fails its check goes on to the HiGHS hot start
    (``n_daqp_unverified``).

    Args:
        dynamics: The dynamics.
        reuse_certificates: Check the banked certificates before each hot start.
        lp_backend: ``"highs"`` or ``"daqp"`` (:data:`LP_BACKENDS`).

    Raises:
        InvalidOption: Unknown ``lp_backend``.
    """

    cached = True

    def __init__(
        self,
        dynamics: ContactDynamics,
        reuse_certificates: bool = True,
        lp_backend: str = "highs",
    ) -> None:
        super().__init__(dynamics)
        self.reuse_certificates = reuse_certificates
        self.lp_backend = _check_backend(lp_backend)
        self.n_reused = 0
        self.n_daqp = 0
        self.n_daqp_unverified = 0
        self._h: highspy.Highs | None = None
        self._upper = np.zeros(dynamics.n_gen)
        self._lower = np.zeros(dynamics.n_gen)
        self._bank = _CertificateBank()
        self._all_columns = (1 << dynamics.n_gen) - 1  # bit set of every generator
        self._force_scale = dynamics.force_scale
        self._projection = (
            _ConeProjection(self._A_T, self._row_upper, dynamics.d)
            if lp_backend == "daqp"
            else None
        )

    def _solve(self, columns: ModeColumns, what: tuple[str, str]) -> FeasibilityResult:
        free = columns.active_bits
        bank = self._bank if self.reuse_certificates else None
        if bank is not None:
            banked = bank.forces_for(self._all_columns & ~free)
            if banked is not None:
                self.n_reused += 1
                lam, violation = banked  # read-only: scaled into a new array
                return FeasibilityResult(True, lam * self._force_scale, violation)
            if bank.certifies(free):
                self.n_reused += 1
                return _INFEASIBLE_RESULT
        result = None
        if self._projection is not None:
            result = self._projected(columns)
            if result is None:
                self.n_daqp_unverified += 1
            else:
                self.n_daqp += 1
        if result is None:
            result = self._hot_start(columns.upper, what)
        if bank is not None:
            if result.feasible and result.forces is not None:
                # the violation of the verified λ: that of λ·F/F differs by round-off only
                bank.add_forces(result.forces / self._force_scale, result.violation)
            elif not result.feasible and self._ray is not None:
                bank.add_bad_columns(self._ray_bad)
        return result

    def _hot_start(self, upper: FloatArray, what: tuple[str, str]) -> FeasibilityResult:
        """Solve in the kept HiGHS model from its last basis, re-solving what fails."""
        if self._h is None:
            self._h = self._fresh_model(upper)
            self._upper = upper
        else:
            changed = np.flatnonzero(self._upper != upper).astype(np.int32)
            if changed.size:
                self._h.changeColsBounds(
                    changed.size, changed, self._lower[changed], upper[changed]
                )
                self._upper = upper
        h = self._h
        h.run()
        result = self._verified(h, upper)
        if result is None:
            # failed its check (HiGHS #3294, or a status such as 'Unknown'): cold re-solve
            self.n_cold_fallbacks += 1
            h.clearSolver()
            h.run()
            result = self._verified(h, upper)
            if result is None:
                result = self._fallback(upper, what, h)
            else:
                result = FeasibilityResult(result.feasible, result.forces, result.violation, True)
        return result

    def _projected(self, columns: ModeColumns) -> FeasibilityResult | None:
        """DAQP's answer if it passes the same checks as a HiGHS answer, else None.

        ``y*`` near 0 claims feasibility (the residual of ``λ`` is ``y*``), otherwise
        infeasibility; only the claimed answer is checked.
        """
        assert self._projection is not None
        y = self._projection.solve(columns)
        if y is None:
            return None
        ys = y.tolist()  # m <= ~10 numbers: plain floats beat numpy reductions
        y_norm = sum(map(abs, ys))
        if not math.isfinite(y_norm):
            return None
        if max(map(abs, ys)) <= LP_FEAS_TOL:
            lam = self._projection.forces(columns.active)
            violation = self.dynamics.violation(lam)
            if violation <= LP_FEAS_TOL:
                return FeasibilityResult(True, lam * self._force_scale, violation)
        elif self._certifies_infeasible(y, columns.upper, columns.active_bits, ys, y_norm):
            return _INFEASIBLE_RESULT
        return None


class _ConeProjection:
    """Problem 7.1 of one mode as the projection onto a polar cone, solved by DAQP.

    Write the rows as ``M x = c`` with ``x = [λ_free, s] >= 0``: ``M = [[B_f^T, 0],
    [S_f, I]]`` (``s`` the slacks of the hand rows) and ``c = [-w_ext, F_max]``. Let
    ``K = cone(M)`` and ``K° = {y : M^T y <= 0}`` its polar. Moreau's decomposition
    ``c = Π_K(c) + Π_K°(c)`` with ``Π_K(c) ⟂ Π_K°(c)`` gives both answers from one strictly
    convex QP in the ``m = d + n_limited`` row variables::

        y* = argmin ½‖y - c‖²   s.t.   M^T y <= 0

    If the mode is feasible, ``c ∈ K``, ``y* = 0`` and the QP's multipliers ``μ >= 0``
    satisfy ``M μ = c - y* = c``: ``λ = μ`` on the free columns. If not, ``y* ≠ 0`` is a
    Farkas ray: ``M^T y* <= 0`` and ``y*ᵀc = ‖y*‖² > 0``. Neither is trusted: the caller
    holds ``λ`` and ``y*`` to the checks of a HiGHS answer.

    Inactive generators get the constraint bound ``+DAQP_INF`` (the constraint is dropped),
    so between modes only the bounds change, in one DAQP workspace.

    Args:
        A_T: The rows' matrix transposed, shape (n_gen, m): column m of Problem 7.1 is
            row m here.
        row_upper: ``c``, shape (m,): ``[-w_ext, F_max]`` (scaled).
        d: Number of equality rows (the twist dimension); the other rows are hand rows.
    """

    def __init__(self, A_T: FloatArray, row_upper: FloatArray, d: int) -> None:
        self._n_gen, m = A_T.shape
        slack = np.eye(m)[d:]  # the slack columns: y_h <= 0 on the hand rows
        constraints = np.ascontiguousarray(np.vstack([A_T, slack]))
        self._n_constraints = constraints.shape[0]
        self._mu: FloatArray = np.zeros(constraints.shape[0])
        self._model = daqp.Model()
        self._model.settings = {"primal_tol": DAQP_PRIMAL_TOL}
        self._model.setup(
            np.eye(m),
            -np.asarray(row_upper, dtype=np.float64),
            constraints,
            np.zeros(self._n_constraints),
            np.full(constraints.shape[0], -_DAQP_INF),
        )

    def solve(self, columns: ModeColumns) -> FloatArray | None:
        """``y*`` for the mode whose active generators are ``columns``, or None.

        Args:
            columns: The mode's :class:`~amp_gym.amp.dynamics.ModeColumns`.

        Returns:
            ``y*``, shape (m,); None when DAQP does not report an optimum.
        """
        self._model.update(
            bupper=_daqp_upper(columns.active_bits, self._n_gen, self._n_constraints)
        )
        y, _, exitflag, info = self._model.solve()
        if exitflag != 1:
            return None
        self._mu = info["lam"]
        return np.asarray(y, dtype=np.float64)

    def forces(self, free: np.ndarray) -> FloatArray:
        """``λ`` of the last :meth:`solve` (scaled), shape (n_gen,): ``μ`` on ``free``, else 0."""
        mu = np.asarray(self._mu, dtype=np.float64)[: self._n_gen]
        return np.where(free, np.maximum(mu, 0.0), 0.0)


#: DAQP's infinite bound (constraints bounded by it are dropped).
_DAQP_INF = 1e30


@functools.lru_cache(maxsize=8192)
def _daqp_upper(free: int, n_gen: int, n_constraints: int) -> FloatArray:
    """DAQP constraint upper bounds of a mode, shape (n_constraints,), memoized per mode.

    0 on the generators in the bit set ``free`` and on the slack rows, ``_DAQP_INF`` on
    the other generators. Writable because DAQP refuses read-only buffers (it copies the
    bounds); never written to.
    """
    upper = np.zeros(n_constraints)
    upper[:n_gen] = np.where(unbits([free], n_gen)[0], 0.0, _DAQP_INF)
    return upper


def _negative_part(x: float) -> float:
    return min(x, 0.0)


def _positive_part(x: float) -> float:
    return max(x, 0.0)


def _bits_above(values: FloatArray, threshold: float) -> int:
    """Bit set of the entries of ``values``, shape (n,), that exceed ``threshold``.

    ``bits(values > threshold)`` in plain Python: cheaper on the few dozen numbers of a
    generator vector.
    """
    out = 0
    for j, v in enumerate(values.tolist()):
        if v > threshold:
            out |= 1 << j
    return out


#: The answer "infeasible" (no ``λ``): immutable, so every infeasible answer may share it.
_INFEASIBLE_RESULT = FeasibilityResult(False, None)

#: Certificates of each kind a :class:`CachedFeasibilitySolver` banks (the latest ones).
BANK_SIZE = 256


class _CertificateBank:
    """The latest verified certificates of one solver, checked against new bounds.

    A column set is a Python ``int`` bit mask (bit m = generator m), so checking a
    certificate against a mode is one ``&``. Feasible weights are kept with their
    support; a Farkas certificate ``(z = ±Aᵀy, tol)`` (:meth:`FeasibilitySolver.
    _ray_certificate`) with the columns where ``z > tol``, which must all be fixed at 0
    for it to prove a mode infeasible. The newest :data:`BANK_SIZE` of each are kept and
    tried newest first.
    """

    def __init__(self) -> None:
        self._lam: deque[tuple[int, FloatArray, float]] = deque(maxlen=BANK_SIZE)
        self._rays: deque[int] = deque(maxlen=BANK_SIZE)

    def add_forces(self, lam: FloatArray, violation: float) -> None:
        """Bank a verified feasible ``λ`` (scaled), shape (n_gen,), with its violation.

        The violation of Problem 7.1 by ``λ`` (:meth:`ContactDynamics.violation` without
        bounds) does not depend on the mode, so it is stored with ``λ``.
        """
        lam = lam.copy()
        lam.setflags(write=False)
        self._lam.append((_bits_above(lam, 0.0), lam, violation))

    def add_ray(self, z: FloatArray, tol: float) -> None:
        """Bank a verified Farkas certificate ``(z, tol)``, z of shape (n_gen,)."""
        self.add_bad_columns(_bits_above(z, tol))

    def add_bad_columns(self, bad: int) -> None:
        """Bank a verified Farkas certificate by the bit set of its columns with ``z > tol``."""
        self._rays.append(bad)

    def forces_for(self, fixed: int) -> tuple[FloatArray, float] | None:
        """The newest banked ``(λ, violation)`` with ``λ`` zero on every column in ``fixed``.

        None when no banked ``λ`` is (those columns have bound 0 in the mode asked about).
        The ``λ`` is the banked array itself (read-only).
        """
        for support, lam, violation in reversed(self._lam):
            if not support & fixed:
                return lam, violation
        return None

    def certifies(self, free: int) -> bool:
        """Whether a banked certificate has ``z <= tol`` on every column in ``free``."""
        for bad in reversed(self._rays):
            if not bad & free:
                return True
        return False


def make_solver(
    dynamics: ContactDynamics,
    cache: bool = True,
    reuse_certificates: bool = True,
    lp_backend: str = "highs",
) -> FeasibilitySolver:
    """A cached (hot-starting) or uncached solver for one (scene, hand contacts).

    Args:
        dynamics: The dynamics.
        cache: Keep one model and hot-start (True) or build a model per mode (False).
        reuse_certificates: Cached only: check the last ``λ`` / Farkas ray first.
        lp_backend: Cached only: ``"highs"``, or ``"daqp"`` to ask DAQP before HiGHS.

    Raises:
        InvalidOption: Unknown ``lp_backend``, or ``"daqp"`` without ``cache``.
    """
    _check_backend(lp_backend)
    if cache:
        return CachedFeasibilitySolver(dynamics, reuse_certificates, lp_backend)
    if lp_backend != "highs":
        raise InvalidOption(
            f"lp_backend: {lp_backend!r} needs the cached solver (the uncached one is HiGHS)"
        )
    return UncachedFeasibilitySolver(dynamics)


def _check_backend(lp_backend: str) -> str:
    if lp_backend not in LP_BACKENDS:
        raise InvalidOption(
            f"lp_backend: unknown LP back end {lp_backend!r} (choose from {', '.join(LP_BACKENDS)})"
        )
    return lp_backend


class SolverCache:
    """Cached solvers kept across calls: one HiGHS model per (scene, hand contacts).

    A solver found here keeps its model, basis and last certificates from the previous
    walk over the same scene with the same hand contacts, so re-generating a library
    hot-starts even its first LP. The key is the identity of the scene's contact and hand
    contact objects plus its mass, centre of mass, gravity and the extra wrench (the
    entry holds the objects, so their identities stay unique); the least recently used
    entry is dropped beyond ``max_size``.

    Args:
        max_size: Number of (scene, hand contacts) models kept.
    """

    def __init__(self, max_size: int = 32) -> None:
        self.max_size = max_size
        self._entries: OrderedDict[tuple[Any, ...], tuple[Scene, CachedFeasibilitySolver]] = (
            OrderedDict()
        )

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        """Drop every cached model."""
        self._entries.clear()

    def get(
        self,
        scene: Scene,
        extra_wrench: FloatArray | None = None,
        reuse_certificates: bool = True,
        lp_backend: str = "highs",
        dynamics: SceneDynamics | None = None,
    ) -> CachedFeasibilitySolver:
        """The cached solver of a scene with its hand contacts (built on first use).

        Args:
            scene: The scene.
            extra_wrench: Optional extra wrench, shape (d,) (part of the key).
            reuse_certificates: For a solver built here (see :class:`CachedFeasibilitySolver`).
            lp_backend: For a solver built here (part of the key).
            dynamics: The :class:`~amp_gym.amp.SceneDynamics` of the scene's environment
                with ``extra_wrench``, shared by several hand-contact sets (None: build
                the dynamics here).

        Raises:
            InvalidOption: Unknown ``lp_backend``.
        """
        extra = None if extra_wrench is None else np.asarray(extra_wrench, dtype=np.float64)
        key = (
            tuple(id(c) for c in scene.contacts),
            tuple(id(h) for h in scene.hand_contacts),
            scene.k,
            scene.mass,
            np.asarray(scene.com, dtype=np.float64).tobytes(),
            np.asarray(scene.gravity, dtype=np.float64).tobytes(),
            None if extra is None else extra.tobytes(),
            reuse_certificates,
            _check_backend(lp_backend),
        )
        entry = self._entries.get(key)
        if entry is not None:
            self._entries.move_to_end(key)
            return entry[1]
        built = (
            contact_dynamics(scene, extra)
            if dynamics is None
            else dynamics.with_hands(scene.hand_contacts)
        )
        solver = CachedFeasibilitySolver(built, reuse_certificates, lp_backend)
        self._entries[key] = (scene, solver)
        while len(self._entries) > self.max_size:
            self._entries.popitem(last=False)
        return solver


#: The cache :func:`~amp_gym.amp.generate_primitives` uses when ``cache=True``.
SOLVER_CACHE = SolverCache()


def solve_feasibility(
    dynamics: ContactDynamics, cs_mode: ModeString, ss_mode: ModeString
) -> FeasibilityResult:
    """Solve Problem 7.1 for one mode with a fresh model (uncached, no state kept).

    Args:
        dynamics: The dynamics.
        cs_mode: The cs-mode string.
        ss_mode: The ss-mode string.

    Returns:
        The verified :class:`FeasibilityResult`.
    """
    return UncachedFeasibilitySolver(dynamics).solve(cs_mode, ss_mode)
