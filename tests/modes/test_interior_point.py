"""The relative-interior point of a cone (amp_gym.modes.interior.relative_interior_point)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import amp_gym.modes.interior as interior
from amp_gym.contact import scene_rows
from amp_gym.errors import SolverError
from amp_gym.modes import enumerate_modes
from amp_gym.modes.interior import relative_interior_point
from amp_gym.scene import scene_from_dict
from amp_gym.tolerances import INTERIOR_MARGIN

#: A box-like scene 3e-6 m off flush (found by hypothesis 6.170 in a clean CI venv): the
#: cone {v : N v >= 0} is a sliver whose joint margin LP HiGHS ends with status 'Unknown'
#: under every set-up (simplex, IPM, presolve on or off).
SLIVER = {
    "dim": 3,
    "contacts": [
        {"point": [-0.03, -0.03, -0.03], "normal": [1.0, 0.0, 0.0]},
        {"point": [0.03, -0.03, -0.03], "normal": [-1.0, 0.0, 0.0]},
        {"point": [-0.03, -0.03, -0.029997], "normal": [0.0, 1.0, 0.0]},
        {"point": [-0.03, 0.03, -0.03], "normal": [0.0, -1.0, 0.0]},
        {"point": [-0.03, -0.03, 0.03], "normal": [0.0, 0.0, -1.0]},
        {"point": [-0.029997, -0.03, -0.03], "normal": [0.0, 0.0, 1.0]},
        {"point": [-0.0300015, 0.03, -0.03], "normal": [0.0, 0.0, 1.0]},
    ],
}


def _own_margin(A: np.ndarray, i: int) -> float | None:
    """Row i's largest margin on {A v >= 0}, ‖v‖_∞ <= 1, by its own LP (the reference)."""
    d = A.shape[1]
    cost = np.zeros(d + 1)
    cost[-1] = 1.0
    rows = np.hstack([A, np.zeros((A.shape[0], 1))])
    rows[i, -1] = -np.linalg.norm(A[i])
    x = interior._solve(
        cost,
        np.concatenate([-np.ones(d), [0.0]]),
        np.ones(d + 1),
        rows,
        np.zeros(A.shape[0]),
        np.full(A.shape[0], np.inf),
        "test",
    )
    return None if x is None else float(x[-1])


def _check_point(A: np.ndarray, v: np.ndarray, positive: np.ndarray) -> None:
    r = A @ v
    assert np.all(r >= -1e-7)  # HiGHS primal feasibility tolerance
    assert np.all(r[positive] > 0)
    # a row reported not positive cannot be made positive: max s_i over the cone is small
    for i in np.flatnonzero(~positive):
        if np.linalg.norm(A[i]) == 0:
            continue
        t = _own_margin(A, i)
        assert t is not None and t <= INTERIOR_MARGIN


def test_sliver_cone_gets_a_point_instead_of_a_solver_error():
    N = scene_rows(scene_from_dict(SLIVER)).N
    v, positive = relative_interior_point(N)
    _check_point(N, v, positive)
    modes = enumerate_modes(scene_from_dict(SLIVER))  # raised SolverError before
    assert modes.n_cs >= 1


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.integers(2, 4), st.integers(0, 3))
def test_per_row_fallback_finds_the_same_positive_rows(seed, d, n_pairs):
    """Forcing the joint LP to fail: the one-LP-per-row fallback decides the same rows."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(rng.integers(1, 6), d))
    if n_pairs:  # implicit equalities: rows whose negatives are rows too
        P = rng.normal(size=(n_pairs, d))
        A = np.vstack([A, P, -P])
    v_joint, pos_joint = relative_interior_point(A, margin=1e-7)
    original = interior._solve

    def joint_fails(cost, *args):
        if np.count_nonzero(cost) > 1:
            raise SolverError("status 'Unknown' (forced by the test)")
        return original(cost, *args)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(interior, "_solve", joint_fails)
        mp.setattr(interior.np.linalg, "lstsq", _no_shortcut)  # always go through the LPs
        v_rows, pos_rows = relative_interior_point(A, margin=1e-7)
    assert np.array_equal(pos_joint, pos_rows)
    _check_point(A, v_rows, pos_rows)


def _no_shortcut(U, b, rcond=None):
    return np.zeros(U.shape[1]), None, 0, None


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.integers(2, 4), st.sampled_from([0.0, 1e-6, 3e-5, 1e-3]))
def test_positive_alone_decides_each_row_by_its_own_margin(seed, d, gap):
    """The sum-LP shortcut answers as one LP per row does, on near-flush opposite rows."""
    from amp_gym.modes.interior import positive_alone

    rng = np.random.default_rng(seed)
    P = rng.normal(size=(2, d))
    Q = -P + gap * rng.normal(size=P.shape)  # opposite rows, up to a gap
    A = np.vstack([P, Q, rng.normal(size=(rng.integers(0, 3), d))])
    rows = np.arange(4)
    got = positive_alone(A, rows)
    for j, i in enumerate(rows):
        t = _own_margin(A, i)
        assert got[j] == (t is not None and t > INTERIOR_MARGIN), (i, t)
    if gap == 0.0:
        assert not got.any()  # exact opposite rows: implicit equalities


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.integers(2, 4), st.sampled_from([0.0, 1e-6, 3e-5, 1e-3]))
def test_the_returned_bound_bounds_every_left_rows_own_margin(seed, d, gap):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(2, d))
    A = np.vstack([P, -P + gap * rng.normal(size=P.shape), rng.normal(size=(1, d))])
    v, positive, bound = relative_interior_point(A, return_bound=True)
    v2, positive2 = relative_interior_point(A)
    assert np.array_equal(positive, positive2) and np.allclose(v, v2)
    for i in np.flatnonzero(~positive):
        t = _own_margin(A, i)
        assert t is not None and t <= bound + 1e-9
