"""The executor's settling rule: bounded by its step budget, stops only at rest."""

from __future__ import annotations

import pytest

from amp_gym.envs.executor import ExecutionSettings, SettleRule, settle
from amp_gym.sim import World


@pytest.mark.sim
@pytest.mark.parametrize("budget", [8, 20, 40])
def test_settle_stays_within_the_rule_budget_while_the_object_falls(budget):
    with World() as world:
        position, quaternion = world.object_pose()
        world.set_object_pose(position + [0.0, 0.0, 0.3], quaternion)  # falling for ~0.25 s
        rule = SettleRule(min_substeps=4, max_substeps=budget, speed=0.01)
        n = settle(world, ExecutionSettings(settle=rule))
        # the budget is checked every 4 steps, starting after the first min_substeps
        assert budget <= n < budget + 4
        assert world.time == pytest.approx(n * world.timestep)


@pytest.mark.sim
def test_settle_stops_early_on_a_resting_object_after_four_calm_checks():
    with World() as world:
        world.step(240)  # at rest on the table
        rule = SettleRule(min_substeps=6, max_substeps=120, speed=0.01)
        assert settle(world, ExecutionSettings(settle=rule)) == 6 + 4 * 3
        # a zero speed threshold is never met: the whole budget is spent
        never = SettleRule(min_substeps=6, max_substeps=30, speed=0.0)
        assert settle(world, ExecutionSettings(settle=never)) == 30
