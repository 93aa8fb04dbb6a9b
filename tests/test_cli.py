"""The command line: JSON on stdout, one line on stderr and exit 2 on bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from amp_gym.cli import main
from tests.conftest import CASES


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "amp_gym", *args], capture_output=True, text=True)


def test_modes_json_is_clean_stdout_in_a_subprocess():
    out = run_cli(
        "modes",
        str(CASES / "single_contact_tilted.json"),
        "--cs-method",
        "brute",
        "--ss-method",
        "brute",
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)  # no solver banner or other noise on stdout
    assert data["n_cs"] == 2 and data["n_ss_total"] == 10
    assert set(data) == {"n_contacts", "n_cs", "n_ss_total", "cs_modes", "ss_modes", "timing_ms"}


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "not valid JSON"),
        (
            '{"dim": 3, "contacts": [{"point": [0,0,0], "normal": [0,0,0]}]}',
            "contacts[0].normal: expected a non-zero",
        ),
        ('{"dim": 3, "contacts": [], "mass": -1}', "mass: expected a positive number"),
    ],
)
def test_bad_scene_exits_2_with_one_stderr_line(tmp_path, capsys, content, message):
    path = tmp_path / "bad.json"
    path.write_text(content)
    assert main(["modes", str(path), "--cs-method", "brute", "--ss-method", "brute"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("amp-gym: error: ") and message in lines[0]


def test_usage_errors_exit_2_with_one_line():
    out = run_cli("modes", "x.json", "--cs-method", "nope")
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "invalid choice" in out.stderr
    out = run_cli("frobnicate")
    assert out.returncode == 2 and out.stderr.strip().count("\n") == 0


def _subcommands() -> list[str]:
    import argparse

    from amp_gym.cli import build_parser

    (sub,) = (a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sorted(sub.choices)


def test_subcommands_are_the_documented_ones():
    assert _subcommands() == ["bench", "bench-env", "modes", "primitives", "rollout"]


@pytest.mark.parametrize("command", [[], *([c] for c in _subcommands())])
def test_help_of_every_subcommand_prints_usage_and_exits_0(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([*command, "--help"])
    assert exit_.value.code == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("usage: amp-gym") and captured.err == ""
    assert "Traceback" not in captured.out


def test_help_in_a_subprocess():
    for args in (["--help"], ["-h"], ["rollout", "--help"]):
        out = run_cli(*args)
        assert out.returncode == 0 and out.stdout.startswith("usage: amp-gym"), out.stderr
    assert "95% CI" in run_cli("--help").stdout


def _assert_one_line_exit_2(code: int, capsys, *fragments: str) -> None:
    assert code == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("amp-gym: error: "), captured.err
    for fragment in fragments:
        assert fragment in lines[0]


@pytest.mark.parametrize(
    ("env_id", "fragment"),
    [
        ("amp_gym/Nope-v1", "doesn't exist"),
        ("amp_gym/PushBox-v0", "amp_gym/PushBox-v1"),
        ("CartPole-v1", "not an amp_gym env"),
        ("no_such_module_xyz:Foo-v0", "cannot import module 'no_such_module_xyz'"),
    ],
)
@pytest.mark.parametrize(
    "command", [["bench-env", "--steps", "1"], ["rollout", "--episodes", "1", "--quiet"]]
)
def test_bad_env_ids_exit_2_with_one_line(command, env_id, fragment, capsys):
    _assert_one_line_exit_2(main([*command, "--env", env_id]), capsys, "--env", fragment)


def test_check_env_id_accepts_every_registered_amp_gym_env():
    import gymnasium as gym

    import amp_gym
    from amp_gym.cli import check_env_id

    ids = [i for i in gym.registry if i.startswith("amp_gym/") and gym.spec(i).version == 1]
    assert len(ids) == 3 * len(amp_gym.ENV_IDS)  # each task's AMP env and its two baselines
    for env_id in ids:
        assert check_env_id(env_id) == env_id


@pytest.mark.parametrize("command", ["modes", "primitives"])
@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda p: p.write_bytes(b'{"dim": 3, \xff\xfe}'), "not a UTF-8 text file (byte 11: 0xff)"),
        (lambda p: p.mkdir(), "cannot read scene file"),
        (lambda p: None, "cannot read scene file"),
    ],
    ids=["binary", "directory", "missing"],
)
def test_unreadable_scene_files_exit_2_with_one_line(tmp_path, capsys, command, make, fragment):
    path = tmp_path / "scene.json"
    make(path)
    _assert_one_line_exit_2(main([command, str(path)]), capsys, str(path), fragment)


def test_did_you_mean_suggests_the_closest_name_in_one_style():
    from amp_gym.errors import did_you_mean

    assert did_you_mean("gredy", ["random", "greedy", "search"]) == '; did you mean "greedy"?'
    assert did_you_mean(3, [1, 2, 3]) == '; did you mean "3"?'
    assert did_you_mean("xyz", ["random", "greedy"]) == ""
    assert did_you_mean("a", []) == ""
