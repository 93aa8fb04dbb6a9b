"""scripts/compare_checkouts.py: trajectory comparison between two checkouts of amp_gym."""

from __future__ import annotations

import copy
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "scripts" / "compare_checkouts.py"


def _module():
    spec = importlib.util.spec_from_file_location("compare_checkouts", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _record() -> dict:
    step = {
        "a": 3,
        "obs": [0.1, 0.2],
        "r": -0.5,
        "term": False,
        "trunc": False,
        "pos": [0.0, 0.01, 0.05],
        "q": [0.0, 0.0, 0.0, 1.0],
        "t": 0.25,
        "info": {"primitive": "0000|++--", "plan_knots": 5, "is_success": False},
        "timing": {"shooting": 3.0, "physics": 9.0, "total": 20.0},
    }
    return {
        "amp_gym": "x",
        "runs": [{"task": "PushBox", "seed": 0, "steps": [step, copy.deepcopy(step)]}],
    }


def test_compare_accepts_round_off_and_ignores_timing_but_reports_every_real_difference():
    cmp = _module().compare
    old = _record()
    new = copy.deepcopy(old)
    assert cmp(new, old) == ([], 0.0)
    new["runs"][0]["steps"][1]["pos"][2] += 1e-12  # round-off
    new["runs"][0]["steps"][0]["timing"]["physics"] = 1.0  # timings may differ
    problems, worst = cmp(new, old)
    assert problems == [] and worst == pytest.approx(1e-12, rel=1e-3)
    new["runs"][0]["steps"][1]["pos"][2] += 1e-6  # a real difference
    new["runs"][0]["steps"][0]["a"] = 4
    new["runs"][0]["steps"][0]["info"]["plan_knots"] = 4
    new["runs"][0]["steps"][1]["term"] = True
    problems, _ = cmp(new, old)
    assert sorted(p.split(":")[0] for p in problems) == [
        "PushBox/0[0].a",
        "PushBox/0[0].info.plan_knots",
        "PushBox/0[1].pos[2]",
        "PushBox/0[1].term",
    ]
    shorter = copy.deepcopy(old)
    shorter["runs"][0]["steps"].pop()
    assert cmp(shorter, old)[0] == ["PushBox/0: 1 vs 2 entries"]


def test_stage_medians_are_per_task_medians():
    module = _module()
    rec = _record()
    rec["runs"][0]["steps"][1] = {**rec["runs"][0]["steps"][1], "timing": {"shooting": 5.0}}
    medians = module.stage_medians(rec, "PushBox")
    assert set(medians) == set(module.STAGES)
    assert {k: medians[k] for k in ("shooting", "physics", "total")} == {
        "shooting": 4.0,
        "physics": 4.5,
        "total": 10.0,
    }
    assert medians["amp"] == 0.0  # a stage the record lacks
    assert module.stage_medians(rec, "PivotBlock") == dict.fromkeys(module.STAGES, 0.0)


@pytest.mark.parametrize(
    "args, field",
    [
        (["--baseline", "/nonexistent"], "--baseline"),
        (["--baseline", str(REPO), "--tasks", "PushBlock"], "--tasks"),
        (["--baseline", str(REPO), "--seeds", "a"], "--seeds"),
        (["--baseline", str(REPO), "--steps", "0"], "--steps"),
    ],
)
def test_bad_arguments_exit_2_with_one_line_naming_the_field(args, field):
    done = subprocess.run(
        [sys.executable, str(SCRIPT), *args], capture_output=True, text=True, cwd=REPO
    )
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and done.stderr.startswith(field)


@pytest.mark.sim
@pytest.mark.slow
def test_a_checkout_agrees_with_itself_on_a_short_episode():
    done = subprocess.run(
        [
            sys.executable,
            str(SCRIPT),
            "--baseline",
            str(REPO),
            "--tasks",
            "PushBox",
            "--seeds",
            "3",
            "--steps",
            "2",
            "--cpu",
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 differences" in done.stdout and "| PushBox | physics |" in done.stdout
