"""The scene file format: load, validate and dump (docs/scene_format.md).

A scene is one rigid object with its environment contacts and optional hand (fingertip)
contacts, all expressed in one frame, the *scene frame*. Validation is strict: a scene
that is not valid is rejected with a :class:`~amp_gym.errors.SceneError` whose message
names the field, what was expected and what was found -- never a traceback.
"""

from __future__ import annotations

import difflib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from amp_gym.errors import SceneError
from amp_gym.tolerances import ZERO_VECTOR_TOL
from amp_gym.types import FloatArray

__all__ = [
    "Contact",
    "HandContact",
    "Scene",
    "load_scene",
    "scene_from_dict",
    "scene_to_dict",
    "dump_scene",
    "DEFAULT_MU",
    "DEFAULT_K",
    "default_tangent",
]

#: Friction coefficient of a contact whose ``mu`` is not given.
DEFAULT_MU = 0.5
#: Number of tangent dividing planes of a 3D scene whose ``k`` is not given.
DEFAULT_K = 2
_DEFAULT_MASS = 1.0  # kg
_STANDARD_GRAVITY = 9.81  # m/s^2

_SCENE_KEYS = ("name", "dim", "k", "contacts", "hand_contacts", "mass", "com", "gravity")
_CONTACT_KEYS = ("point", "normal", "tangent", "mu")
_HAND_KEYS = (*_CONTACT_KEYS, "max_normal_force")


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
        return np.cross(self.normal, self.tangent)


@dataclass(frozen=True, eq=False)
class HandContact(Contact):
    """A fingertip contact; its ``normal`` points from the fingertip into the object.

    Attributes:
        max_normal_force: Upper bound on the contact's normal force (N), or None.
    """

    max_normal_force: float | None = None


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
    gravity: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, -_STANDARD_GRAVITY]))

    @property
    def d(self) -> int:
        """Dimension of the object's twist: 3 (planar) or 6 (3D)."""
        return 3 if self.dim == 2 else 6

    @property
    def n_contacts(self) -> int:
        """Number of environment contacts."""
        return len(self.contacts)

    @property
    def length_scale(self) -> float:
        """Scene length scale ``L`` (m): the largest ``‖p‖`` over all contacts, or 1 if 0."""
        points = [c.point for c in (*self.contacts, *self.hand_contacts)]
        largest = max((float(np.linalg.norm(p)) for p in points), default=0.0)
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
        raise SceneError(f"scene: expected a JSON object, got {_describe(data)}")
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
        raise SceneError(f"name: expected a string, got {_describe(name)}")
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
    mass = _number(data.get("mass", _DEFAULT_MASS), "mass")
    if mass <= 0.0:
        raise SceneError(f"mass: expected a positive number (kg), got {mass!r}")
    com = _vector(data.get("com", [0.0] * dim), "com", dim)
    default_g = [0.0, -_STANDARD_GRAVITY] if dim == 2 else [0.0, 0.0, -_STANDARD_GRAVITY]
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
            f"{where}: expected an object with point and normal, got {_describe(data)}"
        )
    _check_keys(data, _HAND_KEYS if hand else _CONTACT_KEYS, where)
    for key in ("point", "normal"):
        if key not in data:
            raise SceneError(f'{where}: missing key "{key}"')
    point = _vector(data["point"], f"{where}.point", dim)
    raw_normal = _vector(data["normal"], f"{where}.normal", dim)
    norm = float(np.linalg.norm(raw_normal))
    if norm <= ZERO_VECTOR_TOL:
        raise SceneError(
            f"{where}.normal: expected a non-zero {dim}-vector, got {_fmt(raw_normal)}"
        )
    normal = raw_normal / norm
    if "tangent" in data:
        raw_t = _vector(data["tangent"], f"{where}.tangent", dim)
        t = raw_t - normal * float(normal @ raw_t)
        t_norm = float(np.linalg.norm(t))
        if t_norm <= ZERO_VECTOR_TOL * max(1.0, float(np.linalg.norm(raw_t))) or t_norm == 0.0:
            raise SceneError(
                f"{where}.tangent: expected a vector not parallel to the normal, "
                f"got {_fmt(raw_t)} with normal {_fmt(raw_normal)}"
            )
        tangent = t / t_norm
    else:
        tangent = default_tangent(normal)
    mu = _number(data.get("mu", DEFAULT_MU), f"{where}.mu")
    if mu < 0.0:
        raise SceneError(f"{where}.mu: expected a friction coefficient >= 0, got {mu!r}")
    if not hand:
        return Contact(point=point, normal=normal, tangent=tangent, mu=mu)
    max_force = data.get("max_normal_force", None)
    if max_force is not None:
        max_force = _number(max_force, f"{where}.max_normal_force")
        if max_force <= 0.0:
            raise SceneError(
                f"{where}.max_normal_force: expected a positive force (N), got {max_force!r}"
            )
    return HandContact(
        point=point, normal=normal, tangent=tangent, mu=mu, max_normal_force=max_force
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
    axis = int(np.argmin(np.abs(normal)))  # argmin returns the lowest index on ties
    e = np.zeros(3)
    e[axis] = 1.0
    t = np.cross(normal, e)
    return t / np.linalg.norm(t)


def _check_keys(data: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    for key in data:
        if key not in allowed:
            hint = difflib.get_close_matches(str(key), allowed, n=1)
            suggestion = (
                f'; did you mean "{hint[0]}"?' if hint else f" (allowed: {', '.join(allowed)})"
            )
            raise SceneError(f'{where}: unknown key "{key}"{suggestion}')


def _list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise SceneError(f"{where}: expected a list, got {_describe(value)}")
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(f"{where}: expected a number, got {_describe(value)}")
    if not math.isfinite(value):
        raise SceneError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def _vector(value: Any, where: str, dim: int) -> FloatArray:
    if not isinstance(value, (list, tuple)) or len(value) != dim:
        got = f"length {len(value)}" if isinstance(value, (list, tuple)) else _describe(value)
        raise SceneError(f"{where}: expected a list of {dim} numbers, got {got}")
    for i, x in enumerate(value):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise SceneError(f"{where}[{i}]: expected a number, got {_describe(x)}")
        if not math.isfinite(x):
            raise SceneError(f"{where}[{i}]: expected a finite number, got {x!r}")
    return np.array(value, dtype=np.float64)


def _describe(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return f"a list of length {len(value)}"
    if isinstance(value, Mapping):
        return "an object"
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) < 40 else text[:37] + '...'}"


def _fmt(v: FloatArray) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"
