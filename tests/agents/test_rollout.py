"""agents.rollout and ``amp-gym rollout``: statistics, JSON, GIF, exit codes."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from agents.rollout import (
    RolloutReport,
    format_table,
    parse_env_kwargs,
    run_rollouts,
    wilson_interval,
)
from amp_gym.cli import main
from amp_gym.errors import InvalidOption
from tests.agents.conftest import FAKE_ID, REPO_ROOT


@pytest.mark.parametrize(
    ("k", "n", "expected"),
    [
        (0, 0, (0.0, 1.0)),
        (0, 10, (0.0, 0.2775)),
        (10, 10, (0.7225, 1.0)),
        (5, 10, (0.2366, 0.7634)),
        (18, 20, (0.6990, 0.9721)),
    ],
)
def test_wilson_interval(k, n, expected):
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(expected[0], abs=1e-4)
    assert hi == pytest.approx(expected[1], abs=1e-4)


def test_wilson_interval_rejects_impossible_counts():
    with pytest.raises(ValueError, match="0 <= n_successes <= n_trials"):
        wilson_interval(3, 2)


def test_parse_env_kwargs_reads_literals_and_words():
    assert parse_env_kwargs(["mass:2.5", "shape:rhomboid", "wall:True", "size:[1, 2]"]) == {
        "mass": 2.5,
        "shape": "rhomboid",
        "wall": True,
        "size": [1, 2],
    }
    with pytest.raises(InvalidOption, match="expected key:value, got 'mass'"):
        parse_env_kwargs(["mass"])


def test_run_rollouts_aggregates_the_episodes(tmp_path):
    report = run_rollouts(FAKE_ID, "greedy", n_episodes=4, seed=2, gif_path=tmp_path / "ep0.gif")
    assert report.n_episodes == 4 and len(report.episodes) == 4
    assert [e.seed for e in report.episodes] == [2, 3, 4, 5]
    assert report.success_rate == report.n_successes / 4
    lo, hi = report.success_ci95
    assert 0 <= lo <= report.success_rate <= hi <= 1
    total_steps = sum(e.n_steps for e in report.episodes)
    assert report.mean_steps == total_steps / 4
    assert sum(report.primitives.values()) == total_steps
    assert all("|" in mode or mode == "(no-op)" for mode in report.primitives)
    assert list(report.primitives.values()) == sorted(report.primitives.values(), reverse=True)
    assert report.time_per_step_ms == pytest.approx(
        report.agent_ms_per_step + report.env_ms_per_step
    )
    assert (tmp_path / "ep0.gif").stat().st_size > 0
    d = json.loads(json.dumps(report.to_dict()))
    assert d["success_ci95"] == list(report.success_ci95) and len(d["episodes"]) == 4
    assert "| success rate |" in report.to_markdown()
    assert format_table([report]).count("\n") == 2
    assert RolloutReport.from_dict(d) == report  # the JSON round-trips
    with pytest.raises(InvalidOption, match="rollout report"):
        RolloutReport.from_dict({k: v for k, v in d.items() if k != "n_successes"})


def test_run_rollouts_is_reproducible():
    a = run_rollouts(FAKE_ID, "random", n_episodes=3, seed=0)
    b = run_rollouts(FAKE_ID, "random", n_episodes=3, seed=0)
    assert [e.episode_return for e in a.episodes] == [e.episode_return for e in b.episodes]


def test_rollout_cli_writes_json_to_stdout_and_file(tmp_path, capsys):
    out = tmp_path / "r.json"
    args = f"rollout --env {FAKE_ID} --agent search --episodes 2 --seed 1 --json {out}"
    args += f" --env-kwargs p_empty:0.1 --gif {tmp_path / 'a.gif'} --agent-kwargs max_nodes:5"
    code = main(args.split())
    captured = capsys.readouterr()
    assert code == 0, captured.err
    data = json.loads(captured.out)
    assert data == json.loads(out.read_text())
    assert data["agent"] == "search" and data["n_episodes"] == 2 and data["seed"] == 1
    assert data["env_kwargs"] == {"p_empty": 0.1}
    assert set(data) >= {
        "success_rate",
        "success_ci95",
        "mean_return",
        "mean_steps",
        "time_per_step_ms",
        "primitives",
        "slots",
        "episodes",
    }
    assert "| success rate |" in captured.err
    assert (tmp_path / "a.gif").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--env", "amp_gym/NoSuchTask-v0"], "env: "),
        (["--env", "nosuch.module:Foo-v0"], "cannot import module 'nosuch.module'"),
        (["--env", FAKE_ID, "--agent", "gredy"], 'did you mean "greedy"'),
        (["--env", FAKE_ID, "--agent", "missing.zip"], "model file 'missing.zip' does not exist"),
        (["--env", FAKE_ID, "--env-kwargs", "nope:1"], "unexpected keyword argument 'nope'"),
        (["--env", FAKE_ID, "--env-kwargs", "nope"], "expected key:value"),
        (["--env", FAKE_ID, "--episodes", "0"], "expected a positive integer"),
        (["--env", FAKE_ID, "--agent", "search", "--agent-kwargs", "max_nodez:3"], "max_nodez"),
    ],
)
def test_rollout_cli_bad_input_exits_2_with_one_stderr_line(capsys, args, message):
    try:
        code = main(["rollout", *args])
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("amp-gym: error: ")
    assert message in lines[0]


def test_rollout_cli_in_a_subprocess_keeps_stdout_json():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "amp_gym",
            "rollout",
            "--env",
            FAKE_ID,
            "--agent",
            "random",
            "--episodes",
            "2",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        cwd=REPO_ROOT,
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["n_episodes"] == 2 and not math.isnan(data["mean_return"])
    assert out.stderr == ""


# ------------------------------------------------------------------ initial conditions


def test_the_initial_condition_fingerprint_tells_resets_apart_and_repeats_for_a_seed(fake):
    from agents.rollout import fingerprint, initial_condition

    prints = []
    for seed in range(20):
        obs, _ = fake.reset(seed=seed)
        prints.append(fingerprint(initial_condition(fake, obs)))
    assert len(set(prints)) == 20
    obs, _ = fake.reset(seed=7)
    assert fingerprint(initial_condition(fake, obs)) == prints[7]
    assert len(prints[0]) == 16 and int(prints[0], 16) >= 0


def test_the_initial_condition_rounds_and_prefers_the_envs_own(fake):
    import numpy as np

    from agents.rollout import IC_DECIMALS, fingerprint, initial_condition

    obs = np.array([0.5, -0.25], dtype=np.float32)
    nudged = obs + np.float32(10 ** -(IC_DECIMALS + 2))
    assert fingerprint(initial_condition(fake, obs)) == fingerprint(initial_condition(fake, nudged))
    moved = obs + np.float32(10 ** -(IC_DECIMALS - 1))
    assert fingerprint(initial_condition(fake, obs)) != fingerprint(initial_condition(fake, moved))
    assert initial_condition(fake, np.array([-0.0]))["obs"] == [0.0]
    fake.unwrapped.initial_condition = lambda: {"goal": (0.123456, 1), "shape": "box"}
    assert initial_condition(fake, obs) == {"goal": [0.1235, 1], "shape": "box"}
    with pytest.raises(ValueError, match="pass its reset obs"):
        del fake.unwrapped.initial_condition
        initial_condition(fake)


def test_rollout_episodes_record_their_initial_conditions():
    report = run_rollouts(FAKE_ID, "greedy", n_episodes=4, seed=3)
    assert report.n_distinct_initial_conditions == 4
    again = run_rollouts(FAKE_ID, "random", n_episodes=2, seed=3)
    assert [e.initial_condition for e in again.episodes] == [
        e.initial_condition for e in report.episodes[:2]
    ]
    d = report.to_dict()
    assert d["n_distinct_initial_conditions"] == 4
    assert RolloutReport.from_dict(d).episodes[1].initial_condition == d["episodes"][1][
        "initial_condition"
    ]
    assert d["provenance"]["versions"]["numpy"] and d["wall_s"] > 0
    old = {k: v for k, v in d.items() if k not in ("agent_kwargs", "wall_s", "provenance")}
    assert RolloutReport.from_dict(old).provenance == {}  # JSON older than those fields


@pytest.mark.sim
def test_a_real_envs_initial_condition_is_its_layout_pose_and_goal():
    from agents.rollout import fingerprint, initial_condition
    from tests.agents.conftest import make_real

    env = make_real("amp_gym/PushBox-v1")
    try:
        env.reset(seed=0)
        ic = initial_condition(env)
        assert set(ic) == {"layout", "object_pose", "goal"}
        assert ic["layout"]["object"]["mass"] > 0 and len(ic["object_pose"]) == 2
        first = fingerprint(ic)
        env.reset(seed=1)
        assert fingerprint(initial_condition(env)) != first  # another goal at least
        env.reset(seed=0)
        assert fingerprint(initial_condition(env)) == first
    finally:
        env.close()


def test_write_evaluation_writes_the_table_and_the_json(tmp_path):
    from agents.rollout import RolloutReport, write_evaluation

    report = run_rollouts(FAKE_ID, "greedy", n_episodes=3, seed=7)
    summary = {"env": FAKE_ID, "timesteps": 64}
    write_evaluation(tmp_path, report, summary, "`agent`", "Trained 64 env steps")
    md = (tmp_path / "eval.md").read_text()
    assert md.startswith(f"# Evaluation of `agent` on `{FAKE_ID}`")
    assert "Trained 64 env steps; evaluated on 3 held-out seeds (7–9)." in md
    assert report.to_markdown() in md
    stored = json.loads((tmp_path / "eval.json").read_text())
    assert stored["summary"] == summary
    assert RolloutReport.from_dict(stored["report"]).to_dict() == report.to_dict()
