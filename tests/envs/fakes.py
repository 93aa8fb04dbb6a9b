"""Fakes for env tests without PyBullet: libraries for slot filling, a world for the loop."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np

from amp_gym.scene import make_contacts, make_scene
from amp_gym.sim import Layout, candidate_placements
from amp_gym.sim.transforms import rotation_matrix


class FakePrimitive:
    """A primitive with a mode string, a certificate twist, shape (6,), and a subspace.

    ``subspace``: the velocity subspace basis (6, r), scaled, of a mode without strict
    rows (ranked by the projection onto it), or None (ranked by the certificate).
    """

    def __init__(self, mode, certificate, subspace=None):
        self.mode = mode
        self.cs_mode, self.ss_mode = mode.split("|")
        self.certificate = np.asarray(certificate, dtype=float)
        self.subspace = None if subspace is None else np.asarray(subspace, dtype=float)


class FakeScene:
    length_scale = 0.1


class FakeLibrary:
    """Sorted primitives and a scene, as :class:`~amp_gym.amp.PrimitiveLibrary` has."""

    def __init__(self, primitives):
        self.primitives = tuple(sorted(primitives, key=lambda p: p.mode))
        self.scene = FakeScene()

    def __len__(self):
        return len(self.primitives)


_G = 9.81  # m/s^2


class FakeCamera:
    """The part of :class:`amp_gym.sim.camera.Camera` the env uses: the goal marker."""

    def __init__(self) -> None:
        self.marker: np.ndarray | None = None

    def set_goal_marker(self, position: Any, quaternion: Any) -> None:
        self.marker = np.asarray(position)


class FakeWorld:
    """A box on a table: poses set and read, time counted, states kept; nothing simulated."""

    timestep = 1.0 / 240.0
    n_fingertips = 2

    def __init__(self, layout: Layout) -> None:
        self.n_loads = 0
        self.n_renders = 0
        self._camera = FakeCamera()
        self.closed = False
        self.load(layout)

    # -- the world's life
    def load(self, layout: Layout) -> None:
        self.layout = layout
        self.object_geometry = layout.object.geometry()
        self.position = np.zeros(3)
        self.quaternion = np.array([0.0, 0.0, 0.0, 1.0])
        self.time = 0.0
        self.states: dict[int, tuple[Any, ...]] = {}
        self.n_loads += 1

    @contextlib.contextmanager
    def reset_context(self) -> Iterator[FakeWorld]:
        yield self

    def step(self, n: int) -> None:
        self.time += n * self.timestep

    def close(self) -> None:
        self.closed = True

    def save_state(self) -> int:
        token = len(self.states) + 100
        self.states[token] = (self.position.copy(), self.quaternion.copy(), self.time)
        return token

    def restore_state(self, token: int) -> None:
        position, quaternion, self.time = self.states[token]
        self.position, self.quaternion = position.copy(), quaternion.copy()

    def remove_state(self, token: int) -> None:
        del self.states[token]

    # -- read-outs
    def set_object_pose(self, position: Any, quaternion: Any) -> None:
        self.position = np.array(position, dtype=np.float64)
        self.quaternion = np.array(quaternion, dtype=np.float64)

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.position.copy(), self.quaternion.copy()

    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(3), np.zeros(3)

    def candidate_placements(self) -> tuple[Any, ...]:
        return candidate_placements(self.layout.object)

    def free_placements(self, wanted: Any) -> tuple[Any, ...]:
        """Face centres above the table only: the bottom one touches it."""
        return tuple(p for p in wanted if p.kind == "face-centre" and p.face != "-z")

    def placement_hand_contacts(self, placement: Any) -> Any:
        n = placement.n_fingers
        return placement.hand_contacts([0.8] * n, [20.0] * n)

    def scene(self, hand_contacts: Any = None, **_: Any) -> Any:
        hx, hy, hz = np.asarray(self.object_geometry.extents) / 2.0
        corners = [(sx * hx, sy * hy, -hz) for sx in (1, -1) for sy in (1, -1)]
        contacts = make_contacts(np.array(corners), np.tile([0.0, 0.0, 1.0], (4, 1)), [0.4] * 4)
        gravity = rotation_matrix(self.quaternion).T @ np.array([0.0, 0.0, -_G])
        return make_scene(contacts, name="fake", mass=self.layout.object.mass, gravity=gravity)

    # -- rendering
    @property
    def camera(self) -> FakeCamera:
        return self._camera

    def render(self, width: int, height: int, **camera: Any) -> np.ndarray:
        self.n_renders += 1
        return np.full((height, width, 3), self.n_renders % 256, dtype=np.uint8)
