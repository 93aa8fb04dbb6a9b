"""Library-shaped fakes for slot-filling tests (dm_control-style mocks, no AMP run)."""

from __future__ import annotations

import numpy as np


class FakePrimitive:
    """A primitive with a mode string and a certificate twist, shape (6,)."""

    def __init__(self, mode, certificate):
        self.mode = mode
        self.cs_mode, self.ss_mode = mode.split("|")
        self.certificate = np.asarray(certificate, dtype=float)


class FakeScene:
    length_scale = 0.1


class FakeLibrary:
    """Sorted primitives and a scene, as :class:`~amp_gym.amp.PrimitiveLibrary` has."""

    def __init__(self, primitives):
        self.primitives = tuple(sorted(primitives, key=lambda p: p.mode))
        self.scene = FakeScene()

    def __len__(self):
        return len(self.primitives)
