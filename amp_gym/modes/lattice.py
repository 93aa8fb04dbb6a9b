"""The contact-mode lattice: faces with sign vectors, ranks, interior points and covers.

One type serves the contacting–separating lattice (faces of the cone ``N v >= 0``) and the
sliding–sticking lattices (faces of ``Null(N_c) ∩ H(N_s, 0) ∩ A(T_c)`` inside the cs-face;
AMP §3.7). Elements are kept sorted by sign string, so output is deterministic. The rank of
an element is the dimension of its face in velocity space (its degrees of freedom); the
order is the sign-vector order of :func:`~amp_gym.modes.signs.sign_leq`, and ``up``/``down``
hold the covering relations (rank ± 1).
"""

from __future__ import annotations

import copy
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from functools import cached_property

import numpy as np

from amp_gym.modes.signs import sign_leq
from amp_gym.types import FloatArray, ModeString

__all__ = ["Lattice", "covers_from_signs"]

_CODE = {"0": 0, "+": 1, "-": 2}


class Lattice:
    """A graded poset of contact modes (a face lattice without its empty face).

    Args:
        signs: Sign vector of each element (all of one length).
        ranks: Dimension of each element's face, shape (n_modes,).
        interior_points: A twist realizing each element, shape (n_modes, d), scene frame,
            physical units (m/s, rad/s): the primitive's certificate.
        up: Covers of each element (indices of rank + 1 super-modes), in the input order;
            None to derive them from the sign vectors (:func:`covers_from_signs`).

    Raises:
        ValueError: Inconsistent lengths, duplicate sign vectors, or covers that do not
            go up one rank.
    """

    def __init__(
        self,
        signs: Sequence[ModeString],
        ranks: Sequence[int] | np.ndarray,
        interior_points: FloatArray,
        up: Sequence[Sequence[int]] | None = None,
    ) -> None:
        n = len(signs)
        ranks_arr = np.asarray(ranks, dtype=np.int64).reshape(-1)
        points = np.asarray(interior_points, dtype=np.float64)
        if ranks_arr.shape[0] != n or points.ndim != 2 or points.shape[0] != n:
            raise ValueError(
                f"Lattice: {n} signs, {ranks_arr.shape[0]} ranks and interior points of shape "
                f"{points.shape}; expected n_modes of each"
            )
        if len(set(signs)) != n:
            raise ValueError("Lattice: duplicate sign vectors")
        if up is None:
            up = covers_from_signs(signs, ranks_arr)
        order = sorted(range(n), key=signs.__getitem__)
        new_index = [0] * n
        for new, old in enumerate(order):
            new_index[old] = new
        self._signs: tuple[str, ...] = tuple([signs[i] for i in order])
        self._ranks = ranks_arr.take(order)  # take: a copy, without fancy indexing's set-up
        self._points = points.take(order, axis=0)
        self._points.setflags(write=False)
        self._ranks.setflags(write=False)
        rank = self._ranks.tolist()
        up_new: list[list[int]] = [[] for _ in range(n)]
        down_new: list[list[int]] = [[] for _ in range(n)]
        for old, targets in enumerate(up):
            if not targets:
                continue
            i = new_index[old]
            rank_above = rank[i] + 1
            above = up_new[i]
            for t in targets:
                j = new_index[t]
                if rank[j] != rank_above:
                    raise ValueError(
                        f"Lattice: cover {self._signs[i]!r} -> {self._signs[j]!r} goes from rank "
                        f"{rank[i]} to {rank[j]}"
                    )
                above.append(j)
                down_new[j].append(i)
        self._up = tuple([tuple(sorted(u)) for u in up_new])
        self._down = tuple([tuple(sorted(d)) for d in down_new])
        self._index = {s: i for i, s in enumerate(self._signs)}

    # ------------------------------------------------------------------ basic access
    def __len__(self) -> int:
        return len(self._signs)

    def __iter__(self) -> Iterator[ModeString]:
        return iter(self._signs)

    def __contains__(self, sign: object) -> bool:
        return sign in self._index

    def __repr__(self) -> str:
        return f"Lattice(n_modes={len(self)}, f_vector={self.f_vector()})"

    @property
    def signs(self) -> tuple[ModeString, ...]:
        """Sign vectors, sorted (index i is element i)."""
        return self._signs

    @property
    def ranks(self) -> np.ndarray:
        """Face dimension of each element, shape (n_modes,), read-only."""
        return self._ranks

    @property
    def interior_points(self) -> FloatArray:
        """Certificate twists, shape (n_modes, d), scene frame (m/s, rad/s), read-only."""
        return self._points

    @property
    def up(self) -> tuple[tuple[int, ...], ...]:
        """Covers: ``up[i]`` are the super-modes of element i one rank higher."""
        return self._up

    @property
    def down(self) -> tuple[tuple[int, ...], ...]:
        """Co-covers: ``down[i]`` are the sub-modes of element i one rank lower."""
        return self._down

    def index(self, sign: ModeString) -> int:
        """Index of the element with this sign vector.

        Raises:
            KeyError: No element has it.
        """
        try:
            return self._index[sign]
        except KeyError:
            raise KeyError(f"no mode {sign!r} in this lattice") from None

    def rank(self, i: int) -> int:
        """Face dimension of element i."""
        return int(self._ranks[i])

    def map_points(self, fn: Callable[[FloatArray], FloatArray]) -> Lattice:
        """A lattice of the same structure with ``fn`` applied to the interior points.

        Args:
            fn: Maps shape (n_modes, d) to shape (n_modes, d') (e.g. unit conversion).
        """
        points = np.asarray(fn(np.array(self._points)), dtype=np.float64)
        if points.ndim != 2 or points.shape[0] != len(self):
            raise ValueError(
                f"Lattice.map_points: fn returned shape {points.shape}, expected ({len(self)}, d')"
            )
        out = copy.copy(self)  # the structure (tuples, read-only ranks) is shared
        out._points = points
        out._points.setflags(write=False)
        return out

    # ------------------------------------------------------------------ structure
    def elements_of_rank(self, r: int) -> list[int]:
        """Indices of the elements of rank r."""
        return [i for i in range(len(self)) if self._ranks[i] == r]

    def minimal(self) -> list[int]:
        """Elements with no sub-mode (the paper's ``Atoms``, where AMP starts)."""
        return [i for i in range(len(self)) if not self._down[i]]

    def maximal(self) -> list[int]:
        """Elements with no super-mode (full-dimensional faces)."""
        return [i for i in range(len(self)) if not self._up[i]]

    def leq(self, i: int, j: int) -> bool:
        """Whether element i is a sub-mode of element j (sign-vector order)."""
        return sign_leq(self._signs[i], self._signs[j])

    def below(self, i: int) -> list[int]:
        """All sub-modes of element i (excluding i), by walking ``down``; sorted."""
        return self._closure(i, self._down)

    def above(self, i: int) -> list[int]:
        """All super-modes of element i (excluding i), by walking ``up``; sorted."""
        return self._closure(i, self._up)

    @cached_property
    def above_sets(self) -> tuple[int, ...]:
        """:meth:`above` of every element as a bit set (bit j = element j), built once.

        For walks that mark whole up-sets at a time (AMP's Prop. 7.2): one ``&`` per mark.
        """
        return self._closure_sets(self._up, descending=True)

    @cached_property
    def below_sets(self) -> tuple[int, ...]:
        """:meth:`below` of every element as a bit set (bit j = element j), built once."""
        return self._closure_sets(self._down, descending=False)

    def f_vector(self) -> dict[int, int]:
        """Number of elements of each rank, ``{rank: count}``."""
        values, counts = np.unique(self._ranks, return_counts=True)
        return {int(v): int(c) for v, c in zip(values, counts, strict=True)}

    def euler_characteristic(self) -> int:
        """``Σ_i (-1)^rank(i)`` over the elements."""
        return int(np.sum(np.where(self._ranks % 2 == 0, 1, -1)))

    def _closure_sets(
        self, links: tuple[tuple[int, ...], ...], descending: bool
    ) -> tuple[int, ...]:
        """Transitive closure of ``links`` as bit sets, one per element.

        ``links`` go one rank up (``descending``: filled from the top rank down) or one
        rank down (filled from the bottom up).
        """
        ranks = self._ranks.tolist()
        order = sorted(range(len(self)), key=ranks.__getitem__, reverse=descending)
        sets = [0] * len(self)
        for i in order:  # every linked element's set is complete before i's
            out = 0
            for j in links[i]:
                out |= (1 << j) | sets[j]
            sets[i] = out
        return tuple(sets)

    def _closure(self, i: int, links: tuple[tuple[int, ...], ...]) -> list[int]:
        seen = {i}
        queue = deque([i])
        while queue:
            u = queue.popleft()
            for v in links[u]:
                if v not in seen:
                    seen.add(v)
                    queue.append(v)
        seen.discard(i)
        return sorted(seen)


