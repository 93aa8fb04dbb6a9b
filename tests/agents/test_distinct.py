"""agents/distinct.py and scripts/count_distinct.py: distinct initial conditions and plans."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from agents.distinct import DistinctCount, count_distinct, format_table, greedy_sequence
from agents.greedy import greedy_action
from tests.agents.conftest import REPO_ROOT


def _script():
    spec = importlib.util.spec_from_file_location(
        "count_distinct", REPO_ROOT / "scripts" / "count_distinct.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_greedy_sequence_is_the_greedy_agents_episode(fake):
    obs, info = fake.reset(seed=3)
    actions, success = greedy_sequence(fake, obs, info)
    # replay: the same seed and the argmax of slot_progress at every step give the same
    obs, info = fake.reset(seed=3)
    replay = []
    done = False
    while not done:
        replay.append(greedy_action(info, fake.action_space.n))
        obs, _, terminated, truncated, info = fake.step(replay[-1])
        done = terminated or truncated
    assert actions == tuple(replay) and success == bool(info["is_success"])
    assert len(actions) >= 1


@pytest.mark.sim
def test_count_distinct_counts_seeds_not_repeats():
    """Seeds 0, 0, 1: two initial conditions; greedy on the first two (the same seed): one
    sequence, since both the env and the agent are deterministic."""
    c = count_distinct("amp_gym/PushBox-v1", [0, 0, 1], n_greedy=2)
    assert (c.n_seeds, c.n_initial_conditions) == (3, 2)
    assert (c.n_greedy_seeds, c.n_greedy_sequences) == (2, 1)
    assert c.n_greedy_successes in (0, 2)


@pytest.mark.sim
def test_a_fixed_world_has_one_initial_condition():
    c = count_distinct(
        "amp_gym/PickUpBook-v1", range(3), n_greedy=0, env_kwargs={"randomize": False}
    )
    assert c.n_initial_conditions == 1 and c.n_greedy_sequences == 0


@pytest.mark.sim
def test_the_command_line_prints_the_table(capsys):
    main = _script().main
    assert main(["--env", "amp_gym/RetrieveBottle-v1", "--seeds", "2", "--greedy", "0"]) == 0
    out = capsys.readouterr().out
    assert "| amp_gym/RetrieveBottle-v1 | 2 | 2 | 0 | 0 | 0 |" in out


@pytest.mark.parametrize(
    ("argv", "field"), [(["--seeds", "0"], "--seeds"), (["--greedy", "-1"], "--greedy")]
)
def test_the_command_line_rejects_bad_counts(argv, field, capsys):
    assert _script().main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(field) and err.count("\n") == 1


def test_format_table_has_one_row_per_env():
    counts = [DistinctCount("a", 3, 2, 1, 1, 0), DistinctCount("b", 5, 5, 5, 4, 3)]
    lines = format_table(counts).splitlines()
    assert len(lines) == 4 and lines[3] == "| b | 5 | 5 | 5 | 4 | 3 |"
    assert np.all([line.startswith("|") for line in lines])
