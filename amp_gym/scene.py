"""The scene file format: load, validate and dump (docs/scene_format.md).

A scene is one rigid object with its environment contacts and optional hand (fingertip)
contacts, all expressed in one frame, the *scene frame*. Validation is strict: a scene
that is not valid is rejected with a :class:`~amp_gym.errors.SceneError` whose message
names the field, what was expected and what was found -- never a traceback.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Literal, overload

import numpy as np

from amp_gym.errors import SceneError, did_you_mean
from amp_gym.tolerances import ZERO_VECTOR_TOL
from amp_gym.types import FloatArray
from amp_gym.validation import describe, finite_number
from amp_gym.vec import cross3

__all__ = [
    "Contact",
    "HandContact",
    "Scene",
    "load_scene",
    "scene_from_dict",
    "make_contacts",
    "make_scene",
    "scene_to_dict",
    "dump_scene",
    "DEFAULT_MU",
    "DEFAULT_K",
    "STANDARD_GRAVITY",
    "default_tangent",
]

#: Friction coefficient of a contact whose ``mu`` is not given.
DEFAULT_MU = 0.5
#: Number of tangent dividing planes of a 3D scene whose ``k`` is not given.
DEFAULT_K = 2
_DEFAULT_MASS = 1.0  # kg
#: Magnitude of gravity (m/s^2) of scenes that give none, and of the simulated worlds.
STANDARD_GRAVITY = 9.81

_SCENE_KEYS = ("name", "dim", "k", "contacts", "hand_contacts", "mass", "com", "gravity")
_CONTACT_KEYS = ("point", "normal", "tangent", "mu")
_HAND_KEYS = (*_CONTACT_KEYS, "max_normal_force", "torsional_friction")


@dataclass(frozen=True, eq=False)
class Contact:
    """A point contact between the object and its environment.

    Attributes:
        point: Contact point, shape (dim,), scene frame (m).
        normal: Unit normal, shape (dim,), pointing from the environment into the object.
        tangent: Unit first tangent axis ``t_x``, shape (dim,), orthogonal to ``normal``.
            In the plane it is ``[-ny, nx]`` (or its negative, if the file says so).
        mu: Coulomb friction coefficient (>= 0).
    """

    point: FloatArray
    normal: FloatArray
    tangent: FloatArray
    mu: float = DEFAULT_MU

    @property
    def tangent_y(self) -> FloatArray:
        """Second tangent axis ``t_y = n × t_x``, shape (3,); 3D contacts only."""
        if self.point.shape[0] != 3:
            raise SceneError("tangent_y: a planar contact has a single tangent axis")
        return cross3(self.normal, self.tangent)


@dataclass(frozen=True, eq=False)
class HandContact(Contact):
    """A fingertip contact; its ``normal`` points from the fingertip into the object.

    Attributes:
        max_normal_force: Upper bound on the contact's normal force (N), or None.
        torsional_friction: Soft-finger coefficient ``γ`` (m, >= 0; 3D only): the contact
            resists a torque about its normal up to ``γ`` times its normal force. 0 is a
            point finger (docs/algorithms.md#amp-soft-finger).
    """

    max_normal_force: float | None = None
    torsional_friction: float = 0.0


@dataclass(frozen=True, eq=False)
class Scene:
    """One rigid object with environment and hand contacts, in the scene frame.

    Attributes:
        name: Free-form name.
        dim: 2 (planar, twist ``[vx, vy, w]``) or 3 (twist ``[v, w]``).
        k: Number of tangent dividing planes per contact (planar scenes: 1).
        contacts: Environment contacts, in scene order (mode strings follow it).
        hand_contacts: Fingertip contacts (sticking in AMP).
        mass: Object mass (kg, > 0).
        com: Centre of mass, shape (dim,), scene frame (m).
        gravity: Gravity acceleration, shape (dim,), scene frame (m/s^2).
    """

    name: str
    dim: int
    k: int
    contacts: tuple[Contact, ...]
    hand_contacts: tuple[HandContact, ...] = ()
    mass: float = _DEFAULT_MASS
    com: FloatArray = field(default_factory=lambda: np.zeros(3))
    gravity: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, -STANDARD_GRAVITY]))

    @property
    def d(self) -> int:
        """Dimension of the object's twist: 3 (planar) or 6 (3D)."""
        return 3 if self.dim == 2 else 6

    @property
    def n_contacts(self) -> int:
        """Number of environment contacts."""
        return len(self.contacts)

    @cached_property
    def length_scale(self) -> float:
        """Scene length scale ``L`` (m): the largest ``‖p‖`` over all contacts, or 1 if 0.

        Computed once per scene (a scene and its contacts are not changed after creation).
        """
        points = [c.point for c in (*self.contacts, *self.hand_contacts)]
        # √(p·p): np.linalg.norm of a 1-D array, bit for bit, without its per-call cost
        arrays = (np.asarray(p, dtype=np.float64) for p in points)
        largest = max((math.sqrt(float(p @ p)) for p in arrays), default=0.0)
        return largest if largest > 0.0 else 1.0

    def with_hand_contacts(self, hand_contacts: Sequence[HandContact]) -> Scene:
        """Return a copy of this scene with other hand contacts (same environment)."""
        return Scene(
            name=self.name,
            dim=self.dim,
            k=self.k,
            contacts=self.contacts,
            hand_contacts=tuple(hand_contacts),
            mass=self.mass,
            com=self.com,
            gravity=self.gravity,
        )


# --------------------------------------------------------------------------- loading


def load_scene(path: str | Path) -> Scene:
    """Load and validate a scene file.

    Args:
        path: A JSON file in the format of docs/scene_format.md.

    Returns:
        The validated scene.

    Raises:
        SceneError: The file is missing or unreadable, is not UTF-8 text, is not JSON, or
            is not a valid scene.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SceneError(f"{path}: cannot read scene file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise SceneError(
            f"{path}: not a UTF-8 text file (byte {exc.start}: {exc.object[exc.start]:#04x})"
        ) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    return scene_from_dict(data)


def scene_from_dict(data: Any) -> Scene:
    """Validate a scene given as a mapping (the parsed JSON of a scene file).

    Normals are normalized; a given tangent is projected onto the contact's tangent plane
    and normalized; a missing tangent is derived as docs/scene_format.md fixes it.

    Args:
        data: The scene mapping.

    Returns:
        The validated scene.

    Raises:
        SceneError: Naming the first invalid field (missing or unknown key, wrong length,
            NaN/inf, zero normal, tangent parallel to the normal, mu < 0, mass <= 0, ...).
    """
    if not isinstance(data, Mapping):
        raise SceneError(f"scene: expected a JSON object, got {describe(data)}")
    _check_keys(data, _SCENE_KEYS, "scene")
    dim = data.get("dim", None)
    if dim is None:
        raise SceneError('scene: missing key "dim" (2 or 3)')
    if isinstance(dim, bool) or dim not in (2, 3):
        raise SceneError(f"dim: expected 2 or 3, got {dim!r}")
    k = data.get("k", DEFAULT_K if dim == 3 else 1)
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise SceneError(f"k: expected a positive integer, got {k!r}")
    if dim == 2 and k != 1:
        raise SceneError(f"k: a planar scene has one tangent row per contact (k = 1), got {k}")
    name = data.get("name", "scene")
    if not isinstance(name, str):
        raise SceneError(f"name: expected a string, got {describe(name)}")
    if "contacts" not in data:
        raise SceneError('scene: missing key "contacts" (a list of contacts, may be empty)')
    contacts = tuple(
        _contact(c, f"contacts[{i}]", dim, hand=False)
        for i, c in enumerate(_list(data["contacts"], "contacts"))
    )
    hands = tuple(
        _contact(c, f"hand_contacts[{i}]", dim, hand=True)
        for i, c in enumerate(_list(data.get("hand_contacts", []), "hand_contacts"))
    )
    mass = finite_number(data.get("mass", _DEFAULT_MASS), "mass", error=SceneError)
    if mass <= 0.0:
        raise SceneError(f"mass: expected a positive number (kg), got {mass!r}")
    com = _vector(data.get("com", [0.0] * dim), "com", dim)
    default_g = [0.0, -STANDARD_GRAVITY] if dim == 2 else [0.0, 0.0, -STANDARD_GRAVITY]
    gravity = _vector(data.get("gravity", default_g), "gravity", dim)
    return Scene(
        name=name,
        dim=dim,
        k=k,
        contacts=contacts,
        hand_contacts=hands,  # type: ignore[arg-type]
        mass=mass,
        com=com,
        gravity=gravity,
    )


@overload
def make_contacts(
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray | Sequence[float],
    tangents: FloatArray | None = ...,
    max_normal_force: Sequence[float | None] | None = ...,
    torsional_friction: Sequence[float] | None = ...,
    *,
    hand: Literal[True],
) -> tuple[HandContact, ...]: ...


@overload
def make_contacts(
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray | Sequence[float],
    tangents: FloatArray | None = ...,
    max_normal_force: Sequence[float | None] | None = ...,
    torsional_friction: Sequence[float] | None = ...,
    *,
    hand: bool = ...,
) -> tuple[Contact, ...]: ...


def make_contacts(
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray | Sequence[float],
    tangents: FloatArray | None = None,
    max_normal_force: Sequence[float | None] | None = None,
    torsional_friction: Sequence[float] | None = None,
    *,
    hand: bool = False,
) -> tuple[Contact, ...]:
    """Contacts from arrays, equal to those :func:`scene_from_dict` makes of the same values.

    The fast path for code that builds contacts itself (the simulator's read-outs, the
    placements): the checks and the arithmetic of :func:`scene_from_dict` (normals
    normalized, a given tangent projected onto the tangent plane and normalized, a missing
    one derived by :func:`default_tangent`) done on all contacts at once, with the same
    float operations, so the contacts are bit for bit those of :func:`scene_from_dict`.
    When a value would be rejected, :func:`scene_from_dict`'s own check runs and raises its
    error.

    Args:
        points: Shape (n, dim), dim 2 or 3, scene frame (m).
        normals: Shape (n, dim), need not be unit length.
        mu: Shape (n,), friction coefficients (>= 0).
        tangents: Shape (n, dim) first tangent axes, or None to derive them.
        max_normal_force: Per contact, the force bound (N, > 0) or None; None for none at
            all. Hand contacts only.
        torsional_friction: Per contact, the soft-finger ``γ`` (m, >= 0; 3D only); None
            for 0 at all (point fingers). Hand contacts only.
        hand: Make :class:`HandContact` objects (else :class:`Contact`).

    Returns:
        One contact per row, in order.

    Raises:
        SceneError: As :func:`scene_from_dict` would, naming ``contacts[i]`` (or
            ``hand_contacts[i]``) and the field.
    """
    P = np.array(points, dtype=np.float64)
    N = np.array(normals, dtype=np.float64)
    n = len(P)
    dim = P.shape[1] if P.ndim == 2 else 0
    mus = np.asarray(mu, dtype=np.float64).reshape(-1)
    forces = [None] * n if max_normal_force is None else list(max_normal_force)
    gammas = [0.0] * n if torsional_friction is None else list(torsional_friction)
    T = None if tangents is None else np.array(tangents, dtype=np.float64)
    if n == 0:
        return ()
    ok = (
        dim in (2, 3)
        and P.shape == N.shape
        and mus.shape == (n,)
        and len(forces) == n
        and (T is None or T.shape == P.shape)
        and len(gammas) == n
        and (hand or max_normal_force is None)
        and all(_is_torsional_friction(g, dim, hand) for g in gammas)
        and bool(np.all(np.isfinite(P)) and np.all(np.isfinite(N)) and np.all(mus >= 0.0))
        and bool(np.all(np.isfinite(mus)))
        and all(f is None or (math.isfinite(f) and f > 0.0) for f in forces)
    )
    if ok:
        norms = _row_norms(N)
        ok = bool(np.all(norms > ZERO_VECTOR_TOL))
    if ok:
        unit = N / norms[:, None]
        if T is not None:
            ok = bool(np.all(np.isfinite(T)))
            if ok:
                t = T - unit * _row_dots(unit, T)[:, None]
                t_norms = _row_norms(t)
                limit = ZERO_VECTOR_TOL * np.maximum(1.0, _row_norms(T))
                ok = bool(np.all((t_norms > limit) & (t_norms != 0.0)))
                tangent = t / t_norms[:, None] if ok else t
        else:
            tangent = _default_tangents(unit)
    if not ok:
        _reject(P, N, mus, T, forces, gammas, hand)
    if not hand:
        return tuple(
            Contact(point=p, normal=nn, tangent=tt, mu=float(m))
            for p, nn, tt, m in zip(P, unit, tangent, mus, strict=True)
        )
    return tuple(
        HandContact(
            point=p,
            normal=nn,
            tangent=tt,
            mu=float(m),
            max_normal_force=None if f is None else float(f),
            torsional_friction=float(g),
        )
        for p, nn, tt, m, f, g in zip(P, unit, tangent, mus, forces, gammas, strict=True)
    )


def make_scene(
    contacts: Sequence[Contact],
    hand_contacts: Sequence[HandContact] = (),
    *,
    name: str = "scene",
    k: int = DEFAULT_K,
    mass: float = _DEFAULT_MASS,
    com: FloatArray | None = None,
    gravity: FloatArray | None = None,
) -> Scene:
    """A 3D scene of contacts made by :func:`make_contacts` (or taken from valid scenes).

    The contacts are trusted (not checked again); the rest is checked as
    :func:`scene_from_dict` checks it, and the scene equals the one
    :func:`scene_from_dict` makes of the same values.

    Args:
        contacts: Environment contacts, scene order.
        hand_contacts: Fingertip contacts.
        name: Scene name.
        k: Tangent dividing planes per contact.
        mass: Object mass (kg, > 0).
        com: Centre of mass, shape (3,), scene frame (m); None: the origin.
        gravity: Shape (3,), scene frame (m/s²); None: ``[0, 0, -9.81]``.

    Raises:
        SceneError: As :func:`scene_from_dict` would, naming the field.
    """
    com = np.zeros(3) if com is None else np.array(com, dtype=np.float64)
    gravity = (
        np.array([0.0, 0.0, -STANDARD_GRAVITY])
        if gravity is None
        else np.array(gravity, dtype=np.float64)
    )
    mass = float(mass)
    valid = (
        isinstance(name, str)
        and isinstance(k, int)
        and not isinstance(k, bool)
        and k >= 1
        and math.isfinite(mass)
        and mass > 0.0
        and com.shape == (3,)
        and gravity.shape == (3,)
        and bool(np.all(np.isfinite(com)) and np.all(np.isfinite(gravity)))
    )
    if not valid:
        scene_from_dict(
            {
                "name": name,
                "dim": 3,
                "k": k,
                "contacts": [],
                "mass": mass,
                "com": com.tolist(),
                "gravity": gravity.tolist(),
            }
        )
    return Scene(
        name=name,
        dim=3,
        k=k,
        contacts=tuple(contacts),
        hand_contacts=tuple(hand_contacts),
        mass=mass,
        com=com,
        gravity=gravity,
    )


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """Return the JSON-ready mapping of a scene (normalized normals and tangents).

    Args:
        scene: The scene.

    Returns:
        A mapping that :func:`scene_from_dict` turns back into an equal scene.
    """

    def contact(c: Contact) -> dict[str, Any]:
        out: dict[str, Any] = {
            "point": c.point.tolist(),
            "normal": c.normal.tolist(),
            "tangent": c.tangent.tolist(),
            "mu": c.mu,
        }
        if isinstance(c, HandContact) and c.max_normal_force is not None:
            out["max_normal_force"] = c.max_normal_force
        if isinstance(c, HandContact) and c.torsional_friction != 0.0:
            out["torsional_friction"] = c.torsional_friction
        return out

    return {
        "name": scene.name,
        "dim": scene.dim,
        "k": scene.k,
        "contacts": [contact(c) for c in scene.contacts],
        "hand_contacts": [contact(c) for c in scene.hand_contacts],
        "mass": scene.mass,
        "com": scene.com.tolist(),
        "gravity": scene.gravity.tolist(),
    }


def dump_scene(scene: Scene, path: str | Path) -> None:
    """Write a scene file (written to a temporary file first, so a failure leaves none).

    Args:
        scene: The scene.
        path: Destination JSON file.
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(scene_to_dict(scene), indent=1) + "\n")
    tmp.replace(path)


