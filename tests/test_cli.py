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
