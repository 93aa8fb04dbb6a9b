"""The reward of one step on hand-made outcomes: signs, the terminal bonus, the penalties."""

from __future__ import annotations

import pytest

from amp_gym.envs.reward import REWARD, RewardTerms, step_reward


def test_the_documented_terms():
    assert REWARD == RewardTerms(progress=10.0, success=10.0, step=0.01, invalid=0.1, diverged=1.0)


@pytest.mark.parametrize(("before", "after"), [(0.3, 0.2), (0.2, 0.3), (0.1, 0.1), (0.05, 0.0)])
def test_progress_is_paid_per_metre_closer_and_charged_per_metre_farther(before, after):
    reward = step_reward(distance_before=before, distance_after=after)
    assert reward == pytest.approx(-0.01 + 10.0 * (before - after))
    back = step_reward(distance_before=after, distance_after=before)
    assert reward + back == pytest.approx(-0.02)  # there and back: only the step costs
    assert (reward > -0.01) == (after < before)


def test_the_success_bonus_is_added_once_on_the_step_that_reaches_the_goal():
    plain = step_reward(distance_before=0.03, distance_after=0.01)
    assert step_reward(distance_before=0.03, distance_after=0.01, success=True) == plain + 10.0


def test_an_invalid_action_or_a_blow_up_pays_no_progress():
    assert step_reward(invalid=True, distance_before=1.0, success=True) == -0.01 - 0.1
    assert step_reward(diverged=True, distance_before=1.0, success=True) == -0.01 - 1.0
    assert step_reward() == -0.01


def test_other_terms():
    terms = RewardTerms(progress=1.0, success=0.0, step=0.5, invalid=2.0, diverged=3.0)
    assert step_reward(distance_before=2.0, distance_after=0.0, terms=terms) == 1.5
    assert step_reward(invalid=True, terms=terms) == -2.5
