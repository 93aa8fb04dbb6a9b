"""The scene and slot stages give, bit for bit, what they gave before their fast paths.

The fixture was recorded by :mod:`tests.envs.stage_states` at commit 9f5e831 (scenes through
``scene_from_dict``, one placement at a time); the same perturbed states now must give the
same scenes (points, normals, tangents, mu, order), free placements, hand contacts, masks
and slot contents.
"""

from __future__ import annotations

import json

import pytest

from tests.envs.stage_states import FIXTURE, TASKS, stage_outputs


@pytest.mark.parametrize("task", TASKS)
def test_stage_outputs_equal_those_of_9f5e831(task):
    expected = json.loads(FIXTURE.read_text())[task]
    got = json.loads(json.dumps(stage_outputs(task)))  # the fixture's own encoding
    assert len(got) == len(expected)
    for i, (row, want) in enumerate(zip(got, expected, strict=True)):
        for key in want:
            assert row[key] == want[key], f"{task} state {i}: {key}"
