"""The primitive library of a scene: its feasible contact modes, and how to rank them (AMP §7).

:func:`generate_primitives` enumerates the environment contact modes, builds Problem 7.1
for the scene's sticking hand contacts, walks the lattices with AMP (Alg. 5) or the
full-mode baseline (Alg. 4) and returns the feasible modes as
:class:`~amp_gym.amp.Primitive`; :func:`generate_libraries` does it for several hand-contact
sets, sharing what does not depend on the hands. Primitives are ranked by certificate twist
· desired twist and by sign-vector distance, in the scaled coordinates ``[v, L w]``
(docs/algorithms.md#amp-library).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np

from amp_gym.amp.amp import amp
from amp_gym.amp.dynamics import SceneDynamics, split_mode
from amp_gym.amp.feasibility import ModeFeasibility
from amp_gym.amp.full_mode import full_mode
from amp_gym.amp.lp import SOLVER_CACHE, FeasibilitySolver, make_solver
from amp_gym.amp.primitive import Primitive
from amp_gym.amp.subspace import is_subspace_mode, ranking_twists, velocity_subspace
from amp_gym.contact import scene_rows
from amp_gym.contact.rows import ContactRows
from amp_gym.errors import DegenerateGeometryError, InvalidOption, did_you_mean
from amp_gym.modes import ContactModes, enumerate_modes, sign_vector
from amp_gym.scene import HandContact, Scene, scene_from_dict, scene_to_dict
from amp_gym.types import FloatArray, ModeString, Twist

__all__ = [
    "ALGORITHMS",
    "PrimitiveLibrary",
    "FeasiblePrimitives",
    "PrimitiveArrays",
    "primitive_arrays",
    "generate_primitives",
    "generate_libraries",
    "rank_by_velocity",
    "rank_by_sign_distance",
    "velocity_score",
    "sign_distance",
]

#: Lattice walks: name -> function(modes, solver) -> ModeFeasibility.
ALGORITHMS = {"amp": amp, "full": full_mode}

_SIGN_CODE = {"0": 0, "+": 1, "-": -1}


@dataclass(frozen=True, eq=False)
class PrimitiveLibrary:
    """The feasible manipulation primitives of one scene with one set of hand contacts.

    Attributes:
        scene: The scene (its ``hand_contacts`` are the sticking fingertips used).
        modes: The environment contact modes walked.
        feasibility: The flags of every mode (and ``λ`` of the feasible ones).
        primitives: The feasible primitives, sorted by mode string (a
            :class:`FeasiblePrimitives`: each is built on first access).
        algorithm: ``"amp"`` or ``"full"``.
        cached: Whether the LPs were hot-started from one cached model.
        timing_ms: Wall time (ms) of ``"enumeration"`` (0 when the modes were given),
            ``"feasibility"`` (building Problem 7.1 and the lattice walk), ``"lp"`` (inside
            the LP solver, part of ``"feasibility"``) and ``"total"``.
    """

    scene: Scene
    modes: ContactModes
    feasibility: ModeFeasibility
    primitives: Sequence[Primitive]
    algorithm: str
    cached: bool
    timing_ms: dict[str, float] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.primitives)

    def __iter__(self) -> Iterator[Primitive]:
        return iter(self.primitives)

    def __repr__(self) -> str:
        return (
            f"PrimitiveLibrary({self.scene.name!r}, n_modes={self.n_modes}, "
            f"n_feasible={self.n_feasible}, algorithm={self.algorithm!r})"
        )

    @property
    def n_modes(self) -> int:
        """Number of environment contact modes (``n_ss_total``)."""
        return self.modes.n_ss_total

    @property
    def n_feasible(self) -> int:
        """Number of feasible primitives."""
        return len(self.primitives)

    @property
    def lp_solves(self) -> int:
        """Number of Problem 7.1 solves the walk needed."""
        return self.feasibility.lp_solves

    def feasible_modes(self) -> list[ModeString]:
        """The feasible full modes ``"cs|ss"``, sorted."""
        return list(primitive_arrays(self.primitives).modes)

    def primitive(self, mode: ModeString) -> Primitive:
        """The primitive of any contact mode of the scene (feasible or not).

        Raises:
            KeyError: No such contact mode.
        """
        return _primitive(self.scene, self.modes, self.feasibility, mode)

    def rank_by_velocity(self, desired: Twist) -> list[Primitive]:
        """The feasible primitives, best first, by :func:`velocity_score`."""
        return rank_by_velocity(self.primitives, desired, self.scene)

    def rank_by_sign_distance(self, desired: Twist) -> list[Primitive]:
        """The feasible primitives, nearest first, by :func:`sign_distance`."""
        return rank_by_sign_distance(self.primitives, desired, self.scene)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``amp-gym primitives`` (DESIGN.md)."""
        return {
            "n_modes": self.n_modes,
            "n_feasible": self.n_feasible,
            "feasible": self.feasible_modes(),
            "lp_solves": self.lp_solves,
            "timing_ms": dict(self.timing_ms),
        }


