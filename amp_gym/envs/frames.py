"""Rendering bookkeeping of an env: the episode's camera, recorded frames, the human window.

:class:`FrameRecorder` keeps the frames of ``render_mode="rgb_array"`` between two
:meth:`~amp_gym.envs.base.PrimitiveEnv.take_frames`: one at reset, one every
``render_substeps`` physics steps while a primitive executes, and the final state.
:func:`episode_camera` frames an episode's object and goal; :class:`HumanWindow` is the
``"human"`` mode's matplotlib window.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from amp_gym.types import FloatArray

__all__ = ["FrameRecorder", "HumanWindow", "episode_camera"]

# Render camera distance (m) = base + per_size x object size (the mean of its extents)
# + per_offset x the goal's offset from the object.
_CAMERA_BASE = 0.3
_CAMERA_PER_SIZE = 1.8
_CAMERA_PER_OFFSET = 1.2


def episode_camera(
    view: Mapping[str, Any], position: FloatArray, goal_position: FloatArray, size: float
) -> dict[str, Any]:
    """A camera that frames the object's start and its goal.

    Args:
        view: The task's camera (:meth:`Task.camera <amp_gym.envs.task.Task.camera>`): its
            ``yaw`` and ``pitch`` (degrees) are kept.
        position: The object's position, shape (3,), world (m).
        goal_position: The goal position, shape (3,), world (m).
        size: The object's size (m): the mean of its extents.

    Returns:
        Keyword arguments of :meth:`World.render <amp_gym.sim.World.render>`: ``distance``
        (m), ``yaw``, ``pitch`` (degrees), ``target`` (the midpoint, world, m).
    """
    position = np.asarray(position, dtype=np.float64)
    goal_position = np.asarray(goal_position, dtype=np.float64)
    separation = float(np.linalg.norm(goal_position - position))
    return {
        "distance": _CAMERA_BASE + _CAMERA_PER_SIZE * size + _CAMERA_PER_OFFSET * separation,
        "yaw": float(view["yaw"]),
        "pitch": float(view["pitch"]),
        "target": tuple(float(x) for x in (position + goal_position) / 2.0),
    }


class FrameRecorder:
    """The frames recorded since the last :meth:`clear`, and when the last one was taken.

    Args:
        render: Renders the current state: a frame (h, w, 3), uint8.
        every: Physics steps between frames recorded during a step (0: none).
    """

    def __init__(self, render: Callable[[], np.ndarray], every: int) -> None:
        self._render = render
        self.every = every
        self.frames: list[np.ndarray] = []
        self.time = 0.0  #: simulated time (s) of the last recorded frame

    def clear(self) -> None:
        """Forget the frames not taken (a new reset or step)."""
        self.frames = []

    def record(self, now: float) -> None:
        """Record the current state as a frame, at simulated time ``now`` (s)."""
        self.frames.append(self._render())
        self.time = now

    def hook(self, clock: Callable[[], float], timestep: float) -> Callable[[], None] | None:
        """The executor's ``on_substep`` for one step: a frame every ``every`` physics steps.

        Args:
            clock: The simulated time now (s).
            timestep: One physics step (s).

        Returns:
            A callable recording a frame once ``every`` steps have passed since the last
            one, or None when :attr:`every` is 0.
        """
        if self.every == 0:
            return None
        interval = (self.every - 0.5) * timestep
        self.time = clock()

        def record() -> None:
            now = clock()
            if now - self.time >= interval:
                self.record(now)

        return record

    def record_final(self, now: float) -> None:
        """After a step: the final state as the last frame, unless the last one is it."""
        if self.frames and self.time == now:
            return  # the last recorded frame is the final state already
        self.record(now)

    def take(self) -> list[np.ndarray]:
        """The recorded frames, in time order, then forgotten."""
        frames, self.frames = self.frames, []
        return frames


class HumanWindow:
    """The matplotlib window of ``render_mode="human"`` (not used in tests).

    Args:
        title: Window title.
        fps: Frames per second it pauses for.
    """

    def __init__(self, title: str, fps: float) -> None:
        self.title = title
        self.fps = fps
        self._figure: Any = None
        self._image: Any = None

    def show(self, frame: np.ndarray) -> None:
        """Draw a frame (the window opens on the first)."""
        import matplotlib.pyplot as plt

        if self._figure is None:
            self._figure = plt.figure(self.title)
            self._image = plt.imshow(frame)
            plt.axis("off")
        else:
            self._image.set_data(frame)
        plt.pause(1.0 / self.fps)

    def close(self) -> None:
        """Close the window, if open. Idempotent."""
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
