"""PegOutOfHole-v1: a straight pull slips (model and physics); lever, then lift from below."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

import amp_gym  # noqa: F401 -- registers the ids
from amp_gym.amp import contact_dynamics, solve_feasibility
from amp_gym.envs.peg_out_of_hole import (
    LEDGE_SIDES,
    PegOutOfHoleEnv,
    PegOutOfHoleOptions,
    PegOutOfHoleTask,
)
from amp_gym.errors import InvalidOption
from amp_gym.sim.transforms import rotation_matrix

pytestmark = pytest.mark.sim

ENV_ID = "amp_gym/PegOutOfHole-v1"
_HOLE_TOP = 0.05  # m: the hole block's top (the module's constant, restated)
_G = 9.81
# -x face down: the peg's pose after it tipped towards the ledge (rotation -90° about y)
_LYING = np.array([0.0, -math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)])


@pytest.fixture
def env():
    env = gym.make(ENV_ID, randomize=False)
    try:
        yield env
    finally:
        env.close()


def _slot(env, name: str) -> int:
    return env.unwrapped.slot_names.index(name)


def _placement(world, name: str):
    return {p.name: p for p in world.candidate_placements()}[name]


def _put(env, position, quaternion, settle: int = 60):
    """Place the peg (fingertips parked), let it settle, and refill the slots."""
    u = env.unwrapped
    with u.world.reset_context():
        u.world.set_object_pose(position, quaternion)
    u.world.step(settle)
    u._holding = None
    u._refresh()
    return u._public_info()


# ------------------------------------------------------------------ contract


def test_check_env_and_spaces(env):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
    u = env.unwrapped
    assert u.n_slots == 21 and u.slot_names[-1] == "held/release"
    assert env.observation_space.shape == (17 + 5 + 8 * 21,)


def test_same_seed_same_world_different_seeds_differ():
    a, b = gym.make(ENV_ID), gym.make(ENV_ID)
    try:
        obs_a, info_a = a.reset(seed=100000)
        obs_b, _ = b.reset(seed=100000)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert a.unwrapped.parameters == b.unwrapped.parameters
        step = int(np.argmax(np.where(info_a["action_mask"], info_a["slot_progress"], -np.inf)))
        out_a, out_b = a.step(step), b.step(step)
        np.testing.assert_array_equal(out_a[0], out_b[0])
        assert out_a[1] == out_b[1]
        worlds = set()
        for seed in range(5):
            a.reset(seed=seed)
            worlds.add(tuple(round(v, 9) for v in a.unwrapped.parameters.values()))
        assert len(worlds) == 5
    finally:
        a.close()
        b.close()


def test_snapshot_restores_and_replays(env):
    _, info = env.reset(seed=0)
    u = env.unwrapped
    token = u.save_state()
    lever = _slot(env, "top_edge/lever-x")
    assert info["action_mask"][lever]
    first = env.step(lever)
    u.restore_state(token)
    second = env.step(lever)
    np.testing.assert_array_equal(first[0], second[0])
    assert first[1] == second[1]


def test_the_checks_every_task_passes():
    """The declaration, docstring and layout checks the other tasks' tests run."""
    from tests.envs import test_observation, test_variation

    test_variation.test_every_task_draws_the_object_factors_first_then_its_pose(PegOutOfHoleTask)
    test_variation.test_the_docstring_documents_every_drawn_quantity_with_its_range(
        PegOutOfHoleTask, PegOutOfHoleEnv
    )
    test_variation.test_the_ranges_really_vary_each_task(PegOutOfHoleTask)
    test_observation.test_the_env_spaces_and_docstring_tables_follow_the_layout(PegOutOfHoleEnv)


