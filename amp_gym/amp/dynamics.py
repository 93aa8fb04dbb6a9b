"""Quasi-static contact dynamics of one mode: generator matrix ``B`` and external wrench.

The columns of Problem 7.1 (AMP §6.3–6.4, eq. 43) are the friction-cone generators
``f_m = n + μ d_m`` of every contact, environment contacts first (scene order, 2k each),
then the hand contacts (2k each, 4k for a soft finger: docs/algorithms.md#amp-soft-finger);
a mode only decides which columns are active. Wrench rows are ``[f, (p/L) × f]`` and
forces are divided by ``F = mass · ‖g‖``, the one place the units and scaling of
``amp_gym.amp`` are fixed (docs/algorithms.md#amp-dynamics).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from amp_gym.bitsets import bits
from amp_gym.contact import (
    active_generators,
    hand_generator_count,
    stacked_friction_generators,
    stacked_hand_generators,
)
from amp_gym.errors import DegenerateGeometryError
from amp_gym.highs import INF
from amp_gym.scene import HandContact, Scene
from amp_gym.types import FloatArray, ModeString
from amp_gym.vec import cross3

__all__ = [
    "ContactDynamics",
    "ModeColumns",
    "SceneDynamics",
    "contact_dynamics",
    "split_mode",
    "gravity_wrench",
]

_CS_CHARS = frozenset("0+")
_SS_CHARS = frozenset("0+-")


class ModeColumns(NamedTuple):
    """The generator columns a contact mode leaves active, in the forms the solvers use.

    Attributes:
        upper: Column upper bounds, shape (n_gen,): ``INF`` for active generators, else 0.
        active: Boolean mask of the active generators, shape (n_gen,).
        active_bits: The same set as a bit set (:func:`~amp_gym.bitsets.bits`).
    """

    upper: FloatArray
    active: np.ndarray
    active_bits: int


@dataclass(frozen=True, eq=False)
class ContactDynamics:
    """Generators and external wrench of a scene with its hand contacts (Problem 7.1).

    Attributes:
        B: Generator wrenches, shape (n_gen, d); row m is ``[f_m, (p/L) × f_m]`` (N per
            unit weight), environment contacts first (contact-major), then hand contacts
            (a soft finger's rows add ``± (γ/L) n`` to the moment:
            :func:`~amp_gym.contact.stacked_hand_generators`).
        w_ext: External wrench on the object divided by ``force_scale``, shape (d,), in
            the same scaled coordinates as ``B`` (gravity at the centre of mass plus the
            optional extra wrench).
        hand_limits: ``max_normal_force / force_scale`` of each hand contact, shape
            (n_hand,), ``INF`` where there is none.
        n_contacts: Number of environment contacts.
        hand_sizes: Generator columns of each hand contact, shape (n_hand,): 2k for a
            point finger, 4k for a soft finger.
        k: Tangent dividing planes per contact (2k generators each).
        dim: 2 or 3.
        length_scale: ``L`` (m).
        force_scale: ``F`` (N).
    """

    B: FloatArray
    w_ext: FloatArray
    hand_limits: FloatArray
    n_contacts: int
    hand_sizes: tuple[int, ...]
    k: int
    dim: int
    length_scale: float
    force_scale: float

    @property
    def d(self) -> int:
        """Twist / wrench dimension (3 or 6)."""
        return self.B.shape[1]

    @property
    def n_per_contact(self) -> int:
        """Generators per environment contact (and per point finger), 2k."""
        return 2 * self.k

    @property
    def n_hand(self) -> int:
        """Number of hand contacts."""
        return len(self.hand_sizes)

    @property
    def n_hand_columns(self) -> int:
        """Generator columns of all hand contacts, ``Σ hand_sizes``."""
        return sum(self.hand_sizes)

    @property
    def n_gen(self) -> int:
        """Number of generator columns, ``n_contacts · 2k + Σ hand_sizes``."""
        return self.B.shape[0]

    def contact_columns(self, i: int) -> slice:
        """Columns of environment contact i."""
        g = self.n_per_contact
        return slice(i * g, (i + 1) * g)

    def hand_columns(self, h: int) -> slice:
        """Columns of hand contact h (``hand_sizes[h]`` of them)."""
        start = self.n_contacts * self.n_per_contact + sum(self.hand_sizes[:h])
        return slice(start, start + self.hand_sizes[h])

    def active_mask(self, cs_mode: ModeString, ss_mode: ModeString) -> np.ndarray:
        """Which generators a contact mode leaves active (AMP §6.3; hands sticking).

        Args:
            cs_mode: One ``'0'``/``'+'`` per environment contact.
            ss_mode: k characters per contacting contact, in scene order.

        Returns:
            Boolean mask, shape (n_gen,).

        Raises:
            DegenerateGeometryError: The mode strings do not fit the scene.
        """
        _check_mode(cs_mode, ss_mode, self.n_contacts, self.k)
        return _active_mask(cs_mode, ss_mode, self.k, self.n_hand_columns).copy()

    def column_upper(self, cs_mode: ModeString, ss_mode: ModeString) -> FloatArray:
        """Column upper bounds of the mode: ``INF`` for active generators, 0 otherwise.

        Args:
            cs_mode: The cs-mode string.
            ss_mode: The ss-mode string.

        Returns:
            Shape (n_gen,), read-only (shared by every scene with the same contact and
            hand-contact counts).

        Raises:
            DegenerateGeometryError: The mode strings do not fit the scene.
        """
        _check_mode(cs_mode, ss_mode, self.n_contacts, self.k)
        return _column_upper(cs_mode, ss_mode, self.k, self.n_hand_columns)

    def mode_columns(self, cs_mode: ModeString, ss_mode: ModeString) -> ModeColumns:
        """:meth:`column_upper`, the active mask and the active set as a bit set, at once.

        Args:
            cs_mode: The cs-mode string.
            ss_mode: The ss-mode string.

        Returns:
            The :class:`ModeColumns` (arrays read-only, memoized per mode).

        Raises:
            DegenerateGeometryError: The mode strings do not fit the scene.
        """
        return _mode_columns(cs_mode, ss_mode, self.n_contacts, self.k, self.n_hand_columns)

    @cached_property
    def hand_rows(self) -> tuple[FloatArray, FloatArray]:
        """The ``max_normal_force`` rows ``Σ_{m ∈ h} λ_m <= F_max / F``.

        Every generator of a hand contact, a soft finger's included, has unit normal
        component, so the sum of its weights is its normal force.

        Returns:
            ``(S, upper)``: S of shape (n_limited, n_gen) with ones on the limited hand
            contacts' columns, upper of shape (n_limited,) (scaled by ``force_scale``).
        """
        limited = [h for h in range(self.n_hand) if np.isfinite(self.hand_limits[h])]
        S = np.zeros((len(limited), self.n_gen))
        for r, h in enumerate(limited):
            S[r, self.hand_columns(h)] = 1.0
        return S, self.hand_limits[limited].astype(np.float64)

    def violation(self, lam: FloatArray, upper: FloatArray | None = None) -> float:
        """Largest violation of Problem 7.1 by scaled weights (relative to ``force_scale``).

        Args:
            lam: Scaled generator weights ``λ / F``, shape (n_gen,).
            upper: Column upper bounds of the mode, shape (n_gen,); None to skip the
                bound checks (weights already clipped to their bounds).

        Returns:
            ``max(‖B^T λ + w_ext‖_∞, max(-λ), max(λ - upper), hand-row excess)``; ``inf``
            when a row's residual is not finite.
        """
        A, rhs = self._rows
        # the rows' residuals as plain floats: on ~10 numbers, faster than numpy reductions
        residual = (np.dot(A, lam) - rhs).tolist()  # np.dot: less call overhead than @
        if not math.isfinite(sum(residual)):
            return math.inf
        d = self.d
        violation = max(map(abs, residual[:d]), default=0.0)
        violation = max(violation, max(residual[d:], default=0.0))  # hand rows: excess only
        if upper is not None:
            violation = max(violation, float((-lam).max(initial=0.0)))
            violation = max(violation, float((lam - upper).max(initial=0.0)))
        return violation

    @cached_property
    def _rows(self) -> tuple[FloatArray, FloatArray]:
        """Problem 7.1's rows and right-hand side, for :meth:`violation`.

        Returns:
            ``([B^T; S], [-w_ext, F_max])`` of shapes (d + n_limited, n_gen) and
            (d + n_limited,) (:attr:`hand_rows`).
        """
        S, limit = self.hand_rows
        return np.vstack([self.B.T, S]), np.concatenate([-self.w_ext, limit])


def contact_dynamics(scene: Scene, extra_wrench: FloatArray | None = None) -> ContactDynamics:
    """Build the generator matrix and external wrench of a scene and its hand contacts.

    Args:
        scene: The scene; its hand contacts are the sticking fingertips.
        extra_wrench: Optional additional wrench on the object, shape (d,): force (N) and
            moment about the scene origin (N·m), scene frame (planar: ``[fx, fy, τ]``).

    Returns:
        The :class:`ContactDynamics`.

    Raises:
        DegenerateGeometryError: ``extra_wrench`` has the wrong shape or is not finite.
    """
    return SceneDynamics(scene, extra_wrench).with_hands(scene.hand_contacts)


class SceneDynamics:
    """:func:`contact_dynamics` of one environment for many hand-contact sets.

    The environment's generator rows and the external wrench depend on the hand contacts
    only through the length scale ``L`` (the largest ``‖p‖`` over all contacts), so they are
    built once per ``L`` and each hand-contact set appends its own columns per fingertip
    (2k, or 4k for a soft finger).
    The result is exactly that of :func:`contact_dynamics` of the scene with those hands
    (the rows are computed contact by contact either way).

    Args:
        scene: The scene (its own hand contacts are ignored).
        extra_wrench: Optional additional wrench, as in :func:`contact_dynamics`.

    Raises:
        DegenerateGeometryError: ``extra_wrench`` has the wrong shape or is not finite.
    """

    def __init__(self, scene: Scene, extra_wrench: FloatArray | None = None) -> None:
        self.scene = scene.with_hand_contacts(()) if scene.hand_contacts else scene
        d = scene.d
        self._extra = None
        if extra_wrench is not None:
            extra = np.asarray(extra_wrench, dtype=np.float64)
            if extra.shape != (d,) or not np.all(np.isfinite(extra)):
                raise DegenerateGeometryError(
                    f"extra_wrench: expected {d} finite numbers [force (N), moment (N·m)], "
                    f"got shape {extra.shape}"
                )
            self._extra = extra
        g_norm = float(np.linalg.norm(scene.gravity))
        self.force_scale = scene.mass * g_norm if g_norm > 0.0 else 1.0
        self._env_norm = max((_norm(c.point) for c in scene.contacts), default=0.0)
        self._by_scale: dict[float, tuple[FloatArray, FloatArray]] = {}
        # (id(hand), L) -> (hand, its generator rows): rows built by prepare(); the
        # entry holds the hand so that its id stays unique
        self._hand_rows: dict[tuple[int, float], tuple[HandContact, FloatArray]] = {}

    def length_scale(self, hand_contacts: Sequence[HandContact]) -> float:
        """``L`` of the scene with these hand contacts (:attr:`~amp_gym.scene.Scene.length_scale`)."""
        largest = max((_norm(h.point) for h in hand_contacts), default=self._env_norm)
        largest = max(largest, self._env_norm)
        return largest if largest > 0.0 else 1.0

    def prepare(self, hand_sets: Sequence[Sequence[HandContact]]) -> None:
        """Build the generator rows of several hand-contact sets at once (optional).

        One vectorized call per length scale instead of one per set; :meth:`with_hands`
        uses the rows built here for these hand-contact objects and builds any others.

        Args:
            hand_sets: The hand-contact sets :meth:`with_hands` will be asked for.
        """
        by_scale: dict[float, dict[int, HandContact]] = {}
        for hands in hand_sets:
            group = by_scale.setdefault(self.length_scale(hands), {})
            group.update((id(h), h) for h in hands)
        k = self.scene.k
        for L, group in by_scale.items():
            hands = list(group.values())
            if not hands:
                continue
            rows = stacked_hand_generators(hands, k, L)
            start = 0
            for h in hands:
                stop = start + hand_generator_count(h, k)
                self._hand_rows[(id(h), L)] = (h, rows[start:stop])
                start = stop

    def with_hands(self, hand_contacts: Sequence[HandContact]) -> ContactDynamics:
        """The :class:`ContactDynamics` of the scene with these sticking hand contacts."""
        scene = self.scene
        L = self.length_scale(hand_contacts)
        k = scene.k
        part = self._by_scale.get(L)
        if part is None:
            part = self._environment(L)
            self._by_scale[L] = part
        B_env, w = part
        prepared = [self._hand_rows.get((id(h), L)) for h in hand_contacts]
        if not hand_contacts:
            B = B_env.copy()
        elif all(p is not None for p in prepared):
            B = np.vstack([B_env, *(p[1] for p in prepared if p is not None)])
        else:
            B = np.vstack([B_env, stacked_hand_generators(hand_contacts, k, L)])
        F = self.force_scale
        limits = np.array(
            [INF if h.max_normal_force is None else h.max_normal_force / F for h in hand_contacts],
            dtype=np.float64,
        )
        B.setflags(write=False)
        return ContactDynamics(
            B=B,
            w_ext=w,
            hand_limits=limits,
            n_contacts=scene.n_contacts,
            hand_sizes=tuple(hand_generator_count(h, k) for h in hand_contacts),
            k=k,
            dim=scene.dim,
            length_scale=L,
            force_scale=F,
        )

    def _environment(self, L: float) -> tuple[FloatArray, FloatArray]:
        """Environment generator rows, shape (n_contacts · 2k, d), and ``w_ext`` at scale L."""
        scene = self.scene
        d = scene.d
        if scene.contacts:
            B = stacked_friction_generators(scene.contacts, scene.k, L)
        else:
            B = np.zeros((0, d))
        w = gravity_wrench(scene, L)
        if self._extra is not None:
            extra = self._extra.copy()
            extra[scene.dim :] /= L
            w = w + extra
        w = w / self.force_scale
        w.setflags(write=False)
        return B, w


def gravity_wrench(scene: Scene, length_scale: float | None = None) -> FloatArray:
    """Gravity on the object as a length-scaled wrench ``[m g, (com/L) × m g]`` (N).

    Args:
        scene: The scene.
        length_scale: ``L`` (m); None for the scene's own.

    Returns:
        Shape (d,), scene frame.
    """
    L = scene.length_scale if length_scale is None else length_scale
    f = scene.mass * np.asarray(scene.gravity, dtype=np.float64)
    r = np.asarray(scene.com, dtype=np.float64) / L
    if scene.dim == 2:
        return np.array([f[0], f[1], r[0] * f[1] - r[1] * f[0]])
    return np.concatenate([f, cross3(r, f)])


def split_mode(mode: ModeString) -> tuple[ModeString, ModeString]:
    """Split a full mode ``"<cs>|<ss>"`` into its cs and ss strings.

    Raises:
        DegenerateGeometryError: No single ``'|'`` in the string.
    """
    parts = mode.split("|")
    if len(parts) != 2:
        raise DegenerateGeometryError(f"mode: expected '<cs>|<ss>', got {mode!r}")
    return parts[0], parts[1]


@functools.cache
def _ss_mask_table(k: int) -> dict[str, np.ndarray]:
    """``active_generators`` of all 3^k ss strings of one contacting contact (read-only)."""
    chunks = [""]
    for _ in range(k):
        chunks = [c + s for c in chunks for s in "0+-"]
    table = {c: active_generators(c, k) for c in chunks}
    for mask in table.values():
        mask.setflags(write=False)
    return table


@functools.lru_cache(maxsize=8192)
def _active_mask(cs_mode: str, ss_mode: str, k: int, n_hand_columns: int) -> np.ndarray:
    """:meth:`ContactDynamics.active_mask` of checked mode strings (read-only, memoized)."""
    table = _ss_mask_table(k)
    blocks = []
    pos = 0
    for c in cs_mode:
        if c == "0":
            blocks.append(table[ss_mode[pos : pos + k]])
            pos += k
        else:
            blocks.append(np.zeros(2 * k, dtype=bool))  # separating: none active
    blocks.append(np.ones(n_hand_columns, dtype=bool))  # hand contacts: sticking
    mask = np.concatenate(blocks)
    mask.setflags(write=False)
    return mask


@functools.lru_cache(maxsize=8192)
def _column_upper(cs_mode: str, ss_mode: str, k: int, n_hand_columns: int) -> FloatArray:
    """:meth:`ContactDynamics.column_upper` of checked mode strings (read-only, memoized)."""
    upper = np.where(_active_mask(cs_mode, ss_mode, k, n_hand_columns), INF, 0.0)
    upper.setflags(write=False)
    return upper


@functools.lru_cache(maxsize=8192)
def _mode_columns(
    cs_mode: str, ss_mode: str, n_contacts: int, k: int, n_hand_columns: int
) -> ModeColumns:
    """:meth:`ContactDynamics.mode_columns`, memoized (a mode that fails the check raises)."""
    _check_mode(cs_mode, ss_mode, n_contacts, k)
    active = _active_mask(cs_mode, ss_mode, k, n_hand_columns)
    upper = _column_upper(cs_mode, ss_mode, k, n_hand_columns)
    return ModeColumns(upper, active, bits(active))


@functools.lru_cache(maxsize=8192)
def _check_mode(cs_mode: str, ss_mode: str, n_contacts: int, k: int) -> None:
    if len(cs_mode) != n_contacts or not set(cs_mode) <= _CS_CHARS:
        raise DegenerateGeometryError(
            f"cs_mode: expected {n_contacts} characters from '0+', got {cs_mode!r}"
        )
    n_ss = cs_mode.count("0") * k
    if len(ss_mode) != n_ss or not set(ss_mode) <= _SS_CHARS:
        raise DegenerateGeometryError(
            f"ss_mode: expected {n_ss} characters from '0+-' for cs-mode {cs_mode!r}, "
            f"got {ss_mode!r}"
        )


def _norm(p: FloatArray) -> float:
    """``‖p‖`` of a point, shape (dim,): ``√(p·p)``, bit for bit ``np.linalg.norm(p)``."""
    a = np.asarray(p, dtype=np.float64)
    return math.sqrt(float(a @ a))
