"""Fixtures shared by the whole test suite: the reference cases of ../shared/cases."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_CASES = REPO.parent / "shared" / "cases"


def shared_case_names() -> list[str]:
    """Names of the reference scenes (empty when ../shared is not beside the repo)."""
    return sorted(p.stem for p in SHARED_CASES.glob("*.json"))


def load_expected(name: str) -> dict:
    """The independently computed mode sets of a reference scene."""
    return json.loads((SHARED_CASES / "expected" / f"{name}.modes.json").read_text())


@pytest.fixture(
    params=shared_case_names() or [pytest.param(None, marks=pytest.mark.skip("no ../shared/cases"))]
)
def shared_case(request):
    """(scene, expected) for each reference scene."""
    from amp_gym.scene import load_scene

    name = request.param
    return load_scene(SHARED_CASES / f"{name}.json"), load_expected(name)
