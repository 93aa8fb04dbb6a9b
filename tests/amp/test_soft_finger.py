"""Soft-finger hand contacts in Problem 7.1: columns, every LP path, the pinch's torque."""

from __future__ import annotations

import math

import numpy as np
import pytest

from amp_gym.amp import (
    CachedFeasibilitySolver,
    SceneDynamics,
    UncachedFeasibilitySolver,
    contact_dynamics,
    generate_primitives,
)
from amp_gym.contact import stacked_friction_generators
from amp_gym.scene import scene_from_dict
from amp_gym.tolerances import LP_FEAS_TOL
from tests.amp.helpers import G, box_dict, check_certificates, modes_of

HALF = 0.05  # m: the pinched box's half size


def finger(point, normal, gamma, mu=0.8, limit=20.0):
    out = {"point": list(point), "normal": list(normal), "mu": mu, "torsional_friction": gamma}
    if limit is not None:
        out["max_normal_force"] = limit
    return out


def pinch_dict(gamma, com_offset=0.02, limit=20.0, mass=1.0, angle=0.0, mu=0.8):
    """A box on a table pinched at two opposite side faces, the pinch axis horizontal.

    The axis is ``a = (-sin θ, cos θ, 0)`` through the box centre (the scene origin), the
    centre of mass ``com_offset`` away from it along ``(cos θ, sin θ, 0)``: lifted (every
    table contact separating), gravity's torque ``x m g`` about ``a`` can only be held by
    the fingertips' torsion, at most ``2 γ F`` (the normal forces balance: ``f_1 = f_2``).
    """
    axis = np.array([-math.sin(angle), math.cos(angle), 0.0])
    fingers = [finger(s * HALF * axis, -s * axis, gamma, mu, limit) for s in (1.0, -1.0)]
    data = box_dict(half=(HALF, HALF, HALF), hands=fingers, mass=mass)
    data["com"] = (com_offset * np.array([math.cos(angle), math.sin(angle), 0.0])).tolist()
    return data


def soft_scenes():
    press = box_dict(hands=[finger([0.1, 0.0, 0.5], [0, 0, -1], 0.03, mu=0.6, limit=25.0)])
    press["com"] = [0.0, 0.0, 0.0]
    mixed = box_dict(
        hands=[
            finger([0.5, 0.1, 0.0], [-1, 0, 0], 0.04, mu=0.5, limit=15.0),
            finger([-0.5, -0.1, 0.1], [1, 0, 0], 0.0, mu=0.5, limit=15.0),
        ]
    )
    mixed["com"] = [0.05, 0.1, 0.0]
    return {
        "pinch": pinch_dict(0.006),
        "pinch-rotated": pinch_dict(0.003, angle=0.7, com_offset=0.01),
        "press": press,
        "mixed": mixed,
    }


def every_mode(scene):
    modes = modes_of(scene)
    return [(cs, ss) for cs in modes.cs.signs for ss in modes.ss[cs].signs]


def test_zero_torsional_friction_gives_todays_lp_bit_for_bit():
    data = soft_scenes()["mixed"]
    for h in data["hand_contacts"]:
        h["torsional_friction"] = 0.0
    zero = scene_from_dict(data)
    for h in data["hand_contacts"]:
        del h["torsional_friction"]
    absent = scene_from_dict(data)
    L = absent.length_scale
    todays_B = np.vstack(
        [
            stacked_friction_generators(absent.contacts, 2, L),
            stacked_friction_generators(absent.hand_contacts, 2, L),
        ]
    )
    a, b = contact_dynamics(zero), contact_dynamics(absent)
    assert a.B.tobytes() == b.B.tobytes() == todays_B.tobytes()
    assert a.hand_sizes == b.hand_sizes == (4, 4)
    assert a.hand_rows[0].tobytes() == b.hand_rows[0].tobytes()
    sa, sb = UncachedFeasibilitySolver(a), UncachedFeasibilitySolver(b)
    assert sa._A_values.tobytes() == sb._A_values.tobytes()
    assert sa._row_upper.tobytes() == sb._row_upper.tobytes()
    for cs, ss in every_mode(absent):
        assert a.column_upper(cs, ss).tobytes() == b.column_upper(cs, ss).tobytes()
        ra, rb = sa.solve(cs, ss), sb.solve(cs, ss)
        assert ra.feasible == rb.feasible
        if ra.feasible:
            assert ra.forces.tobytes() == rb.forces.tobytes()


def test_soft_fingers_get_4k_columns_all_active_and_limited_together():
    scene = scene_from_dict(soft_scenes()["mixed"])  # hand 0 soft, hand 1 a point finger
    dyn = contact_dynamics(scene)
    assert dyn.hand_sizes == (8, 4) and dyn.n_hand == 2 and dyn.n_hand_columns == 12
    assert dyn.n_gen == 4 * 4 + 12 == dyn.B.shape[0]
    assert dyn.hand_columns(0) == slice(16, 24) and dyn.hand_columns(1) == slice(24, 28)
    S, limit = dyn.hand_rows
    np.testing.assert_array_equal(S[0], np.r_[np.zeros(16), np.ones(8), np.zeros(4)])
    np.testing.assert_array_equal(S[1], np.r_[np.zeros(24), np.ones(4)])
    np.testing.assert_allclose(limit, 15.0 / (1.0 * G))
    # every hand column has unit normal component: S λ is the normal force
    for h, hand in enumerate(scene.hand_contacts):
        np.testing.assert_allclose(dyn.B[dyn.hand_columns(h), :3] @ hand.normal, 1.0)
    for cs, ss in every_mode(scene):
        mask = dyn.active_mask(cs, ss)
        assert mask.shape == (28,) and mask[16:].all()


