"""Problem 7.1 with HiGHS: verified answers, cached == uncached, fallbacks, counts."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.amp import (
    CachedFeasibilitySolver,
    SolverCache,
    UncachedFeasibilitySolver,
    contact_dynamics,
    make_solver,
    solve_feasibility,
)
from amp_gym.errors import SolverError
from amp_gym.tolerances import LP_FEAS_TOL
from tests.amp.helpers import G, box_scene, modes_of


def all_modes(scene):
    modes = modes_of(scene)
    return [(cs, ss) for cs in modes.cs.signs for ss in modes.ss[cs].signs]


def press_scene():
    return box_scene(
        hands=[{"point": [0.1, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8, "max_normal_force": 25.0}]
    )


def test_box_at_rest_certificate_is_exact():
    dyn = contact_dynamics(box_scene())
    result = solve_feasibility(dyn, "0000", "00000000")
    assert result.feasible and result.violation <= LP_FEAS_TOL
    lam = result.forces
    assert lam.shape == (16,) and np.all(lam >= 0)
    assert lam.sum() == pytest.approx(1.0 * G)  # the normal forces carry the weight
    assert not solve_feasibility(dyn, "++++", "").feasible


@pytest.mark.parametrize("reuse", [True, False])
def test_cached_and_uncached_agree_on_every_mode_in_any_order(reuse):
    scene = press_scene()
    dyn = contact_dynamics(scene)
    modes = all_modes(scene)
    order = np.random.default_rng(0).permutation(len(modes))
    cached = CachedFeasibilitySolver(dyn, reuse_certificates=reuse)
    uncached = UncachedFeasibilitySolver(dyn)
    n_feasible = 0
    for i in order:
        a, b = cached.solve(*modes[i]), uncached.solve(*modes[i])
        assert a.feasible == b.feasible, modes[i]
        if a.feasible:
            n_feasible += 1
            upper = dyn.column_upper(*modes[i])
            for r in (a, b):
                assert dyn.violation(r.forces / dyn.force_scale, upper) <= LP_FEAS_TOL
    assert 0 < n_feasible < len(modes)
    assert cached.n_solves == uncached.n_solves == len(modes)
    assert (cached.n_reused > 0) is reuse
    assert cached.n_cold_fallbacks == 0 and uncached.n_cold_fallbacks == 0


def test_max_normal_force_is_a_bound_on_the_sum_of_weights():
    scene = press_scene()
    dyn = contact_dynamics(scene)
    solver = make_solver(dyn)
    for cs, ss in all_modes(scene):
        r = solver.solve(cs, ss)
        if r.feasible:
            assert r.forces[dyn.hand_columns(0)].sum() <= 25.0 * (1 + LP_FEAS_TOL)


def test_farkas_check_accepts_rays_and_rejects_junk():
    dyn = contact_dynamics(box_scene())
    solver = UncachedFeasibilitySolver(dyn)
    upper = dyn.column_upper("++++", "")
    assert not solver.solve("++++", "").feasible
    assert solver._ray is not None and solver._ray_still_certifies(upper)
    assert not solver._certifies_infeasible(np.zeros(6), upper)
    # y = ±e_z: "nothing holds the box up" certifies the all-separating mode, but not
    # once the bottom contacts may push up
    e_z = np.array([0, 0, 1.0, 0, 0, 0])
    assert solver._certifies_infeasible(e_z, upper) or solver._certifies_infeasible(-e_z, upper)
    sticking = dyn.column_upper("0000", "00000000")
    assert not solver._ray_still_certifies(sticking)
    for y in (e_z, -e_z):
        assert not solver._certifies_infeasible(y, sticking)


def test_a_hot_start_that_fails_its_check_is_resolved_cold(monkeypatch):
    """HiGHS #3294: a wrong hot-start answer must not get through."""
    scene = press_scene()
    dyn = contact_dynamics(scene)
    modes = all_modes(scene)
    reference = [solve_feasibility(dyn, *m).feasible for m in modes]
    solver = CachedFeasibilitySolver(dyn, reuse_certificates=False)
    original = CachedFeasibilitySolver._verified
    calls = {"n": 0}

    def flaky(self, h, upper):
        calls["n"] += 1
        if calls["n"] % 3 == 0:  # every third check "fails": pretend the answer was wrong
            return None
        return original(self, h, upper)

    monkeypatch.setattr(CachedFeasibilitySolver, "_verified", flaky)
    got = [solver.solve(*m) for m in modes]
    assert [r.feasible for r in got] == reference
    assert solver.n_cold_fallbacks > 0
    assert any(r.cold_fallback for r in got)


def test_no_verified_answer_raises_solver_error(monkeypatch):
    dyn = contact_dynamics(box_scene())
    monkeypatch.setattr(UncachedFeasibilitySolver, "_verified", lambda self, h, upper: None)
    monkeypatch.setattr(UncachedFeasibilitySolver, "_verified_elastic", lambda self, h, upper: None)
    with pytest.raises(SolverError, match=r"Problem 7.1 for mode 0000\|00000000: no HiGHS set-up"):
        UncachedFeasibilitySolver(dyn).solve("0000", "00000000")


