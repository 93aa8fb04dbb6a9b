"""The scene and slot stages give what they gave before their fast paths.

The fixture was recorded by :mod:`tests.envs.stage_states` at commit 9f5e831 (scenes through
``scene_from_dict``, one placement at a time); the same perturbed states now must give the
same scenes (points, normals, tangents, mu, order), free placements, hand contacts, masks
and slot contents. Strings, integers and booleans (modes, placements, masks, order) must be
equal; floats equal to within a few rounding errors (relative 1e-9, absolute 1e-12): the
fixture was recorded on a CPU whose BLAS kernels (OpenBLAS picks them by CPU) round a dot
product differently from others, by an ulp, and physics amplifies no ulp in one step.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from tests.envs.stage_states import FIXTURE, TASKS, stage_outputs


@pytest.mark.parametrize("task", TASKS)
def test_stage_outputs_equal_those_of_9f5e831(task):
    expected = json.loads(FIXTURE.read_text())[task]
    got = json.loads(json.dumps(stage_outputs(task)))  # the fixture's own encoding
    assert len(got) == len(expected)
    for i, (row, want) in enumerate(zip(got, expected, strict=True)):
        for key in want:
            assert _same(row[key], want[key]), f"{task} state {i}: {key}: {row[key]} != {want[key]}"


def _same(got: Any, want: Any) -> bool:
    """Equal, floats to within rounding; the structure and every non-float exactly."""
    if isinstance(want, float) or isinstance(got, float):
        return (
            type(got) is type(want)
            and math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-12)
        )
    if isinstance(want, list):
        return (
            isinstance(got, list)
            and len(got) == len(want)
            and all(_same(a, b) for a, b in zip(got, want, strict=True))
        )
    if isinstance(want, dict):
        return isinstance(got, dict) and got.keys() == want.keys() and all(
            _same(got[k], want[k]) for k in want
        )
    return type(got) is type(want) and got == want


def test_same_is_exact_but_for_float_rounding():
    assert _same([["face+z", 1, 0.1 + 0.2]], [["face+z", 1, 0.3]])
    assert not _same([["face+z", 1, 0.3001]], [["face+z", 1, 0.3]])
    assert not _same(["face-z"], ["face+z"]) and not _same([1], [1.0]) and not _same([1], [1, 2])
    assert not _same({"a": True}, {"a": 1}) and _same({"a": [2e-13]}, {"a": [0.0]})
