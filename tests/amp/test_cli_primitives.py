"""``amp-gym primitives``: JSON on stdout, one stderr line and exit 2 on bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from amp_gym.cli import main
from tests.amp.helpers import box_dict

KEYS = {"n_modes", "n_feasible", "feasible", "lp_solves", "timing_ms"}
BRUTE = ["--cs-method", "brute", "--ss-method", "brute"]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "amp_gym", *args], capture_output=True, text=True)


@pytest.fixture()
def press_pull_file(tmp_path):
    path = tmp_path / "press.json"
    hand = {"point": [0, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8}
    path.write_text(json.dumps(box_dict(hands=[hand])))
    return path


def test_primitives_json_is_clean_stdout_in_a_subprocess(press_pull_file):
    out = run_cli("primitives", str(press_pull_file), *BRUTE)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)  # no solver banner or other noise on stdout
    assert set(data) == KEYS
    assert data["n_modes"] == 196
    assert data["n_feasible"] == len(data["feasible"]) > 0
    assert "0000|+0+0+0+0" in data["feasible"] and data["feasible"] == sorted(data["feasible"])
    assert all(isinstance(v, float) for v in data["timing_ms"].values())
    assert 0 < data["lp_solves"] < data["n_modes"]


def test_full_and_no_cache_give_the_same_primitives(press_pull_file, capsys):
    answers = []
    for extra in (
        [],
        ["--algorithm", "full"],
        ["--no-cache"],
        ["--algorithm", "full", "--no-cache"],
    ):
        assert main(["primitives", str(press_pull_file), *BRUTE, *extra]) == 0
        answers.append(json.loads(capsys.readouterr().out))
    assert all(a["feasible"] == answers[0]["feasible"] for a in answers)
    assert answers[1]["lp_solves"] == answers[1]["n_modes"] == 196


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "not valid JSON"),
        (
            '{"dim": 3, "contacts": [], "hand_contacts": [{"point": [0,0,0], "normal": [0,0,1], '
            '"max_normal_force": -1}]}',
            "hand_contacts[0].max_normal_force: expected a positive",
        ),
        (
            '{"dim": 3, "contacts": [{"point": [0,0,0], "nromal": [0,0,1]}]}',
            'did you mean "normal"',
        ),
        (
            '{"dim": 3, "contacts": [], "hand_contacts": [{"point": [0,0,0], "normal": [0,0,1], '
            '"torsional_friction": -0.01}]}',
            "hand_contacts[0].torsional_friction: expected a length >= 0 (m)",
        ),
    ],
)
def test_bad_scene_exits_2_with_one_stderr_line(tmp_path, capsys, content, message):
    path = tmp_path / "bad.json"
    path.write_text(content)
    assert main(["primitives", str(path), *BRUTE]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("amp-gym: error: ") and message in lines[0]


def test_usage_errors_exit_2(press_pull_file):
    out = run_cli("primitives", str(press_pull_file), "--algorithm", "nope")
    assert out.returncode == 2 and "invalid choice" in out.stderr
    assert out.stderr.strip().count("\n") == 0
    out = run_cli("primitives", str(press_pull_file.parent / "missing.json"), *BRUTE)
    assert out.returncode == 2 and out.stderr.startswith("amp-gym: error: ") and out.stdout == ""


def test_a_soft_finger_pinch_lifts_what_a_point_finger_pinch_cannot(tmp_path, capsys):
    """The scene file's ``torsional_friction`` reaches Problem 7.1 through the CLI."""

    def lifting_feasible(gamma: float) -> bool:
        hands = [
            {"point": [0, s * 0.5, 0], "normal": [0, -s, 0], "mu": 0.8, "max_normal_force": 20.0}
            for s in (1, -1)
        ]
        for h in hands:
            h["torsional_friction"] = gamma
        data = box_dict(hands=hands)
        data["com"] = [0.02, 0.0, 0.0]  # off the pinch axis: x m g = 0.196 N·m
        path = tmp_path / f"pinch-{gamma}.json"
        path.write_text(json.dumps(data))
        assert main(["primitives", str(path), *BRUTE, "--algorithm", "full"]) == 0
        return "++++|" in json.loads(capsys.readouterr().out)["feasible"]

    assert not lifting_feasible(0.0)
    assert lifting_feasible(0.006)  # γ* = 0.196 / (2 · 20) = 0.0049 m
