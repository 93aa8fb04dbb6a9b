"""Library-shaped fakes for slot-filling tests (dm_control-style mocks, no AMP run)."""

from __future__ import annotations

import numpy as np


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