def test_variation_draws_within_the_documented_ranges():
    env = gym.make(ENV_ID)
    try:
        variation = env.unwrapped.task.variation
        for seed in range(6):
            env.reset(seed=seed)
            for key, value in env.unwrapped.parameters.items():
                assert variation[key].low <= value <= variation[key].high, key
        env.reset(seed=3)
        p, w = env.unwrapped.parameters, env.unwrapped.world
        assert w.object_mass() == pytest.approx(0.3 * p["mass"])
        assert w.lateral_friction("fingertip0") == pytest.approx(0.3 * p["fingertip_friction"])
        walls = {b.name: b for b in w.environment_boxes()}
        apart = np.linalg.norm(walls["hole_+x"].position[:2] - walls["hole_-x"].position[:2])
        # the ±x walls' centres are the hole's width plus one wall thickness (1.5 cm) apart
        width = float(w.object_geometry.extents[0]) + 2 * p["clearance"]
        assert apart == pytest.approx(width + 0.015)
    finally:
        env.close()


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"fingertip_max_force": -1.0}, "fingertip_max_force"),
        ({"fingertip_friction": -0.1}, "fingertip_friction"),
        ({"rotation_step": 0.0}, "rotation_step"),
        ({"lift_step": float("nan")}, "lift_step"),
        ({"randomize": {"clearence": (0.001, 0.002)}}, "clearance"),
        ({"randomize": {"clearance": (-0.001, 0.002)}}, r"randomize\['clearance'\]"),
        ({"object_shape": "cylinder"}, "object_shape"),
        ({"lever_step": 0.1}, "unknown option"),
    ],
)
def test_bad_options_raise_one_line_invalid_option(options, match):
    with pytest.raises(InvalidOption, match=match) as err:
        gym.make(ENV_ID, **options).reset(seed=0)
    assert "\n" not in str(err.value)


def test_the_defaults_are_the_weak_slippery_fingertips():
    defaults = PegOutOfHoleOptions()
    assert defaults.fingertip_friction == 0.3 and defaults.fingertip_max_force == 4.0


# ------------------------------------------------------------------ the straight pull


def _pull_threshold(world) -> tuple[float, float]:
    """The force limit a pinch-and-lift needs, by AMP's LP: ``(infeasible at, feasible at)``.

    Problem 7.1 for the start scene with the ``grasp+x`` fingertips sticking and every
    environment contact separating, bisected over the fingertips' force limit.
    """
    placement = _placement(world, "grasp+x")
    mu = world.placement_hand_contacts(placement)[0].mu

    def feasible(force: float) -> bool:
        hands = placement.hand_contacts([mu, mu], [force, force])
        scene = world.scene(hand_contacts=hands)
        return bool(solve_feasibility(contact_dynamics(scene), "+" * scene.n_contacts, "").feasible)

    lo, hi = 1.0, 20.0
    assert not feasible(lo) and feasible(hi)
    for _ in range(20):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return lo, hi


@pytest.mark.parametrize("seed", [0, 1, 100000])
def test_the_straight_pull_is_infeasible_in_the_model_at_the_hand_limit(seed):
    """The LP's threshold is the pyramid's ``m g / (2 μ / √2)``, above the 4 N limit."""
    env = gym.make(ENV_ID)
    try:
        _, info = env.reset(seed=seed)
        world = env.unwrapped.world
        lo, hi = _pull_threshold(world)
        mu = world.lateral_friction("fingertip0") * world.lateral_friction("object")
        pyramid = world.object_mass() * _G / (2.0 * mu / math.sqrt(2.0))
        assert lo <= pyramid * 1.001 and hi >= pyramid * 0.999
        assert lo > env.unwrapped.options.fingertip_max_force
        # and so AMP fills no lift slot at the start
        assert not any(info["action_mask"][_slot(env, f"{g}/lift")] for g in ("top", "grasp"))
    finally:
        env.close()


def _physical_pull(env, seed: int, force: float) -> float:
    """Pinch the peg's sides (``grasp+x``) with ``force`` and raise the fingertips 3 cm.

    Drives the fingertips directly (no AMP): 2 mm inside the faces, then up in 240 physics
    steps, then 60 more. Returns how far (m) the peg rose.
    """
    env.reset(seed=seed)
    world = env.unwrapped.world
    placement = _placement(world, "grasp+x")
    z0 = float(world.object_pose()[0][2])
    for j, centre in enumerate(world.placement_targets(placement, standoff=0.005)):
        world.teleport_fingertip(j, centre)
    press = world.placement_targets(placement, standoff=-0.002)
    for j in range(2):
        world.move_fingertip(j, press[j], max_force=force)
    world.step(60)
    for k in range(1, 241):
        for j in range(2):
            world.move_fingertip(j, press[j] + np.array([0.0, 0.0, 0.03 * k / 240]))
        world.step(1)
    world.step(60)
    return float(world.object_pose()[0][2]) - z0


@pytest.mark.slow
def test_the_straight_pull_slips_in_pybullet_and_a_stronger_hand_lifts():
    env = gym.make(ENV_ID)
    try:
        seeds = range(100000, 100010)
        weak = [_physical_pull(env, s, env.unwrapped.options.fingertip_max_force) for s in seeds]
        assert max(weak) < 0.002, weak  # 0 of 10 starts: the fingertips slip
        strong = [_physical_pull(env, s, 8.0) for s in seeds[:3]]
        assert min(strong) > 0.025, strong  # the same pull with 8 N carries it up
    finally:
        env.close()


