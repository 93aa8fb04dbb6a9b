"""Fixtures shared by the whole test suite: the reference cases of ``tests/data/cases``.

The cases are copies of the project's public convention cases (see that folder's README);
they live in the repository so that no test reads outside it and none is skipped.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CASES = REPO / "tests" / "data" / "cases"


def case_names() -> list[str]:
    """Names of the reference scenes (``CASES/<name>.json``); never empty."""
    names = sorted(p.stem for p in CASES.glob("*.json"))
    if not names:
        raise FileNotFoundError(f"no reference cases in {CASES}")
    return names


def load_expected(name: str) -> dict:
    """The independently computed mode sets of a reference scene."""
    return json.loads((CASES / "expected" / f"{name}.modes.json").read_text())


@pytest.fixture(params=case_names())
def reference_case(request):
    """(scene, expected) for each reference scene."""
    from amp_gym.scene import load_scene

    name = request.param
    return load_scene(CASES / f"{name}.json"), load_expected(name)
