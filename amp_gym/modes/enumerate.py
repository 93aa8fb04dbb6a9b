"""All contact modes of a scene: the cs lattice and, per cs-mode, its ss lattice.

Method names select the algorithm: cs-modes by ``"hull"`` (AMP Alg. 1) or ``"brute"``
(oracle); ss-modes by ``"arrangement"`` (Alg. 3), ``"zonotope"`` (Alg. 2) or ``"brute"``.
Rows are built length-scaled (:func:`~amp_gym.contact.rows.scene_rows`) and interior points
are converted back to physical twists here, once. A scene's ss-modes are enumerated for all
its cs-modes in one call (:func:`enumerate_ss_all`), which shares the per-cs-mode set-up
where the method has a batched form (:data:`SS_BATCHED`).
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from amp_gym.contact.rows import ContactRows, scene_rows
from amp_gym.errors import DegenerateGeometryError, InvalidOption, did_you_mean
from amp_gym.modes.cs_hull import COMPLETION_STATS
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import zero_noise_rows
from amp_gym.scene import Scene
from amp_gym.types import FloatArray, ModeString

__all__ = [
    "ContactModes",
    "enumerate_cs_modes",
    "enumerate_ss_modes",
    "enumerate_ss_all",
    "enumerate_modes",
    "CS_METHODS",
    "SS_METHODS",
]

#: cs-mode methods: name -> "module:function" (function(N) -> Lattice).
CS_METHODS: dict[str, str] = {
    "hull": "amp_gym.modes.cs_hull:enumerate_cs_hull",
    "brute": "amp_gym.modes.brute:enumerate_cs_brute",
}
#: ss-mode methods: name -> "module:function" (function(N, T, cs_mode, k) -> Lattice).
SS_METHODS: dict[str, str] = {
    "arrangement": "amp_gym.modes.ss_arrangement:enumerate_ss_arrangement",
    "zonotope": "amp_gym.modes.ss_zonotope:enumerate_ss_zonotope",
    "brute": "amp_gym.modes.brute:enumerate_ss_brute",
}
#: ss-mode methods that take all cs-modes of a scene at once, sharing the set-up:
#: name -> "module:function" (function(N, T, cs_modes, k) -> {cs_mode: Lattice}).
SS_BATCHED: dict[str, str] = {
    "arrangement": "amp_gym.modes.ss_arrangement:enumerate_ss_arrangement_all",
}


def _resolve(table: dict[str, str], method: str, what: str) -> Callable[..., Any]:
    if method not in table:
        more = did_you_mean(method, table)
        raise InvalidOption(
            f"{what}: unknown method {method!r} (choose from {', '.join(table)}){more}"
        )
    module, name = table[method].split(":")
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True, eq=False)
class ContactModes:
    """The contact modes of a scene.

    Attributes:
        cs: The cs lattice (sign vectors over the environment contacts, scene order).
        ss: For every cs-mode, its ss lattice (sign vectors over the tangent rows of its
            contacting contacts, contact-major). Interior points of both are physical
            twists in the scene frame (m/s, rad/s).
        n_contacts: Number of environment contacts.
        k: Tangent rows per contact.
        timing_ms: Wall time of each stage (``"cs"``, ``"ss"``), in milliseconds, and
            ``"cs_completion"``: the part of ``"cs"`` spent in Alg. 1's completion search
            on near-degenerate rows (0 on exact input; :data:`~amp_gym.modes.cs_hull.
            COMPLETION_STATS` counts its runs and LPs).
    """

    cs: Lattice
    ss: dict[ModeString, Lattice]
    n_contacts: int
    k: int
    timing_ms: dict[str, float] = field(default_factory=dict)

    @property
    def n_cs(self) -> int:
        """Number of cs-modes."""
        return len(self.cs)

    @property
    def n_ss_total(self) -> int:
        """Sum over cs-modes of their ss-mode counts (= number of full contact modes)."""
        return sum(len(lat) for lat in self.ss.values())

    def full_modes(self) -> list[ModeString]:
        """Every full contact mode ``"<cs>|<ss>"``, sorted by cs then ss."""
        return [f"{cs}|{ss}" for cs in self.cs.signs for ss in self.ss[cs].signs]

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``amp-gym modes`` (DESIGN.md)."""
        return {
            "n_contacts": self.n_contacts,
            "n_cs": self.n_cs,
            "n_ss_total": self.n_ss_total,
            "cs_modes": list(self.cs.signs),
            "ss_modes": {cs: list(self.ss[cs].signs) for cs in self.cs.signs},
            "timing_ms": dict(self.timing_ms),
        }