class FeasiblePrimitives(Sequence[Primitive]):
    """A library's feasible primitives, each built on first access from shared arrays.

    A scene's libraries hold hundreds of feasible modes per step, while the env's slots
    rank all of them by their certificates and keep only a few: the certificates, ranks,
    subspaces and mode strings are kept as arrays, and the :class:`Primitive` of index
    ``i`` is made (once; the same object on every access) only when asked for.

    Args:
        modes: The feasible full modes ``"cs|ss"``, sorted, shape (n,).
        n_contacts: Environment contacts (the length of each cs string).
        certificates: Interior points of the modes, shape (n, d), scene frame (m/s, rad/s).
        ranks: Lattice rank of each mode, shape (n,).
        subspaces: Per mode, its velocity subspace basis (mode without strict rows) or None.
        hand_contacts: The sticking fingertips.
        k: Tangent rows per contact.
        forces: Full mode -> the ``λ`` of its feasibility answer (missing: None).
    """

    def __init__(
        self,
        modes: list[ModeString],
        n_contacts: int,
        certificates: FloatArray,
        ranks: list[int],
        subspaces: list[FloatArray | None],
        hand_contacts: tuple[HandContact, ...],
        k: int,
        forces: Mapping[ModeString, FloatArray],
    ) -> None:
        self.modes = modes
        self.certificates = certificates
        self.subspaces = subspaces
        self._n_contacts = n_contacts
        self._ranks = ranks
        self._hands = hand_contacts
        self._k = k
        self._forces = forces
        self._built: list[Primitive | None] = [None] * len(modes)

    def __len__(self) -> int:
        return len(self.modes)

    @overload
    def __getitem__(self, index: int) -> Primitive: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[Primitive, ...]: ...

    def __getitem__(self, index: int | slice) -> Primitive | tuple[Primitive, ...]:
        if isinstance(index, slice):
            return tuple(self[i] for i in range(len(self.modes))[index])
        primitive = self._built[index]  # IndexError as a tuple's
        if primitive is None:
            i = index % len(self.modes)
            mode = self.modes[i]
            n_c = self._n_contacts  # a mode string is the cs string, "|", the ss string
            primitive = self._built[i] = Primitive._checked(
                mode[:n_c],
                mode[n_c + 1 :],
                self._hands,
                self.certificates[i],
                self._ranks[i],
                True,
                self._k,
                self._forces.get(mode),
                self.subspaces[i],
            )
        return primitive

    def __iter__(self) -> Iterator[Primitive]:
        return (self[i] for i in range(len(self.modes)))

    def __repr__(self) -> str:
        return f"FeasiblePrimitives(n={len(self.modes)})"


@dataclass(frozen=True)
class PrimitiveArrays:
    """What ranking reads of a sequence of primitives, as arrays (see :func:`primitive_arrays`).

    Attributes:
        modes: Full mode strings ``"cs|ss"``, shape (n,).
        certificates: Certificates, shape (n, d), scene frame (m/s, rad/s); read it, do not
            write it (rows may be the primitives' own arrays).
        subspaces: Velocity subspace bases (or None), shape (n,).
    """

    modes: list[ModeString]
    certificates: FloatArray
    subspaces: list[FloatArray | None]


