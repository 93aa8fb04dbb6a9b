"""PivotBlock-v1's goal position: the pivot alone misses it; slides of the lying block reach it."""

from __future__ import annotations

import math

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
    offset, lateral = u.parameters["goal_offset"], u.parameters["goal_lateral"]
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
    # the pivot left the whole offset to the slides
    assert lying_error == pytest.approx(math.hypot(offset, lateral), abs=0.02)
    pivots = [n for n in names if "/pivot" in n]
    slides = [n for n in names if "/pivot" not in n]
    assert names[: len(pivots)] == pivots  # pivot first, then slide
    along = [n for n in slides if n.endswith("/" + slide)]
    aside = [n for n in slides if n.endswith(("/+y", "/-y"))]
    assert len(along) + len(aside) == len(slides), names  # never the other way along
    assert len(along) >= 2  # > 10 cm to go, 2 cm tolerance: several slides along the heading
    env.close()