def enumerate_cs_modes(N: FloatArray, method: str = "hull") -> Lattice:
    """Enumerate the cs-modes: the faces of the cone ``{v : N v >= 0}``.

    Args:
        N: Normal rows, shape (n_contacts, d); rows of norm ``<= ZERO_ROW_TOL`` times the
            largest are zero rows (:func:`~amp_gym.modes.preprocess.zero_noise_rows`).
        method: ``"hull"`` (Alg. 1) or ``"brute"`` (oracle).

    Returns:
        The cs lattice; interior points in the coordinates N acts on.

    Raises:
        InvalidOption: Unknown method.
        DegenerateGeometryError: N is not a finite 2-D array.
    """
    N = _check_rows(N, "N")
    return _resolve(CS_METHODS, method, "cs_method")(N)


def enumerate_ss_modes(
    N: FloatArray, T: FloatArray, cs_mode: ModeString, k: int, method: str = "arrangement"
) -> Lattice:
    """Enumerate the ss-modes of one cs-mode.

    They are the faces of ``A(T_c)`` that meet the relative interior of the cs-face
    ``{N_c v = 0, N_s v >= 0}`` (AMP Thm. 3.6.1).

    Args:
        N: Normal rows, shape (n_contacts, d).
        T: Tangent rows, shape (n_contacts * k, d), contact-major. In N and in T, rows of
            norm ``<= ZERO_ROW_TOL`` times that matrix's largest are zero rows
            (:func:`~amp_gym.modes.preprocess.zero_noise_rows`).
        cs_mode: One character per contact, ``'0'`` or ``'+'``.
        k: Tangent rows per contact.
        method: ``"arrangement"`` (Alg. 3), ``"zonotope"`` (Alg. 2) or ``"brute"``.

    Returns:
        The ss lattice of ``cs_mode``; interior points in the coordinates N acts on.

    Raises:
        InvalidOption: Unknown method.
        DegenerateGeometryError: Shapes disagree or ``cs_mode`` is malformed.
    """
    N = _check_rows(N, "N")
    T = _check_rows(T, "T", d=N.shape[1], n=N.shape[0] * k)
    if len(cs_mode) != N.shape[0] or any(c not in "0+" for c in cs_mode):
        raise DegenerateGeometryError(
            f"cs_mode: expected {N.shape[0]} characters from '0+', got {cs_mode!r}"
        )
    return _resolve(SS_METHODS, method, "ss_method")(N, T, cs_mode, k)


def enumerate_ss_all(
    N: FloatArray, T: FloatArray, cs_modes: list[ModeString], k: int, method: str = "arrangement"
) -> dict[ModeString, Lattice]:
    """Enumerate the ss-modes of many cs-modes of one scene (:func:`enumerate_ss_modes` each).

    The rows are checked once; a method with a batched form (:data:`SS_BATCHED`) shares
    its per-cs-mode set-up across the cs-modes, with the same results.

    Args:
        N: Normal rows, shape (n_contacts, d).
        T: Tangent rows, shape (n_contacts * k, d), contact-major.
        cs_modes: The cs-modes, one ``'0'``/``'+'`` character per contact each.
        k: Tangent rows per contact.
        method: ``"arrangement"``, ``"zonotope"`` or ``"brute"``.

    Returns:
        cs-mode -> its ss lattice (interior points in the coordinates N acts on).

    Raises:
        InvalidOption: Unknown method.
        DegenerateGeometryError: Shapes disagree or a cs-mode is malformed.
    """
    N = _check_rows(N, "N")
    T = _check_rows(T, "T", d=N.shape[1], n=N.shape[0] * k)
    for cs_mode in cs_modes:
        if len(cs_mode) != N.shape[0] or any(c not in "0+" for c in cs_mode):
            raise DegenerateGeometryError(
                f"cs_modes: expected {N.shape[0]} characters from '0+', got {cs_mode!r}"
            )
    return _ss_all(N, T, list(cs_modes), k, method)


