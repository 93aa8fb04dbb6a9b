"""The DAQP back end of Problem 7.1 against HiGHS (the reference), mode by mode."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from amp_gym.amp import (
    CachedFeasibilitySolver,
    contact_dynamics,
    generate_libraries,
    generate_primitives,
    make_solver,
)
from amp_gym.bench.scenes import BENCHMARK_SCENES, benchmark_scene
from amp_gym.errors import InvalidOption
from amp_gym.highs import INF
from amp_gym.modes import enumerate_modes
from amp_gym.tolerances import LP_FEAS_TOL
from tests.amp.helpers import box_scene, modes_of
from tests.amp.test_amp import random_scenes


def every_mode(modes):
    return [(cs, ss) for cs in modes.cs.signs for ss in modes.ss[cs].signs]


def compare_every_mode(scene, modes, order=None, reuse=False):
    """DAQP and HiGHS flag every mode alike; DAQP's answers pass HiGHS' checks."""
    dyn = contact_dynamics(scene)
    highs = CachedFeasibilitySolver(dyn, reuse_certificates=reuse, lp_backend="highs")
    fast = CachedFeasibilitySolver(dyn, reuse_certificates=reuse, lp_backend="daqp")
    mode_list = every_mode(modes)
    if order is not None:
        mode_list = [mode_list[i] for i in order]
    for cs, ss in mode_list:
        a, b = highs.solve(cs, ss), fast.solve(cs, ss)
        assert a.feasible == b.feasible, (scene.name, cs, ss)
        if b.feasible:
            upper = dyn.column_upper(cs, ss)
            assert dyn.violation(b.forces / dyn.force_scale, upper) <= LP_FEAS_TOL
    assert fast.n_solves == highs.n_solves == len(mode_list)
    assert fast.n_daqp + fast.n_daqp_unverified + fast.n_reused == len(mode_list)
    return fast


def test_daqp_equals_highs_on_every_mode_of_every_benchmark_scene():
    n_daqp = n_unverified = 0
    for name in BENCHMARK_SCENES:
        scene = benchmark_scene(name)
        fast = compare_every_mode(scene, enumerate_modes(scene))
        n_daqp += fast.n_daqp
        n_unverified += fast.n_daqp_unverified
    # DAQP answers (nearly) everything itself: HiGHS is the fallback, not the work horse
    assert n_unverified <= 0.01 * (n_daqp + n_unverified)


@settings(
    max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(random_scenes())
def test_daqp_equals_highs_on_every_mode_of_random_scenes(scene):
    compare_every_mode(scene, modes_of(scene))


@pytest.mark.parametrize("seed", [0, 1])
def test_daqp_with_the_certificate_bank_in_any_order(seed):
    scene = box_scene(
        hands=[{"point": [0.1, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8, "max_normal_force": 25.0}]
    )
    modes = modes_of(scene)
    order = np.random.default_rng(seed).permutation(modes.n_ss_total)
    fast = compare_every_mode(scene, modes, order=order, reuse=True)
    assert fast.n_reused > 0 and fast.n_daqp > 0


def test_daqp_infeasible_answers_are_farkas_rays_kept_for_the_bank():
    scene = box_scene(hands=[])  # no fingertip: only the resting modes are feasible
    dyn = contact_dynamics(scene)
    fast = CachedFeasibilitySolver(dyn, reuse_certificates=False, lp_backend="daqp")
    result = fast.solve("0000", "+0+0+0+0")  # all sliding along +x: friction pushes back
    assert not result.feasible and fast.n_daqp == 1
    z, tol = fast._ray
    upper = dyn.column_upper("0000", "+0+0+0+0")
    assert z[upper == INF].max() <= tol  # the ray separates every active generator
    assert fast.solve("0000", "00000000").feasible


def test_libraries_are_the_same_with_either_back_end():
    scene = benchmark_scene("cup_on_table_6")
    hands = [scene.hand_contacts, scene.hand_contacts[:1]]
    modes = enumerate_modes(scene)
    for algorithm in ("amp", "full"):
        a = generate_libraries(scene, hands, algorithm, modes=modes, lp_backend="highs")
        b = generate_libraries(scene, hands, algorithm, modes=modes, lp_backend="daqp")
        for x, y in zip(a, b, strict=True):
            assert x.feasible_modes() == y.feasible_modes()
            assert x.feasibility.ss == y.feasibility.ss


def test_bad_back_end_is_a_clear_error():
    dyn = contact_dynamics(box_scene())
    with pytest.raises(InvalidOption, match="lp_backend"):
        make_solver(dyn, lp_backend="glpk")
    with pytest.raises(InvalidOption, match="lp_backend"):
        make_solver(dyn, cache=False, lp_backend="daqp")
    with pytest.raises(InvalidOption, match="lp_backend"):
        generate_primitives(box_scene(), lp_backend="nope")


def test_env_runner_uses_daqp_and_equals_highs_on_the_env_scene():
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the env ids)

    env = gym.make("amp_gym/PushBox-v1")
    try:
        env.reset(seed=0)
        base = env.unwrapped
        runner = base.runner
        assert runner.lp_backend == "daqp"  # the env's default
        world = base.world
        free = list(world.free_placements(tuple(world.candidate_placements())))
        _, _, fast = runner.run(world, free)
        runner.lp_backend = "highs"
        _, _, reference = runner.run(world, free)
    finally:
        env.close()
    assert fast.keys() == reference.keys() and fast
    for name in fast:
        assert fast[name].feasible_modes() == reference[name].feasible_modes()
