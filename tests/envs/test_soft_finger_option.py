"""The ``fingertip_torsional_friction`` option: PyBullet's fingertips and AMP's hand contacts."""

from __future__ import annotations

import math

import pytest

from amp_gym.envs.options import resolve_options
from amp_gym.envs.push_box import PushBoxTask
from amp_gym.errors import InvalidOption
from tests.envs.helpers import reset_env

pytestmark = pytest.mark.sim


@pytest.mark.parametrize("value", [-0.001, math.nan, math.inf, "soft", True])
def test_bad_values_are_invalid_options_naming_it(value):
    with pytest.raises(InvalidOption, match="^fingertip_torsional_friction: expected"):
        resolve_options(PushBoxTask, {"fingertip_torsional_friction": value})


def test_the_default_is_point_fingers():
    assert resolve_options(PushBoxTask, {}).fingertip_torsional_friction == 0.0


@pytest.mark.parametrize("model_friction", [None, 0.5])
@pytest.mark.parametrize("gamma", [0.0, 0.004])
def test_the_option_is_the_fingertips_spinning_friction_and_the_hand_contacts_gamma(
    gamma, model_friction
):
    options = {"fingertip_torsional_friction": gamma, "model_fingertip_friction": model_friction}
    with reset_env("amp_gym/PushBox-v1", seed=0, **options) as (env, _, _):
        base = env.unwrapped
        world = base.world
        mu_obj = world.lateral_friction("object")
        for i in range(2):
            assert world.spinning_friction(f"fingertip{i}") == pytest.approx(gamma)
        for placement in world.candidate_placements():
            hands = base.runner.hand_contacts(world, placement)
            assert [h.torsional_friction for h in hands] == pytest.approx(
                [gamma * mu_obj] * placement.n_fingers
            )