def test_counts_and_timing():
    dyn = contact_dynamics(box_scene())
    solver = make_solver(dyn, cache=True)
    for _ in range(3):
        solver.solve("0000", "00000000")
    assert solver.n_solves == 3 and solver.time_s > 0
    assert isinstance(make_solver(dyn, cache=False), UncachedFeasibilitySolver)


def test_solver_cache_keeps_one_model_per_scene_and_hands():
    cache = SolverCache(max_size=2)
    scene = press_scene()
    first = cache.get(scene)
    assert cache.get(scene) is first and len(cache) == 1
    # same environment, other hand contacts: another model
    other = scene.with_hand_contacts([])
    assert cache.get(other) is not first and len(cache) == 2
    assert cache.get(scene, extra_wrench=np.zeros(6)) is not first
    assert len(cache) == 2  # least recently used dropped
    cache.clear()
    assert len(cache) == 0


def test_generate_primitives_reuses_the_cached_model():
    from amp_gym.amp import SOLVER_CACHE, generate_primitives

    scene = press_scene()
    modes = modes_of(scene)
    first = generate_primitives(scene, modes=modes)
    solver = SOLVER_CACHE.get(scene)
    n = solver.n_solves
    second = generate_primitives(scene, modes=modes)
    assert solver.n_solves == n + second.lp_solves  # same solver, counts per call
    assert second.lp_solves == first.lp_solves
    assert second.feasible_modes() == first.feasible_modes()
    uncached = generate_primitives(scene, cache=False, modes=modes)
    assert uncached.feasible_modes() == first.feasible_modes()
    assert SOLVER_CACHE.get(scene).n_solves == n + second.lp_solves


def test_certificate_bank_answers_modes_the_last_certificate_does_not():
    """The bank keeps every certificate: it answers more modes without HiGHS than the
    last λ / ray alone, and every banked answer agrees with a fresh solve."""
    from amp_gym.amp import lp as lp_module

    scene = press_scene()
    dyn = contact_dynamics(scene)
    modes = all_modes(scene)
    order = np.random.default_rng(1).permutation(len(modes))
    banked = CachedFeasibilitySolver(dyn)
    last_only = CachedFeasibilitySolver(dyn)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(lp_module, "BANK_SIZE", 1)  # a ring of one: the last certificate only
        last_only._bank = lp_module._CertificateBank()
        for i in order:
            last_only.solve(*modes[i])
    for i in order:
        got = banked.solve(*modes[i])
        assert got.feasible == solve_feasibility(dyn, *modes[i]).feasible, modes[i]
        if got.feasible:
            upper = dyn.column_upper(*modes[i])
            assert dyn.violation(got.forces / dyn.force_scale, upper) <= LP_FEAS_TOL
    assert banked.n_reused > last_only.n_reused > 0


def test_certificate_bank_lookup_rules():
    from amp_gym.amp.lp import _CertificateBank

    bank = _CertificateBank()
    assert bank.forces_for(0b1111) is None and not bank.certifies(0b1111)
    bank.add_forces(np.array([1.0, 0.0, 2.0, 0.0]), 1e-12)  # support {0, 2}
    bank.add_forces(np.array([0.0, 3.0, 0.0, 0.0]), 2e-12)  # support {1}
    lam, violation = bank.forces_for(0b0101)
    np.testing.assert_array_equal(lam, [0.0, 3.0, 0.0, 0.0])
    assert violation == 2e-12  # kept with its λ (it does not depend on the mode)
    lam, violation = bank.forces_for(0b1010)
    np.testing.assert_array_equal(lam, [1.0, 0.0, 2.0, 0.0])
    assert violation == 1e-12
    assert bank.forces_for(0b0011) is None  # every banked λ uses a fixed column
    bank.add_ray(np.array([-1.0, 0.5, -1.0, 0.0]), tol=0.1)  # z > tol only on column 1
    assert bank.certifies(0b1101)  # column 1 fixed at 0: the ray certifies
    assert not bank.certifies(0b0010)


def test_column_upper_is_shared_read_only_and_matches_the_active_mask():
    scene = press_scene()
    dyn = contact_dynamics(scene)
    for cs, ss in all_modes(scene):
        upper = dyn.column_upper(cs, ss)
        assert not upper.flags.writeable
        np.testing.assert_array_equal(upper > 0, dyn.active_mask(cs, ss))
        columns = dyn.mode_columns(cs, ss)
        # equal, not necessarily the same object: the two memos evict independently
        np.testing.assert_array_equal(columns.upper, upper)
        assert not columns.upper.flags.writeable and not columns.active.flags.writeable
        np.testing.assert_array_equal(columns.active, dyn.active_mask(cs, ss))
        assert columns.active_bits == sum(1 << int(m) for m in np.flatnonzero(columns.active))
    with pytest.raises(Exception, match="cs_mode"):
        dyn.column_upper("00", "")
    with pytest.raises(Exception, match="ss_mode"):
        dyn.mode_columns("0" * scene.n_contacts, "")
