"""Fixtures for the agent tests: the fake contract env and the real env ids."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

from tests.agents import fake_env

REPO_ROOT = Path(__file__).resolve().parents[2]
FAKE_ID = f"tests.agents.fake_env:{fake_env.ENV_ID}"
REAL_IDS = (
    "amp_gym/PushBox-v1",
    "amp_gym/PivotBlock-v1",
    "amp_gym/PickUpBook-v1",
    "amp_gym/RetrieveBottle-v1",
)


def make_real(env_id: str, **kwargs) -> gym.Env:
    """A real amp_gym env (every id in REAL_IDS exists: a failure to make one is an error)."""
    import amp_gym  # noqa: F401  (registers the ids)

    return gym.make(env_id, **kwargs)


@pytest.fixture
def fake():
    env = gym.make(FAKE_ID)
    yield env
    env.close()


@pytest.fixture
def baseline_ids():
    """FakeReach's hand-written and low-level ids, registered for one test."""
    from tests.agents.fake_baselines import registered

    with registered() as ids:
        yield ids