# --------------------------------------------------------------------------- helpers


def _contact(data: Any, where: str, dim: int, *, hand: bool) -> Contact:
    if not isinstance(data, Mapping):
        raise SceneError(
            f"{where}: expected an object with point and normal, got {describe(data)}"
        )
    _check_keys(data, _HAND_KEYS if hand else _CONTACT_KEYS, where)
    for key in ("point", "normal"):
        if key not in data:
            raise SceneError(f'{where}: missing key "{key}"')
    point = _vector(data["point"], f"{where}.point", dim)
    raw_normal = _vector(data["normal"], f"{where}.normal", dim)
    norm = float(_row_norms(raw_normal))
    if norm <= ZERO_VECTOR_TOL:
        raise SceneError(
            f"{where}.normal: expected a non-zero {dim}-vector, got {_fmt(raw_normal)}"
        )
    normal = raw_normal / norm
    if "tangent" in data:
        raw_t = _vector(data["tangent"], f"{where}.tangent", dim)
        t = raw_t - normal * float(_row_dots(normal, raw_t))
        t_norm = float(_row_norms(t))
        if t_norm <= ZERO_VECTOR_TOL * max(1.0, float(_row_norms(raw_t))) or t_norm == 0.0:
            raise SceneError(
                f"{where}.tangent: expected a vector not parallel to the normal, "
                f"got {_fmt(raw_t)} with normal {_fmt(raw_normal)}"
            )
        tangent = t / t_norm
    else:
        tangent = default_tangent(normal)
    mu = finite_number(data.get("mu", DEFAULT_MU), f"{where}.mu", error=SceneError)
    if mu < 0.0:
        raise SceneError(f"{where}.mu: expected a friction coefficient >= 0, got {mu!r}")
    if not hand:
        return Contact(point=point, normal=normal, tangent=tangent, mu=mu)
    max_force = data.get("max_normal_force", None)
    if max_force is not None:
        max_force = finite_number(max_force, f"{where}.max_normal_force", error=SceneError)
        if max_force <= 0.0:
            raise SceneError(
                f"{where}.max_normal_force: expected a positive force (N), got {max_force!r}"
            )
    gamma = finite_number(
        data.get("torsional_friction", 0.0), f"{where}.torsional_friction", error=SceneError
    )
    if gamma < 0.0:
        raise SceneError(
            f"{where}.torsional_friction: expected a length >= 0 (m), got {gamma!r}"
        )
    if gamma > 0.0 and dim == 2:
        raise SceneError(
            f"{where}.torsional_friction: a planar contact has no torsion about its normal "
            f"(expected 0), got {gamma!r}"
        )
    return HandContact(
        point=point,
        normal=normal,
        tangent=tangent,
        mu=mu,
        max_normal_force=max_force,
        torsional_friction=gamma,
    )