def primitive_arrays(primitives: Sequence[Primitive]) -> PrimitiveArrays:
    """The mode strings, certificates and subspaces of primitives, without building them.

    For a :class:`FeasiblePrimitives` these are its arrays (no :class:`Primitive` is
    made); for any other sequence they are read from each primitive.

    Args:
        primitives: The primitives (e.g. ``library.primitives``), n of them.

    Returns:
        The :class:`PrimitiveArrays`; ``certificates`` has shape (n, d) (``(0,)`` if n = 0
        and the sequence is not a :class:`FeasiblePrimitives`).
    """
    if isinstance(primitives, FeasiblePrimitives):
        return PrimitiveArrays(primitives.modes, primitives.certificates, primitives.subspaces)
    return PrimitiveArrays(
        [p.mode for p in primitives],
        np.array([p.certificate for p in primitives], dtype=np.float64),
        [p.subspace for p in primitives],
    )


def generate_primitives(
    scene: Scene,
    algorithm: str = "amp",
    cache: bool = True,
    modes: ContactModes | None = None,
    *,
    cs_method: str | None = None,
    ss_method: str | None = None,
    extra_wrench: FloatArray | None = None,
    lp_backend: str = "highs",
) -> PrimitiveLibrary:
    """Generate the primitive library of a scene with its hand contacts.

    Args:
        scene: The scene; its hand contacts are sticking (AMP §7).
        algorithm: ``"amp"`` (Alg. 5) or ``"full"`` (Alg. 4).
        cache: Hot-start one cached LP model (True) or build one per mode (False). The
            cached model of this (scene, hand contacts) is kept in
            :data:`~amp_gym.amp.SOLVER_CACHE` and reused by the next call.
        modes: Environment contact modes of the scene (e.g. enumerated once for several
            hand-contact sets); None to enumerate them here.
        cs_method: cs enumeration method when ``modes`` is None (default: that of
            :func:`~amp_gym.modes.enumerate_modes`).
        ss_method: ss enumeration method when ``modes`` is None (same default rule).
        extra_wrench: Optional extra wrench on the object, shape (d,): force (N), moment
            about the scene origin (N·m), scene frame.
        lp_backend: With ``cache``: ``"highs"`` (the reference), or ``"daqp"`` to ask DAQP
            first and HiGHS only when DAQP's answer fails its check (same flags, faster;
            :class:`~amp_gym.amp.CachedFeasibilitySolver`).

    Returns:
        The :class:`PrimitiveLibrary`.

    Raises:
        InvalidOption: Unknown algorithm, enumeration method or LP back end (``"daqp"``
            needs ``cache``), or ``modes`` that do not belong to the scene's contacts.
        SolverError: HiGHS failed on a mode.
    """
    _algorithm(algorithm)
    parts = _SceneParts(scene, extra_wrench)
    return _generate(scene, algorithm, cache, modes, cs_method, ss_method, lp_backend, parts)


def generate_libraries(
    scene: Scene,
    hand_contact_sets: Sequence[Sequence[HandContact | Mapping[str, Any]]],
    algorithm: str = "amp",
    cache: bool = True,
    modes: ContactModes | None = None,
    *,
    cs_method: str | None = None,
    ss_method: str | None = None,
    extra_wrench: FloatArray | None = None,
    lp_backend: str = "highs",
) -> list[PrimitiveLibrary]:
    """One library per candidate hand-contact set, enumerating the environment modes once.

    Args:
        scene: The scene (its own hand contacts are ignored).
        hand_contact_sets: Candidate sets of sticking fingertips, as
            :class:`~amp_gym.scene.HandContact` objects or as scene-file mappings
            (``{"point", "normal", "mu", "max_normal_force", ...}``, validated).
        algorithm: ``"amp"`` or ``"full"``.
        cache: Hot-start the LPs (one cached model per hand-contact set).
        modes: Environment modes to reuse; None to enumerate them (once) here.
        cs_method: cs enumeration method when ``modes`` is None.
        ss_method: ss enumeration method when ``modes`` is None.
        extra_wrench: Optional extra wrench on the object, shape (d,).
        lp_backend: ``"highs"`` or ``"daqp"`` (see :func:`generate_primitives`).

    Returns:
        The libraries, in the order of ``hand_contact_sets``; the enumeration time is
        reported by the first one only.

    Raises:
        SceneError: A hand contact given as a mapping is not valid.
    """
    _algorithm(algorithm)
    t0 = time.perf_counter()
    given = modes is not None
    if modes is None:
        modes = _enumerate(scene, cs_method, ss_method)
    enumeration_ms = 0.0 if given else 1e3 * (time.perf_counter() - t0)
    parts = _SceneParts(scene, extra_wrench)
    scenes = [_with_hands(scene, hands) for hands in hand_contact_sets]
    parts.dynamics.prepare([s.hand_contacts for s in scenes])
    libraries = []
    for i, with_hands in enumerate(scenes):
        lib = _generate(with_hands, algorithm, cache, modes, None, None, lp_backend, parts)
        if i == 0 and enumeration_ms:
            lib.timing_ms["enumeration"] = enumeration_ms
            lib.timing_ms["total"] += enumeration_ms
        libraries.append(lib)
    return libraries


