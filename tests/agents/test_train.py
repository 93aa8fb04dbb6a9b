"""``train.py`` end to end in a subprocess (tiny budgets; the fake env, and PushBox)."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys

import pytest

from amp_gym.errors import InvalidOption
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
    out = tmp_path / "run"
    proc = run_train("--env", "amp_gym/NoSuchTask-v0", "--timesteps", "64", "-f", str(out))
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "train.py: error: --env: Environment `NoSuchTask` doesn't exist in namespace amp_gym."
    ]
    assert not out.exists()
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


# --------------------------------------------------------------------------- in-process
# train.main in this process (the fake env; tiny budgets): validation, folders, progress.

TINY = [
    "--env", FAKE_ID, "--timesteps", "60", "--n-envs", "1", "--vec-env", "dummy",
    "--eval-freq", "0", "--final-episodes", "1", "--no-gif",
    "-params", "n_steps:32", "batch_size:16", "n_epochs:1",
]  # fmt: skip


def _train_main(*args: str) -> int:
    import train

    return train.main(list(args))


@pytest.fixture
def previous_run(tmp_path):
    """A folder holding a previous run's files (which no later run may delete)."""
    run = tmp_path / "previous"
    (run / "monitor").mkdir(parents=True)
    (run / "monitor" / "0.monitor.csv").write_text("old episodes\n")
    (run / "model.zip").write_text("old model")
    return run


def _unchanged(run) -> bool:
    return (run / "monitor" / "0.monitor.csv").read_text() == "old episodes\n" and (
        run / "model.zip"
    ).read_text() == "old model"


@pytest.mark.parametrize(
    ("bad", "fragment"),
    [
        (["--env", "amp_gym/Nope-v1"], "--env: Environment `Nope` doesn't exist"),
        (["--env", "CartPole-v1"], "--env 'CartPole-v1': not an amp_gym env"),
        (["--env-kwargs", "object_mas:2.0"], "object_mas"),
        (["-params", "n_stepz:64"], "-params: MaskablePPO.__init__() got an unexpected keyword"),
        (["--timesteps", "0"], "--timesteps: expected an integer >= 1"),
    ],
)
def test_bad_input_exits_2_before_touching_the_disk(tmp_path, capsys, previous_run, bad, fragment):
    new = tmp_path / "new"
    for folder, extra in ((new, []), (previous_run, ["--overwrite"])):
        assert _train_main(*TINY, "-f", str(folder), *extra, *bad) == 2
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("train.py: error: "), captured.err
        assert fragment in lines[0] and captured.out == ""
    assert not new.exists() and _unchanged(previous_run)


def test_a_folder_holding_a_run_is_refused_without_overwrite(capsys, previous_run):
    assert _train_main(*TINY, "-f", str(previous_run)) == 2
    err = capsys.readouterr().err
    assert "already holds files" in err and "--overwrite" in err and err.count("\n") == 1
    assert _unchanged(previous_run)


def test_default_folder_is_new_progress_is_logged_and_files_are_listed(
    tmp_path, monkeypatch, capsys
):
    import json

    monkeypatch.chdir(tmp_path)
    first = tmp_path / "runs" / "maskable_ppo_FakeReach-v1_s0"
    first.mkdir(parents=True)
    (first / "notes.txt").write_text("mine")
    assert _train_main(*TINY) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)  # stdout is the summary JSON only
    out = tmp_path / "runs" / "maskable_ppo_FakeReach-v1_s0-2"
    assert summary["out"] == "runs/maskable_ppo_FakeReach-v1_s0-2" and out.is_dir()
    assert (first / "notes.txt").read_text() == "mine" and sorted(first.iterdir()) == [
        first / "notes.txt"
    ]
    # 60 steps round up to two rollouts of 32: the total is the real one, never overshot.
    assert summary["timesteps"] == 64
    err = captured.err.splitlines()
    assert "train.py: maskable_ppo on " in err[0] and "64 env steps (60 rounded up" in err[0]
    progress = [ln for ln in err if ln.startswith("train: ")]
    assert progress and progress[-1].startswith("train: 64/64 env steps (100%), ")
    assert all("/64 env steps" in ln for ln in progress)
    assert any(ln.startswith("train.py: final evaluation, 1 held-out episodes") for ln in err)
    # The last lines list the files written, each of which exists.
    start = err.index("train.py: wrote runs/maskable_ppo_FakeReach-v1_s0-2/")
    listed = [ln.split()[0] for ln in err[start + 1 :]]
    assert listed == summary["files"]
    assert set(listed) == {
        "model.zip", "learning_curve.png", "eval.md", "eval.json", "config.json",
        "monitor/0.monitor.csv",
    }  # fmt: skip
    assert all((out / name).is_file() for name in listed)
    # --overwrite reuses the folder: the run's own files are replaced, others are kept.
    (out / "mine.txt").write_text("kept")
    assert _train_main(*TINY, "-f", str(out), "--overwrite", "--no-progress") == 0
    assert (out / "mine.txt").read_text() == "kept"
    assert "train: " not in capsys.readouterr().err  # --no-progress: no progress lines


