"""Sets of small integers as Python ``int`` bit masks (bit i set = item i in the set).

The lattices (face incidences, sign positions) and the certificate bank of the LP solver
test set inclusion millions of times; on a Python ``int`` that is one ``&``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["bits", "bits_rows", "unbits"]


def bits(mask: np.ndarray) -> int:
    """Bit set of a boolean vector, shape (n,) (bit i = ``mask[i]``)."""
    return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")


def bits_rows(rows: np.ndarray) -> list[int]:
    """One bit set per row of a boolean matrix, shape (k, w) (bit j = column j)."""
    packed = np.packbits(np.asarray(rows, dtype=bool), axis=1, bitorder="little")
    return [int.from_bytes(row.tobytes(), "little") for row in packed]


def unbits(sets: list[int], n: int) -> np.ndarray:
    """Boolean matrix, shape (len(sets), n), of bit sets over n items."""
    n_bytes = max((n + 7) // 8, 1)
    raw = b"".join(s.to_bytes(n_bytes, "little") for s in sets)
    flat = np.frombuffer(raw, dtype=np.uint8).reshape(len(sets), n_bytes)
    return np.unpackbits(flat, axis=1, count=n, bitorder="little").astype(bool)