def default_tangent(normal: FloatArray) -> FloatArray:
    """Return the default first tangent axis (docs/scene_format.md) for a unit normal.

    Args:
        normal: Unit normal, shape (2,) or (3,).

    Returns:
        Shape (2,): ``[-ny, nx]``; shape (3,): ``normalize(cross(n, e))`` with ``e`` the
        coordinate axis least aligned with ``n`` (lowest index on ties).
    """
    if normal.shape[0] == 2:
        return np.array([-normal[1], normal[0]])
    size = [abs(float(x)) for x in normal]
    e = np.zeros(3)
    e[size.index(min(size))] = 1.0  # the lowest index on ties
    t = cross3(normal, e)  # equal to np.cross
    return t / float(_row_norms(t))


def _default_tangents(normals: FloatArray) -> FloatArray:
    """:func:`default_tangent` of each row of ``normals`` (unit, shape (n, 2) or (n, 3))."""
    if normals.shape[1] == 2:
        return np.column_stack([-normals[:, 1], normals[:, 0]])
    axes = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    t = np.cross(normals, axes)  # row by row equal to np.cross of each
    return t / _row_norms(t)[:, None]


def _reject(
    points: FloatArray,
    normals: FloatArray,
    mus: FloatArray,
    tangents: FloatArray | None,
    forces: Sequence[float | None],
    gammas: Sequence[float],
    hand: bool,
) -> None:
    """Raise the error :func:`scene_from_dict` raises for :func:`make_contacts`' input."""
    where = "hand_contacts" if hand else "contacts"
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise SceneError(f"{where}: expected points of shape (n, 2) or (n, 3), got {points.shape}")
    for name, arr in (("normals", normals), ("tangents", tangents)):
        if arr is not None and arr.shape != points.shape:
            raise SceneError(f"{where}: {name} of shape {arr.shape}, points {points.shape}")
    if mus.shape != (len(points),) or len(forces) != len(points) or len(gammas) != len(points):
        raise SceneError(
            f"{where}: expected one mu, force bound and torsional friction per contact"
        )
    if not hand and any(f is not None for f in forces):
        raise SceneError(f"{where}: max_normal_force is for hand contacts only")
    if not hand and any(g != 0.0 for g in gammas):
        raise SceneError(f"{where}: torsional_friction is for hand contacts only")
    for i in range(len(points)):
        entry: dict[str, Any] = {
            "point": points[i].tolist(),
            "normal": normals[i].tolist(),
            "mu": float(mus[i]),
        }
        if tangents is not None:
            entry["tangent"] = tangents[i].tolist()
        if forces[i] is not None:
            entry["max_normal_force"] = forces[i]
        if gammas[i] != 0.0:
            entry["torsional_friction"] = gammas[i]
        _contact(entry, f"{where}[{i}]", points.shape[1], hand=hand)
    raise AssertionError("make_contacts rejected contacts that scene_from_dict accepts")