# ------------------------------------------------------------------ lever, then lift


def test_no_single_primitive_solves_the_start(env):
    _, info = env.reset(seed=0)
    u = env.unwrapped
    token = u.save_state()
    filled = np.flatnonzero(info["action_mask"])
    assert filled.size
    for action in filled:
        u.restore_state(token)
        _, _, _, _, step_info = env.step(int(action))
        assert not step_info["is_success"], u.slot_names[action]


def _ledge_side(env) -> str:
    return LEDGE_SIDES[env.unwrapped.task.ledge_index()]


def _lever_then_lift(env, seed: int, max_steps: int = 6) -> bool:
    """A lever towards the ledge (``side_high``), release if held, then ``grasp/lift``."""
    _, info = env.reset(seed=seed)
    plan = [_slot(env, f"side_high/lever{_ledge_side(env)}")]
    for _ in range(max_steps):
        if not plan:
            mask = info["action_mask"]
            release, lift = _slot(env, "held/release"), _slot(env, "grasp/lift")
            plan = [lift if mask[lift] else release]
        _, _, terminated, truncated, info = env.step(plan.pop(0))
        if info["is_success"]:
            return True
        if terminated or truncated:
            return False
    return False


@pytest.mark.slow
def test_lever_then_lift_from_below_succeeds():
    env = gym.make(ENV_ID)
    try:
        wins = [_lever_then_lift(env, s) for s in range(100000, 100005)]
        assert sum(wins) >= 4, wins
    finally:
        env.close()


def test_lever_tips_the_peg_over_the_rim_onto_the_ledge_and_frees_a_grasp_from_below(env):
    _, info = env.reset(seed=0)
    world = env.unwrapped.world
    assert not info["action_mask"][_slot(env, "grasp/lift")]
    _, _, _, _, info = env.step(_slot(env, "top_edge/lever-x"))
    # tilted on the hole's -x rim, the finger still holding it (it cannot stand alone)
    tilt = math.acos(rotation_matrix(world.object_pose()[1])[2, 2])
    assert math.radians(10.0) < tilt < math.radians(60.0)
    assert "hole_-x" in {c.body for c in world.environment_contacts()}
    assert info["action_mask"][_slot(env, "held/release")]
    _, _, _, _, info = env.step(_slot(env, "held/release"))
    # it tips across the gap: lying on the rim and the ledge, its middle over the gap
    touching = {c.body for c in world.environment_contacts()}
    assert touching == {"hole_-x", "ledge"}
    assert abs(rotation_matrix(world.object_pose()[1])[2, 2]) < 0.1
    assert info["action_mask"][_slot(env, "grasp/lift")]
    assert info["placement"] == "face+z@-x"


def test_the_ledge_stands_on_the_drawn_side_and_is_observed():
    env = gym.make(ENV_ID)
    try:
        sides = set()
        for seed in range(8):
            obs, _ = env.reset(seed=seed)
            u = env.unwrapped
            side = _ledge_side(env)
            sides.add(side)
            boxes = {b.name: b for b in u.world.environment_boxes()}
            away = boxes["ledge"].position - boxes["hole_base"].position
            away[2] = 0.0
            direction = u.task.ledge_direction()
            np.testing.assert_allclose(away / np.linalg.norm(away), direction, atol=1e-9)
            # the hole's wall on that side is between the hole and the ledge
            wall = boxes[f"hole_{side}"].position - boxes["hole_base"].position
            assert float(wall[:2] @ direction[:2]) > 0.0
            # rows 19-21: the direction in the peg's frame (upright: the hole's axis)
            axis = np.zeros(3)
            axis["xy".index(side[1])] = 1.0 if side[0] == "+" else -1.0
            np.testing.assert_allclose(obs[19:22], axis, atol=1e-3)  # settled: ~1e-4 rad tilt
        assert len(sides) >= 3
    finally:
        env.close()


def test_the_desired_twist_leads_up_and_over_the_ledge_side_rim(env):
    env.reset(seed=0)
    twist = env.unwrapped.task.desired_twist(env.unwrapped.world)
    # upright, ledge at -x: shortfall 3.2 cm up and 3.2 cm towards -x, no rotation
    np.testing.assert_allclose(twist, [-0.032, 0.0, 0.032, 0.0, 0.0, 0.0], atol=1e-4)