def covers_from_signs(
    signs: Sequence[ModeString], ranks: Sequence[int] | np.ndarray
) -> list[list[int]]:
    """Covering relations of a graded set of sign vectors (vectorized over ranks).

    Element j covers element i when ``signs[i] <= signs[j]`` and ``rank j = rank i + 1``.

    Args:
        signs: Sign vectors, all of length m.
        ranks: Rank of each, shape (n_modes,).

    Returns:
        ``up`` lists: ``up[i]`` are the indices covering i.
    """
    n = len(signs)
    ranks = np.asarray(ranks)
    up: list[list[int]] = [[] for _ in range(n)]
    if n == 0:
        return up
    m = len(signs[0])
    codes = np.array([[_CODE[c] for c in s] for s in signs], dtype=np.int8).reshape(n, m)
    by_rank: dict[int, np.ndarray] = {}
    for r in np.unique(ranks):
        by_rank[int(r)] = np.flatnonzero(ranks == r)
    for r, lower in by_rank.items():
        upper = by_rank.get(r + 1)
        if upper is None:
            continue
        a = codes[lower][:, None, :]
        b = codes[upper][None, :, :]
        ok = np.all((a == 0) | (a == b), axis=2)
        for li, ui in zip(*np.nonzero(ok), strict=True):
            up[int(lower[li])].append(int(upper[ui]))
    return up