# --------------------------------------------------------------------------- ranking


def velocity_score(primitive: Primitive, desired: Twist, scene: Scene) -> float:
    """Dot product of the unit ranked twist with a desired twist (AMP §7).

    The ranked twist is the certificate, or for a mode without strict rows (all
    contacts sticking) the projection ``P_V d`` of the desired twist onto its velocity
    subspace (:mod:`amp_gym.amp.subspace`). Both twists are compared in the scaled
    coordinates ``[v, L w]``; the ranked twist is normalized (its magnitude is
    arbitrary), the desired twist is not, so the score is the component of the desired
    twist along the primitive's motion (m/s). A mode with no motion (``V = {0}``, or a
    desired twist orthogonal to ``V``) scores 0.

    Args:
        primitive: The primitive.
        desired: Desired object twist, shape (d,), scene frame (m/s, rad/s).
        scene: The scene (for its length scale and dimension).

    Returns:
        The score; larger is better.
    """
    c = _scaled(primitive.certificate, scene)
    v = _scaled(_check_twist(desired, scene), scene)
    return float(ranking_twists(c[None], [primitive.subspace], v[None])[0, 0] @ v)


def sign_distance(primitive: Primitive, desired: Twist, scene: Scene) -> int:
    """Manhattan distance between a desired twist's sign vector and a mode (AMP §7).

    The desired twist's sign vector is ``sign(N v)`` over the environment contacts and
    ``sign(T_c v)`` over the tangent rows of the primitive's contacting contacts (signs as
    -1, 0, +1, classified by :func:`~amp_gym.modes.sign_vector`); the distance is
    ``Σ |mode_i - sign_i|`` over those rows (a penetrating ``sign(N_i v) = -1`` is 1 from
    contacting, 2 from separating).

    Args:
        primitive: The primitive.
        desired: Desired object twist, shape (d,), scene frame (m/s, rad/s).
        scene: The scene (its environment contacts, in mode order).

    Returns:
        The distance (0 when the desired twist realizes the mode).
    """
    rows = scene_rows(scene)
    v = _scaled(_check_twist(desired, scene), scene)
    normal = sign_vector(rows.N, v)
    tangent = sign_vector(rows.T, v)
    k = scene.k
    distance = 0
    pos = 0
    for i, c in enumerate(primitive.cs_mode):
        distance += abs(_SIGN_CODE[c] - _SIGN_CODE[normal[i]])
        if c == "0":
            for j in range(k):
                distance += abs(
                    _SIGN_CODE[primitive.ss_mode[pos + j]] - _SIGN_CODE[tangent[i * k + j]]
                )
            pos += k
    return distance


def rank_by_velocity(
    primitives: Sequence[Primitive], desired: Twist, scene: Scene
) -> list[Primitive]:
    """Primitives sorted by :func:`velocity_score`, best first (ties by mode string).

    Args:
        primitives: The primitives (e.g. a library's feasible ones).
        desired: Desired object twist, shape (d,), scene frame (m/s, rad/s).
        scene: Their scene.
    """
    scores = {id(p): velocity_score(p, desired, scene) for p in primitives}
    return sorted(primitives, key=lambda p: (-scores[id(p)], p.mode))