def test_a_lever_away_from_the_ledge_does_not_reach_it(env):
    _, info = env.reset(seed=0)
    away = _slot(env, "side_high/lever+x")
    assert info["action_mask"][away]
    _, _, terminated, _, info = env.step(away)
    if not terminated and info["action_mask"][_slot(env, "held/release")]:
        _, _, terminated, _, info = env.step(_slot(env, "held/release"))
    world = env.unwrapped.world
    assert "ledge" not in {c.body for c in world.environment_contacts()}
    assert not info["is_success"]


# ------------------------------------------------------------------ success


def test_success_on_constructed_states(env):
    """Lying, pinched from above and below at some height, after 60 physics steps."""
    env.reset(seed=0)
    u = env.unwrapped
    world, task = u.world, u.task
    half_w = float(world.object_geometry.extents[0]) / 2.0
    grasp = _placement(world, "grasp+x")

    def held_at(z: float, fingers: bool = True) -> bool:
        with world.reset_context():
            world.set_object_pose([-0.05, 0.0, z], _LYING)
            if fingers:
                for j, c in enumerate(world.placement_targets(grasp)):
                    world.teleport_fingertip(j, c)
                for j, c in enumerate(world.placement_targets(grasp, standoff=-0.002)):
                    world.move_fingertip(j, c)
        world.step(60)
        return task.is_success(world)

    assert held_at(_HOLE_TOP + half_w + 0.03)  # 3 cm above: out, held, touching nothing
    assert len(world.hand_contacts()) == 2 and not world.environment_contacts()
    # the fingertip below carries the weight by normal force, within its 4 N, no friction
    top, below = (world.fingertip_contact_force(j) for j in range(2))
    assert below[2] - (-top[2]) == pytest.approx(world.object_mass() * _G, rel=0.05)
    assert below[2] < u.options.fingertip_max_force
    assert np.linalg.norm(below[:2]) < 0.05 and np.linalg.norm(top[:2]) < 0.05
    assert not held_at(_HOLE_TOP + half_w + 0.01)  # 1 cm above: not high enough
    assert 0.005 < task.goal_distance(world) < 0.015
    assert not held_at(_HOLE_TOP + half_w + 0.03, fingers=False)  # dropped: not held
    assert world.environment_contacts()
    # standing in the hole, pinched: held, but not out of the hole
    env.reset(seed=0)
    for j, c in enumerate(world.placement_targets(grasp)):
        world.teleport_fingertip(j, c)
    world.step(5)
    assert world.hand_contacts() and not task.is_success(world)
    assert task.goal_distance(world) == pytest.approx(0.012 + 0.02, abs=1e-3)


def test_after_a_successful_step_the_peg_is_out_and_held(env):
    env.reset(seed=0)
    env.step(_slot(env, "top_edge/lever-x"))
    env.step(_slot(env, "held/release"))
    _, _, terminated, _, info = env.step(_slot(env, "grasp/lift"))
    world = env.unwrapped.world
    assert info["is_success"] and terminated
    assert not world.environment_contacts() and len(world.hand_contacts()) == 2
    assert float(world.object_pose()[0][2]) > _HOLE_TOP + 0.015


# ------------------------------------------------------------------ masks


def test_no_valid_action_ends_the_episode():
    """Seed 100001 (ledge on the hole's -y side): a lever towards +x tips the peg off the
    block onto the table, where nothing is feasible and nothing holds it."""
    env = gym.make(ENV_ID)
    try:
        env.reset(seed=100001)
        assert _ledge_side(env) == "-y"
        _, _, terminated, truncated, info = env.step(_slot(env, "side_high/lever+x"))
        assert {c.body for c in env.unwrapped.world.environment_contacts()} == {"table"}
        assert not env.unwrapped.action_masks().any() and info["no_valid_action"]
        assert terminated and not truncated and not info["is_success"] and not info["failure"]
        # a step taken there anyway: a penalised no-op that terminates again
        _, reward, terminated, _, info = env.step(0)
        assert info["invalid_action"] and terminated and info["no_valid_action"]
        assert reward < 0.0
    finally:
        env.close()


def test_a_state_with_a_valid_slot_does_not_end(env):
    _, info = env.reset(seed=0)
    assert info["action_mask"].any() and not info["no_valid_action"]
    empty = int(np.flatnonzero(~info["action_mask"])[0])
    _, _, terminated, _, info = env.step(empty)
    assert info["invalid_action"] and not terminated
