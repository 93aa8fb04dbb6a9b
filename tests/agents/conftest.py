"""Fixtures for the agent tests: the fake contract env, and the real env ids when they exist."""

from __future__ import annotations

import functools
from pathlib import Path

import gymnasium as gym
import pytest

from tests.agents import fake_env

REPO_ROOT = Path(__file__).resolve().parents[2]
FAKE_ID = f"tests.agents.fake_env:{fake_env.ENV_ID}"
REAL_IDS = (
    "amp_gym/PushBox-v0",
    "amp_gym/PivotBlock-v0",
    "amp_gym/PickUpBook-v0",
    "amp_gym/RetrieveBottle-v0",
)


@functools.cache
def real_env_error(env_id: str) -> str | None:
    """Why ``gym.make(env_id)`` fails (``None`` when it works)."""
    import amp_gym  # noqa: F401  (registers the ids)

    try:
        gym.make(env_id).close()
    except Exception as exc:  # noqa: BLE001 (report any failure as the skip reason)
        return f"{type(exc).__name__}: {exc}"
    return None


def make_real(env_id: str, **kwargs) -> gym.Env:
    """The real env, or skip while it is not implemented yet."""
    if env_id not in gym.registry and real_env_error(env_id) is not None:
        pytest.skip(f"{env_id} is not registered yet ({real_env_error(env_id)})")
    return gym.make(env_id, **kwargs)


@pytest.fixture
def fake():
    env = gym.make(FAKE_ID)
    yield env
    env.close()