@pytest.mark.parametrize(
    ("algo", "n_envs", "params", "timesteps", "expected"),
    [
        ("maskable_ppo", 2, {"n_steps": 16, "batch_size": 8, "n_epochs": 1}, 40, 64),
        ("ppo", 1, {"n_steps": 16, "batch_size": 8, "n_epochs": 1}, 32, 32),
        ("dqn", 2, {"train_freq": 3, "learning_starts": 0, "batch_size": 8}, 13, 18),
    ],
)
def test_real_total_is_what_learn_runs_and_the_bar_stops_there(
    algo, n_envs, params, timesteps, expected, capsys
):
    from stable_baselines3.common.env_util import make_vec_env

    from agents.rollout import make_env
    from agents.sb3 import algo_class
    from agents.training import _progress_callback, _real_total

    venv = make_vec_env(lambda: make_env(FAKE_ID), n_envs=n_envs, seed=0)
    try:
        model = algo_class(algo)("MlpPolicy", venv, seed=0, **params)
        total = _real_total(model, timesteps)
        assert total == expected
        model.learn(timesteps, callback=_progress_callback(total, "bar", tty=True))
        assert model.num_timesteps == total
    finally:
        venv.close()
    err = capsys.readouterr().err.replace("\r", "\n")
    assert f"{total}/{total}" in err and f"/{total + 1}" not in err


# --------------------------------------------------------------------------- TrainConfig


def test_the_cli_defaults_are_train_configs_and_every_flag_is_a_field():
    import train
    from agents.training import TrainConfig

    assert train.config_from_args(train.build_parser().parse_args([])) == TrainConfig()
    args = train.build_parser().parse_args(
        ["--algo", "dqn", "-n", "99", "--env-kwargs", "mass:2.5", "-params", "gamma:0.9"]
    )
    config = train.config_from_args(args)
    assert (config.algo, config.timesteps) == ("dqn", 99)
    assert config.env_kwargs == {"mass": 2.5} and config.hyperparams == {"gamma": 0.9}
    assert set(vars(args)) == {f.name for f in dataclasses.fields(TrainConfig)}
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.seed = 1  # type: ignore[misc]


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("timesteps", 0, "--timesteps: expected an integer >= 1, got 0"),
        ("n_envs", 0, "--n-envs: expected an integer >= 1, got 0"),
        ("n_eval_envs", -1, "--n-eval-envs: expected an integer >= 1, got -1"),
        ("eval_episodes", 0, "--eval-episodes: expected an integer >= 1, got 0"),
        ("final_episodes", -1, "--final-episodes: expected an integer >= 0, got -1"),
        ("vec_env", "fork", "--vec-env: expected one of dummy, subproc, got 'fork'"),
        ("backend", "jax", "--backend: expected one of sb3, rllib, got 'jax'"),
    ],
)
def test_a_train_config_refuses_bad_values_naming_the_flag(field, value, message):
    from agents.training import TrainConfig, check_at_least

    with pytest.raises(InvalidOption, match=f"^{re.escape(message)}$"):
        TrainConfig(**{field: value})
    TrainConfig(final_episodes=0, eval_freq=0)  # the minimums themselves are fine
    check_at_least(("--x", 3, 3))
    with pytest.raises(InvalidOption, match="^--y: expected an integer >= 1, got 0$"):
        check_at_least(("--x", 5, 1), ("--y", 0, 1), ("--z", -9, 0))


def test_train_as_a_function_is_the_command_line_run(tmp_path, capsys):
    """train(TrainConfig) and train.py with the same flags: the same model and evaluation."""
    import torch
    from stable_baselines3.common.save_util import load_from_zip_file

    from agents.training import TrainConfig, TrainResult, train

    assert _train_main(*TINY, "--no-progress", "-f", str(tmp_path / "cli")) == 0
    printed = json.loads(capsys.readouterr().out)
    config = TrainConfig(env=FAKE_ID, timesteps=60, n_envs=1, vec_env="dummy", eval_freq=0,
                         final_episodes=1, no_gif=True, no_progress=True, out=str(tmp_path / "fn"),
                         hyperparams={"n_steps": 32, "batch_size": 16, "n_epochs": 1})  # fmt: skip
    result = train(config, command="python train.py (test)")
    assert isinstance(result, TrainResult) and capsys.readouterr().out == ""
    written = json.loads((tmp_path / "fn" / "config.json").read_text())
    assert written == json.loads(json.dumps(result.config)) and written["summary"] == result.summary
    assert written["command"] == "python train.py (test)"
    cli_args = json.loads((tmp_path / "cli" / "config.json").read_text())["args"]
    assert written["args"] == {**cli_args, "out": str(tmp_path / "fn")}  # the same fields
    for key in ("timesteps", "success_rate", "success_ci95", "mean_return", "mean_steps"):
        assert result.summary[key] == printed[key], key
    params = [load_from_zip_file(tmp_path / d / "model.zip")[1] for d in ("cli", "fn")]
    assert all(torch.equal(params[0]["policy"][k], v) for k, v in params[1]["policy"].items())
    report = json.loads((tmp_path / "fn" / "eval.json").read_text())["report"]
    assert result.summary["mean_steps"] == report["mean_steps"]
    assert result.summary["success_ci95"] == report["success_ci95"]