def rank_by_sign_distance(
    primitives: Sequence[Primitive], desired: Twist, scene: Scene
) -> list[Primitive]:
    """Primitives sorted by :func:`sign_distance`, nearest first.

    Ties are broken by :func:`velocity_score` (larger first), then by mode string.

    Args:
        primitives: The primitives.
        desired: Desired object twist, shape (d,), scene frame (m/s, rad/s).
        scene: Their scene.
    """
    keys = {
        id(p): (sign_distance(p, desired, scene), -velocity_score(p, desired, scene), p.mode)
        for p in primitives
    }
    return sorted(primitives, key=lambda p: keys[id(p)])


# --------------------------------------------------------------------------- helpers


class _SceneParts:
    """What the libraries of one environment share across hand-contact sets.

    The generator rows of the environment and the external wrench
    (:class:`~amp_gym.amp.SceneDynamics`), the constraint rows and the velocity subspace of
    the all-sticking mode depend on the hand contacts only through the length scale, so
    they are computed once per length scale.

    Args:
        scene: The scene (its hand contacts are ignored).
        extra_wrench: Optional extra wrench on the object, shape (d,).
    """

    def __init__(self, scene: Scene, extra_wrench: FloatArray | None) -> None:
        self.dynamics = SceneDynamics(scene, extra_wrench)
        self.extra_wrench = extra_wrench
        self._rows: dict[float, ContactRows] = {}
        self._subspaces: dict[tuple[float, ModeString], FloatArray] = {}

    def rows(self, scene: Scene) -> ContactRows:
        """:func:`~amp_gym.contact.scene_rows` of ``scene`` (this environment, any hands)."""
        L = scene.length_scale
        rows = self._rows.get(L)
        if rows is None:
            rows = self._rows[L] = scene_rows(scene)
        return rows

    def subspace(self, scene: Scene, cs: ModeString, ss: ModeString) -> FloatArray:
        """:func:`~amp_gym.amp.velocity_subspace` of a subspace mode of ``scene`` (read-only)."""
        rows = self.rows(scene)
        key = (rows.length_scale, f"{cs}|{ss}")
        basis = self._subspaces.get(key)
        if basis is None:
            basis = velocity_subspace(rows, cs, ss)
            basis.setflags(write=False)
            self._subspaces[key] = basis
        return basis


def _generate(
    scene: Scene,
    algorithm: str,
    cache: bool,
    modes: ContactModes | None,
    cs_method: str | None,
    ss_method: str | None,
    lp_backend: str,
    parts: _SceneParts,
) -> PrimitiveLibrary:
    """:func:`generate_primitives` with the set-up shared by one environment's libraries."""
    walk = ALGORITHMS[algorithm]
    t0 = time.perf_counter()
    if modes is None:
        modes = _enumerate(scene, cs_method, ss_method)
        enumeration_ms = 1e3 * (time.perf_counter() - t0)
    else:
        _check_modes(modes, scene)
        enumeration_ms = 0.0
    t1 = time.perf_counter()
    if cache:
        solver: FeasibilitySolver = SOLVER_CACHE.get(
            scene, parts.extra_wrench, lp_backend=lp_backend, dynamics=parts.dynamics
        )
    else:
        solver = make_solver(
            parts.dynamics.with_hands(scene.hand_contacts), cache=False, lp_backend=lp_backend
        )
    feasibility = walk(modes, solver)
    primitives = _feasible_primitives(scene, modes, feasibility, parts)
    t2 = time.perf_counter()
    return PrimitiveLibrary(
        scene=scene,
        modes=modes,
        feasibility=feasibility,
        primitives=primitives,
        algorithm=algorithm,
        cached=cache,
        timing_ms={
            "enumeration": enumeration_ms,
            "feasibility": 1e3 * (t2 - t1),
            "lp": feasibility.lp_time_ms,
            "total": enumeration_ms + 1e3 * (t2 - t1),
        },
    )


def _primitive(
    scene: Scene, modes: ContactModes, feasibility: ModeFeasibility, mode: ModeString
) -> Primitive:
    cs, ss = split_mode(mode)
    lattices = modes.ss
    if cs not in lattices or ss not in lattices[cs]:
        raise KeyError(f"no contact mode {mode!r} in scene {scene.name!r}")
    lattice = lattices[cs]
    i = lattice.index(ss)
    subspace = velocity_subspace(scene_rows(scene), cs, ss) if is_subspace_mode(cs, ss) else None
    return Primitive._checked(
        cs,
        ss,
        tuple(scene.hand_contacts),
        np.array(lattice.interior_points[i]),
        int(lattice.ranks[i]),
        feasibility.ss[cs][ss],
        scene.k,
        feasibility.forces.get(mode),
        subspace,
    )