def test_scene_dynamics_with_soft_hands_equals_contact_dynamics():
    scenes = [scene_from_dict(d) for d in soft_scenes().values()][2:]  # the 1 m boxes
    shared = SceneDynamics(scenes[0])
    shared.prepare([s.hand_contacts for s in scenes])
    for scene in scenes:
        ref = contact_dynamics(scene)
        dyn = shared.with_hands(scene.hand_contacts)
        assert dyn.B.tobytes() == ref.B.tobytes() and dyn.hand_sizes == ref.hand_sizes


@pytest.mark.parametrize("name", list(soft_scenes()))
def test_every_lp_path_agrees_with_uncached_highs_mode_by_mode(name):
    scene = scene_from_dict(soft_scenes()[name])
    dyn = contact_dynamics(scene)
    modes = every_mode(scene)
    reference = UncachedFeasibilitySolver(dyn)
    order = np.random.default_rng(1).permutation(len(modes))
    paths = {
        (backend, reuse): CachedFeasibilitySolver(dyn, reuse, backend)
        for backend in ("highs", "daqp")
        for reuse in (False, True)
    }
    n_feasible = 0
    for i in order:
        cs, ss = modes[i]
        ref = reference.solve(cs, ss)
        n_feasible += ref.feasible
        upper = dyn.column_upper(cs, ss)
        for key, solver in paths.items():
            got = solver.solve(cs, ss)
            assert got.feasible == ref.feasible, (name, key, cs, ss)
            if got.feasible:
                assert dyn.violation(got.forces / dyn.force_scale, upper) <= LP_FEAS_TOL
    assert n_feasible > 0
    assert n_feasible < len(modes) or name.startswith("pinch")  # a pinch holds the box in any mode
    assert paths[("highs", True)].n_reused > 0  # the certificate bank answered some
    assert paths[("daqp", False)].n_daqp > 0  # and DAQP others


@pytest.mark.parametrize("name", list(soft_scenes()))
def test_torsion_only_adds_feasible_modes_and_amp_equals_full_mode(name):
    data = soft_scenes()[name]
    scene = scene_from_dict(data)
    for h in data["hand_contacts"]:
        h["torsional_friction"] = 0.0
    point = scene_from_dict(data)
    modes = modes_of(scene)
    libs = {
        (alg, cache): generate_primitives(scene, algorithm=alg, cache=cache, modes=modes)
        for alg in ("amp", "full")
        for cache in (True, False)
    }
    reference = libs[("full", False)].feasible_modes()
    for key, lib in libs.items():
        assert lib.feasible_modes() == reference, key
        check_certificates(lib)
    with_points = generate_primitives(point, algorithm="full", cache=False, modes=modes)
    assert set(with_points.feasible_modes()) <= set(reference)
    if name.startswith("pinch"):  # lifting needs the torsion
        assert "++++|" not in with_points.feasible_modes() and "++++|" in reference


@pytest.mark.parametrize("name", ["press", "mixed"])
def test_point_and_soft_walks_on_one_lattice_keep_their_own_columns(name):
    # the walk plans of a lattice keep each solver shape's mode columns: a point-finger
    # walk first must not hand its 2k-column layout to the soft fingers' 4k columns
    data = soft_scenes()[name]
    soft = scene_from_dict(data)
    for h in data["hand_contacts"]:
        h["torsional_friction"] = 0.0
    point = scene_from_dict(data)
    modes = modes_of(soft)
    reference = generate_primitives(soft, algorithm="full", cache=False, modes=modes)
    generate_primitives(point, algorithm="amp", cache=True, modes=modes)
    after = generate_primitives(soft, algorithm="amp", cache=True, modes=modes)
    assert after.feasible_modes() == reference.feasible_modes()
    check_certificates(after)


def lift(data, backend, reuse, cached):
    dyn = contact_dynamics(scene_from_dict(data))
    solver = (
        CachedFeasibilitySolver(dyn, reuse, backend) if cached else UncachedFeasibilitySolver(dyn)
    )
    solver.solve("0000", "00000000")  # a hot start from another mode first
    return dyn, solver.solve("++++", "")


PATHS = [("highs", False, False), ("highs", False, True), ("highs", True, True)]
PATHS += [("daqp", False, True), ("daqp", True, True)]


@pytest.mark.parametrize(("backend", "reuse", "cached"), PATHS)
@pytest.mark.parametrize(
    ("com_offset", "limit", "mass", "angle"),
    [(0.02, 20.0, 1.0, 0.0), (0.02, 30.0, 2.0, 1.1), (0.035, 12.0, 0.5, -2.0)],
)
def test_a_pinch_lifts_an_offset_box_iff_gamma_reaches_x_m_g_over_2f(
    com_offset, limit, mass, angle, backend, reuse, cached
):
    gamma_star = com_offset * mass * G / (2.0 * limit)
    for factor, feasible in ((1.001, True), (0.999, False), (0.0, False), (3.0, True)):
        data = pinch_dict(factor * gamma_star, com_offset, limit, mass, angle)
        dyn, result = lift(data, backend, reuse, cached)
        assert result.feasible is feasible, factor
        if feasible:
            lam = result.forces
            for h in range(2):  # each fingertip within its normal force limit
                assert lam[dyn.hand_columns(h)].sum() <= limit * (1.0 + LP_FEAS_TOL)
    # the COM on the pinch axis needs no torsion
    _, result = lift(pinch_dict(0.0, 0.0, limit, mass, angle), backend, reuse, cached)
    assert result.feasible
