"""PivotBlock-v1's goal position: the pivot alone misses it, slides of the lying block reach it."""

from __future__ import annotations

import numpy as np
import pytest

from agents.greedy import GreedyAgent
from tests.agents.conftest import make_real

pytestmark = [pytest.mark.sim, pytest.mark.slow]


@pytest.mark.parametrize(
    ("seed", "slide"),
    [(0, "+z"), (1, "-z")],  # goal_offset +10.4 cm (past the pivot), -11.3 cm (short of it)
)
def test_a_far_goal_needs_slides_after_the_pivot(seed, slide):
    env = make_real("amp_gym/PivotBlock-v1")
    obs, info = env.reset(seed=seed)
    u = env.unwrapped
    offset = u.parameters["goal_offset"]
    assert abs(offset) > 0.1 and np.sign(offset) == (1 if slide == "+z" else -1)
    agent = GreedyAgent(env)
    names, lying_error = [], None
    done = False
    while not done:
        action = agent.act(obs, info)
        names.append(info["slot_names"][action])
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        if lying_error is None and u.task._angle_error(u.world) < np.radians(10.0):
            lying_error = float(np.linalg.norm(u.task._position_error(u.world)))
            assert not info["is_success"]  # lying, but not at the goal position
    assert info["is_success"]
    assert lying_error == pytest.approx(abs(offset), abs=0.02)  # the pivot left it all
    pivots = [n for n in names if "/pivot" in n]
    slides = [n for n in names if "/pivot" not in n]
    assert names[: len(pivots)] == pivots  # pivot first, then slide
    assert slides and all(n.endswith("/" + slide) for n in slides), names
    assert len(slides) >= round(abs(offset) / 0.025) - 1  # 2.5 cm per slide, 2 cm tolerance
    env.close()