def _feasible_primitives(
    scene: Scene, modes: ContactModes, feasibility: ModeFeasibility, parts: _SceneParts
) -> FeasiblePrimitives:
    """The primitives of every feasible mode, sorted by mode string (as :func:`_primitive`).

    The feasible modes come sorted, so those of one cs-mode are consecutive: each
    lattice is looked up once, and the certificates are rows of its interior points.
    """
    k = scene.k
    n_c = modes.n_contacts  # a mode string is the cs string, "|", the ss string
    feasible = feasibility.feasible_modes()
    blocks: list[FloatArray] = []
    ranks: list[int] = []
    subspaces: list[FloatArray | None] = []
    start = 0
    while start < len(feasible):
        cs = feasible[start][:n_c]
        end = start + 1
        while end < len(feasible) and feasible[end].startswith(cs):
            end += 1  # same cs string: every mode string has the cs string's length
        lattice = modes.ss[cs]
        rows = [lattice.index(mode[n_c + 1 :]) for mode in feasible[start:end]]
        blocks.append(np.asarray(lattice.interior_points)[rows])
        ranks.extend(lattice.ranks[rows].tolist())
        if "+" in cs:  # a separating contact: a strict row in every mode
            subspaces.extend([None] * (end - start))
        else:  # is_subspace_mode: the ss-mode 0…0 only
            sticking = "0" * (k * n_c)
            subspaces.extend(
                parts.subspace(scene, cs, sticking) if mode[n_c + 1 :] == sticking else None
                for mode in feasible[start:end]
            )
        start = end
    certificates = np.vstack(blocks) if blocks else np.zeros((0, scene.d))
    return FeasiblePrimitives(
        feasible,
        n_c,
        certificates,
        ranks,
        subspaces,
        tuple(scene.hand_contacts),
        k,
        feasibility.forces,
    )


def _algorithm(name: str) -> Callable[..., ModeFeasibility]:
    if name not in ALGORITHMS:
        more = did_you_mean(name, ALGORITHMS)
        raise InvalidOption(
            f"algorithm: unknown algorithm {name!r} (choose from {', '.join(ALGORITHMS)}){more}"
        )
    return ALGORITHMS[name]


def _enumerate(scene: Scene, cs_method: str | None, ss_method: str | None) -> ContactModes:
    kwargs = {}
    if cs_method is not None:
        kwargs["cs_method"] = cs_method
    if ss_method is not None:
        kwargs["ss_method"] = ss_method
    return enumerate_modes(scene, **kwargs)


def _check_modes(modes: ContactModes, scene: Scene) -> None:
    if modes.n_contacts != scene.n_contacts or modes.k != scene.k:
        raise InvalidOption(
            f"modes: enumerated for {modes.n_contacts} contacts with k = {modes.k}, but scene "
            f"{scene.name!r} has {scene.n_contacts} contacts with k = {scene.k}"
        )


def _with_hands(scene: Scene, hands: Sequence[HandContact | Mapping[str, Any]]) -> Scene:
    if all(isinstance(h, HandContact) for h in hands):
        return scene.with_hand_contacts(hands)  # type: ignore[arg-type]
    data = scene_to_dict(scene)
    data["hand_contacts"] = [
        h
        if isinstance(h, Mapping)
        else scene_to_dict(scene.with_hand_contacts([h]))["hand_contacts"][0]
        for h in hands
    ]
    return scene_from_dict(data)


def _check_twist(v: Any, scene: Scene) -> FloatArray:
    v = np.asarray(v, dtype=np.float64)
    if v.shape != (scene.d,) or not np.all(np.isfinite(v)):
        raise DegenerateGeometryError(
            f"desired: expected a finite twist of shape ({scene.d},), got shape {v.shape}"
        )
    return v


def _scaled(v: FloatArray, scene: Scene) -> FloatArray:
    """Physical twist ``[v, w]`` -> scaled ``[v, L w]`` (the coordinates of the rows)."""
    out = np.array(v, dtype=np.float64, copy=True)
    out[scene.dim :] *= scene.length_scale
    return out
