"""Module boundaries: the math never imports the simulator, Gymnasium or torch."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import amp_gym

PACKAGE = Path(__file__).resolve().parents[1] / "amp_gym"


@pytest.mark.parametrize(
    "modules",
    [
        # gymnasium itself may load: amp_gym/__init__ registers the env ids (STYLE.md §3)
        "amp_gym, amp_gym.contact, amp_gym.modes, amp_gym.amp, amp_gym.scene",
        # the agents and the experiment tooling load torch / SB3 / pybullet only when used
        "agents, agents.rollout, agents.training, agents.experiments, agents.harness",
    ],
)
def test_imports_leave_simulator_and_rl_out_of_sys_modules(modules):
    code = (
        f"import sys, {modules}\n"
        "bad = [m for m in ('pybullet', 'torch', 'stable_baselines3', 'sb3_contrib') "
        "if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"{modules} imported {out.stdout.strip()}"


def test_math_sources_do_not_name_the_simulator():
    for pkg in ("contact", "modes", "amp"):
        for path in (PACKAGE / pkg).glob("*.py"):
            text = path.read_text()
            assert not re.search(r"^\s*(import|from)\s+(pybullet|gymnasium|torch)", text, re.M), (
                path
            )


def test_env_ids_are_registered_on_import_without_loading_pybullet():
    code = (
        "import sys, gymnasium as gym, amp_gym\n"
        "ids = sorted(i for i in gym.registry if i.startswith('amp_gym/'))\n"
        "print(','.join(ids), 'pybullet' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    ids, loaded = out.stdout.split()
    baselines = set(amp_gym.BASELINE_IDS)  # two per task: tests/envs/test_baselines.py
    assert baselines <= set(ids.split(","))
    assert [i for i in ids.split(",") if i not in baselines] == [
        "amp_gym/BookFromShelf-v1",
        "amp_gym/FlipBlock-v1",
        "amp_gym/PegOutOfHole-v1",
        "amp_gym/PickUpBook-v1",
        "amp_gym/PivotBlock-v1",
        "amp_gym/PushBox-v1",
        "amp_gym/RetrieveBottle-v1",
    ]
    assert loaded == "False"


def test_only_the_command_line_reaches_up_into_agents():
    # The arrows run agents -> amp_gym: amp_gym imports the agents package nowhere, except
    # the CLI's rollout subcommand, lazily (inside the function that runs it).
    for path in PACKAGE.rglob("*.py"):
        for line in path.read_text().splitlines():
            if re.match(r"\s*(import|from)\s+agents\b", line):
                assert path.name == "cli.py" and line.startswith("    "), (path, line)
