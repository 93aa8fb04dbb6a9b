"""Frame bookkeeping and the episode camera, without a renderer."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.envs.frames import FrameRecorder, episode_camera

DT = 1.0 / 240.0


class Clock:
    def __init__(self):
        self.n = 0

    def __call__(self):
        return self.n * DT


def _recorder(every):
    count = iter(range(1000))
    return FrameRecorder(lambda: np.full((2, 3, 3), next(count), dtype=np.uint8), every)


@pytest.mark.parametrize(
    ("every", "steps", "during", "total"),
    [(5, 12, 2, 3), (1, 4, 4, 4), (10, 9, 0, 1)],  # total: and the final state, if new
)
def test_the_hook_records_a_frame_each_time_every_physics_steps_have_passed(
    every, steps, during, total
):
    recorder, clock = _recorder(every), Clock()
    hook = recorder.hook(clock, DT)
    assert hook is not None
    for _ in range(steps):
        clock.n += 1
        hook()
    assert len(recorder.frames) == during
    recorder.record_final(clock())
    assert len(recorder.frames) == total


def test_no_hook_without_substeps_and_the_final_frame_is_not_repeated():
    recorder = _recorder(0)
    assert recorder.hook(Clock(), DT) is None
    recorder.record(0.5)
    recorder.record_final(0.5)  # the last frame is the final state already
    assert len(recorder.frames) == 1
    recorder.record_final(0.6)
    frames = recorder.take()
    assert [int(f[0, 0, 0]) for f in frames] == [0, 1] and recorder.take() == []
    recorder.record(0.7)
    recorder.clear()
    assert recorder.frames == []


def test_the_episode_camera_frames_the_object_and_its_goal():
    view = {"distance": 9.0, "yaw": 30, "pitch": -55, "target": (9, 9, 9)}
    near = episode_camera(view, np.zeros(3), np.zeros(3), 0.1)
    far = episode_camera(view, np.zeros(3), np.array([0.2, 0.0, 0.0]), 0.1)
    assert near["yaw"] == 30.0 and near["pitch"] == -55.0 and near["target"] == (0.0, 0.0, 0.0)
    assert far["target"] == (0.1, 0.0, 0.0)
    assert far["distance"] - near["distance"] == pytest.approx(1.2 * 0.2)
    assert episode_camera(view, np.zeros(3), np.zeros(3), 0.2)["distance"] > near["distance"]
