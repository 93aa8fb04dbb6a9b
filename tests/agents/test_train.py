"""``train.py`` end to end in a subprocess (tiny budgets; the fake env, and PushBox)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.agents.conftest import FAKE_ID, REAL_IDS, REPO_ROOT

pytestmark = pytest.mark.rl

_OUTPUTS = (
    "model.zip",
    "best_model.zip",
    "evaluations.npz",
    "learning_curve.png",
    "eval.md",
    "eval.json",
    "rollout.gif",
    "config.json",
)


def run_train(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "train.py", "--no-progress", *args],
        capture_output=True,
        text=True,
        cwd=REPO_ROOT,
        timeout=timeout,
    )


def check_outputs(out, timesteps):
    for name in _OUTPUTS:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    config = json.loads((out / "config.json").read_text())
    assert config["summary"]["timesteps"] >= timesteps
    report = json.loads((out / "eval.json").read_text())["report"]
    assert 0.0 <= report["success_rate"] <= 1.0
    assert "| success rate |" in (out / "eval.md").read_text()
    return config


@pytest.mark.parametrize(
    ("algo", "n_envs"),
    [
        ("maskable_ppo", 2),
        pytest.param("ppo", 1, marks=pytest.mark.slow),
        pytest.param("dqn", 1, marks=pytest.mark.slow),
    ],
)
def test_train_py_runs_end_to_end_on_the_fake_env(tmp_path, algo, n_envs):
    out = tmp_path / algo
    params = ["batch_size:32", "n_steps:64" if algo != "dqn" else "learning_starts:64"]
    proc = run_train(
        "--algo",
        algo,
        "--env",
        FAKE_ID,
        "--timesteps",
        "256",
        "--n-envs",
        str(n_envs),
        "--eval-freq",
        "128",
        "--eval-episodes",
        "2",
        "--final-episodes",
        "3",
        "-f",
        str(out),
        "-params",
        *params,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout)
    assert summary["out"] == str(out)
    config = check_outputs(out, 256)
    assert config["args"]["algo"] == algo and config["hyperparams"]["batch_size"] == 32


def test_train_py_bad_input_exits_2(tmp_path):
    proc = run_train("--env", "amp_gym/NoSuchTask-v0", "--timesteps", "64", "-f", str(tmp_path))
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1].startswith("train.py: error: env: ")
    proc = run_train("--algo", "a2c", "-f", str(tmp_path))
    assert proc.returncode == 2 and "invalid choice: 'a2c'" in proc.stderr


@pytest.mark.sim
def test_train_py_runs_end_to_end_on_push_box(tmp_path):
    out = tmp_path / "pushbox"
    proc = run_train(
        "--env",
        REAL_IDS[0],
        "--timesteps",
        "256",
        "--n-envs",
        "2",
        "--eval-freq",
        "256",
        "--eval-episodes",
        "1",
        "--final-episodes",
        "1",
        "-f",
        str(out),
        "-params",
        "n_steps:64",
        "batch_size:32",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    check_outputs(out, 256)