def _ss_all(
    N: FloatArray, T: FloatArray, cs_modes: list[ModeString], k: int, method: str
) -> dict[ModeString, Lattice]:
    if method in SS_BATCHED:
        return _resolve(SS_BATCHED, method, "ss_method")(N, T, cs_modes, k)
    ss_fn = _resolve(SS_METHODS, method, "ss_method")
    return {m: ss_fn(N, T, m, k) for m in cs_modes}


def enumerate_modes(
    scene: Scene, cs_method: str = "hull", ss_method: str = "arrangement"
) -> ContactModes:
    """Enumerate every contact mode of a scene's environment contacts.

    Args:
        scene: The scene (hand contacts are ignored here: they are sticking in AMP).
        cs_method: ``"hull"`` or ``"brute"``.
        ss_method: ``"arrangement"``, ``"zonotope"`` or ``"brute"``.

    Returns:
        The :class:`ContactModes`, interior points as physical twists (scene frame).

    Raises:
        InvalidOption: Unknown method.
    """
    cs_fn = _resolve(CS_METHODS, cs_method, "cs_method")
    _resolve(SS_METHODS, ss_method, "ss_method")  # an unknown method fails before any work
    rows = scene_rows(scene)
    completion_ms = COMPLETION_STATS.time_ms
    t0 = time.perf_counter()
    cs = cs_fn(rows.N) if scene.n_contacts else _empty_cs(rows)
    t1 = time.perf_counter()
    raw = _ss_all(rows.N, rows.T, list(cs.signs), rows.k, ss_method)
    ss = {m: _physical(raw[m], rows) for m in cs.signs}
    t2 = time.perf_counter()
    return ContactModes(
        cs=_physical(cs, rows),
        ss=ss,
        n_contacts=scene.n_contacts,
        k=scene.k,
        timing_ms={
            "cs": 1e3 * (t1 - t0),
            "ss": 1e3 * (t2 - t1),
            "cs_completion": COMPLETION_STATS.time_ms - completion_ms,
        },
    )


def _empty_cs(rows: ContactRows) -> Lattice:
    """No contacts: one cs-mode ``""``, the whole twist space."""
    return Lattice([""], [rows.d], np.zeros((1, rows.d)))


def _physical(lattice: Lattice, rows: ContactRows) -> Lattice:
    return lattice.map_points(rows.to_physical)


def _check_rows(A: Any, name: str, d: int | None = None, n: int | None = None) -> FloatArray:
    A = np.asarray(A, dtype=np.float64)
    if A.ndim != 2:
        raise DegenerateGeometryError(f"{name}: expected a 2-D array of rows, got shape {A.shape}")
    if d is not None and A.shape[0] and A.shape[1] != d:
        raise DegenerateGeometryError(f"{name}: shape {A.shape}, expected ({n}, {d})")
    if n is not None and A.shape[0] != n:
        raise DegenerateGeometryError(f"{name}: shape {A.shape}, expected ({n}, {d})")
    if not np.all(np.isfinite(A)):
        raise DegenerateGeometryError(f"{name}: contains NaN or inf")
    return zero_noise_rows(A)  # Alg. 6: noise rows (relative to A's scale) are zero rows
