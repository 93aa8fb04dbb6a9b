"""AMP on scenes the envs produce: the shared-set-up step equals the answers of main 9f5e831.

``tests/data/amp_env_steps.json`` (written by ``scripts/make_amp_env_steps.py``) holds env
scenes captured at random masked steps of the four v1 tasks (two each, the ones with the
most environment contacts), one hand-contact set per free placement, with what AMP
answered for each placement at main 9f5e831 (before the AMP step shared its per-scene
set-up across placements): the feasible modes, and the modes it decided by a solve, in
order (so the certificate bank and DAQP answered the same modes too)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from amp_gym.amp import SOLVER_CACHE, generate_libraries, generate_primitives
from amp_gym.modes import enumerate_modes
from amp_gym.scene import scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data" / "amp_env_steps.json"
CASES = json.loads(DATA.read_text())["cases"]


def _scenes(case):
    scene = scene_from_dict(case["scene"])
    hand_sets = []
    for hands in case["hand_sets"]:
        data = dict(case["scene"], hand_contacts=hands)
        hand_sets.append(scene_from_dict(data).hand_contacts)
    return scene, hand_sets


@pytest.mark.parametrize("case", CASES, ids=[f"{c['task']}-{c['step']}" for c in CASES])
def test_env_step_libraries_equal_those_of_the_code_before_the_shared_set_up(case):
    scene, hand_sets = _scenes(case)
    modes = enumerate_modes(scene)
    # the fixture's answers are for these modes: if the enumeration changed, regenerate it
    assert (len(modes.cs), modes.n_ss_total) == (case["n_cs"], case["n_modes"])
    SOLVER_CACHE.clear()
    libs = generate_libraries(scene, hand_sets, modes=modes, lp_backend="daqp")
    assert len(libs) == len(case["expected"])
    for lib, expected in zip(libs, case["expected"], strict=True):
        assert lib.feasible_modes() == expected["feasible"]
        assert list(lib.feasibility.solved) == expected["solved"]
    # HiGHS, the reference, flags the same modes (one placement per case: HiGHS is slower)
    SOLVER_CACHE.clear()
    i = max(range(len(libs)), key=lambda j: len(libs[j]))
    reference = generate_primitives(libs[i].scene, modes=modes, lp_backend="highs")
    assert reference.feasible_modes() == case["expected"][i]["feasible"]