def _is_torsional_friction(value: Any, dim: int, hand: bool) -> bool:
    """Whether ``value`` is a valid ``torsional_friction`` (0, or > 0 on a 3D hand contact)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return False
    return bool(value == 0.0 or (hand and dim == 3 and math.isfinite(value) and value > 0.0))


def _check_keys(data: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    for key in data:
        if key not in allowed:
            suggestion = did_you_mean(key, allowed) or f" (allowed: {', '.join(allowed)})"
            raise SceneError(f'{where}: unknown key "{key}"{suggestion}')


def _list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise SceneError(f"{where}: expected a list, got {describe(value)}")
    return value


def _vector(value: Any, where: str, dim: int) -> FloatArray:
    if not isinstance(value, (list, tuple)) or len(value) != dim:
        got = f"length {len(value)}" if isinstance(value, (list, tuple)) else describe(value)
        raise SceneError(f"{where}: expected a list of {dim} numbers, got {got}")
    for i, x in enumerate(value):
        finite_number(x, f"{where}[{i}]", error=SceneError)
    return np.array(value, dtype=np.float64)


def _fmt(v: FloatArray) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"


def _row_norms(rows: FloatArray) -> FloatArray:
    """Euclidean norm of each row, shape (..., dim) -> (...).

    Both scene builders (:func:`scene_from_dict` one contact at a time, :func:`make_contacts`
    stacked) normalize through this one arithmetic, so they agree bit for bit on every CPU
    (``np.linalg.norm`` of a 1-D array takes BLAS's dot, whose rounding differs by machine).
    """
    return np.sqrt(np.add.reduce(rows * rows, axis=-1))


def _row_dots(a: FloatArray, b: FloatArray) -> FloatArray:
    """Dot product of matching rows, shape (..., dim) -> (...), as :func:`_row_norms` sums."""
    return np.add.reduce(a * b, axis=-1)
