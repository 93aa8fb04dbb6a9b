"""Exact geometry for the benchmark scenes: rounded points, exact angles, scene assembly.

The builders of :mod:`amp_gym.bench.builders` make scene files from these pieces, so that
degenerate structure (coplanar contacts, parallel or opposite normals, contacts shared by
two faces) is exact rather than float noise: points are rounded to 1e-12 m, the cosine and
sine of an angle keep the square's symmetries bit for bit, and a scene is validated, written
out with its normalized normals and explicit tangents, cleared of ``-0.0`` and validated
again. Frames and units as DESIGN.md fixes them: object frame, metres, kg; normals from the
environment (or the fingertip) into the object.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import Any, TypeAlias

import numpy as np

from amp_gym.errors import InvalidOption
from amp_gym.scene import STANDARD_GRAVITY, Scene, scene_from_dict, scene_to_dict

__all__ = [
    "ContactDict",
    "FacePoint",
    "assemble_scene",
    "axis_vector",
    "box_face",
    "box_finger",
    "contact",
    "finger",
    "lift",
    "on_circle",
    "parse_face",
    "ring",
    "rounded",
    "slope_gravity",
    "tilted_gravity",
    "unit_angle",
]

#: A fingertip placed on a box face: ``(face, *fractions)``, e.g. ``("+z", 0.0, 0.5)``.
#: ``face`` is a sign and an axis letter; the fractions (one per other axis, in x, y, z
#: order, each in [-1, 1]) scale the face's half extents, so ``("+z", 0, 0)`` is the centre
#: of the top face and ``("-x", 0.0, 0.5)`` is on the -x face, half-way up.
FacePoint: TypeAlias = tuple[Any, ...]


_DECIMALS = 12  # coordinates are rounded to 1e-12 m so that e.g. 0.05 - 0.02 stays 0.03
_AXES = "xyz"
_FINGER_MU = 0.8  # rubber fingertip
_FINGER_MAX_FORCE = 30.0  # N, a firm fingertip press

ContactDict: TypeAlias = dict[str, Any]  # one entry of a scene file's contact list


def rounded(x: float) -> float:
    """Round a length to ``_DECIMALS`` places (``+ 0.0`` turns ``-0.0`` into ``0.0``)."""
    return round(float(x), _DECIMALS) + 0.0


def _point(p: Sequence[float] | np.ndarray) -> list[float]:
    return [rounded(x) for x in p]


def _direction(u: Sequence[float] | np.ndarray) -> list[float]:
    """A direction, kept at full precision (the loader normalizes it), without ``-0.0``."""
    return [float(x) + 0.0 for x in u]


def contact(
    point: Sequence[float] | np.ndarray,
    normal: Sequence[float] | np.ndarray,
    *,
    mu: float,
    tangent: Sequence[float] | None = None,
) -> ContactDict:
    """A scene-file contact; without ``tangent`` the loader derives DESIGN.md's default."""
    out: ContactDict = {"point": _point(point), "normal": _direction(normal), "mu": mu}
    if tangent is not None:
        out["tangent"] = _direction(tangent)
    return out


def finger(
    point: Sequence[float] | np.ndarray, normal: Sequence[float] | np.ndarray
) -> ContactDict:
    """A fingertip contact; ``normal`` points from the fingertip into the object."""
    out = contact(point, normal, mu=_FINGER_MU)
    out["max_normal_force"] = _FINGER_MAX_FORCE
    return out


def assemble_scene(
    name: str,
    contacts: list[ContactDict],
    hands: list[ContactDict],
    mass: float,
    gravity: Sequence[float],
) -> Scene:
    """Assemble and validate a scene in the object frame (``com`` at the origin).

    The result is canonical: validated once, written out with its normalized normals and
    explicit tangents, cleared of ``-0.0`` (which the loader's cross products produce),
    and validated again, so its file reads ``0.0`` where a coordinate is zero.
    """
    dim = len(gravity)
    data: dict[str, Any] = {"name": name, "dim": dim}
    if dim == 3:
        data["k"] = 2
    data.update(
        contacts=contacts,
        hand_contacts=hands,
        mass=mass,
        com=[0.0] * dim,
        gravity=_direction(gravity),
    )
    return scene_from_dict(_no_negative_zero(scene_to_dict(scene_from_dict(data))))


def _no_negative_zero(value: Any) -> Any:
    if isinstance(value, float):
        return value + 0.0
    if isinstance(value, list):
        return [_no_negative_zero(v) for v in value]
    if isinstance(value, dict):
        return {key: _no_negative_zero(v) for key, v in value.items()}
    return value


def unit_angle(angle_deg: float) -> tuple[float, float]:
    """``(cos, sin)`` of an angle in degrees, exact under the symmetries of the square.

    The angle is reduced to ``[0°, 45°]`` and the result reflected and rotated back, so
    ``unit_angle(a + 90)`` is exactly ``unit_angle(a)`` turned by 90° (opposite ring contacts have
    exactly opposite normals); cos 90° is 0, sin 30° is 0.5 and cos 45° = sin 45°.
    """
    quadrant, rest = divmod(float(angle_deg) % 360.0, 90.0)
    if rest == 45.0:
        c = s = math.sqrt(0.5)
    elif rest < 45.0:
        c, s = math.cos(math.radians(rest)), math.sin(math.radians(rest))
    else:  # cos(rest) = sin(90° - rest): evaluate at the reflected angle, below 45°
        s, c = math.cos(math.radians(90.0 - rest)), math.sin(math.radians(90.0 - rest))
    c, s = _snap_half(c), _snap_half(s)
    for _ in range(int(quadrant)):
        c, s = -s + 0.0, c  # turn by 90° (+ 0.0: no -0.0)
    return c, s


def _snap_half(x: float) -> float:
    """``sin 30°`` is 0.49999999999999994 in floating point; make it 0.5."""
    return 0.5 if abs(x - 0.5) <= 4 * sys.float_info.epsilon else x


def tilted_gravity(angle_deg: float) -> list[float]:
    """Gravity, shape (3,), in the frame of an object rotated by ``angle_deg`` about world y.

    The world's down ``[0, 0, -g]`` seen from a frame ``R = Ry(angle)`` is
    ``R^T [0, 0, -g] = [g sin, 0, -g cos]``.
    """
    c, s = unit_angle(angle_deg)
    return [STANDARD_GRAVITY * s, 0.0, -STANDARD_GRAVITY * c]


def slope_gravity(slope_deg: float, dim: int) -> list[float]:
    """Gravity in the frame of an object on a slope rising along +x (downhill is -x)."""
    if dim == 2:
        if slope_deg:
            raise InvalidOption(f"slope_deg: planar scenes have no slope, got {slope_deg}")
        return [0.0, -STANDARD_GRAVITY]
    return tilted_gravity(-slope_deg)


def parse_face(face: str, dim: int) -> tuple[int, int]:
    """``"-z"`` -> ``(sign, axis)`` = ``(-1, 2)``."""
    axes = _AXES[:dim]
    if len(face) != 2 or face[0] not in "+-" or face[1] not in axes:
        raise InvalidOption(
            f'face: expected a sign and an axis letter of "{axes}", e.g. "-{axes[-1]}", '
            f"got {face!r}"
        )
    return (1 if face[0] == "+" else -1), axes.index(face[1])


def axis_vector(axis: int, sign: int, dim: int) -> list[float]:
    """``sign * e_axis``, shape (dim,): e.g. ``axis_vector(2, -1, 3)`` is ``[0, 0, -1]``."""
    v = [0.0] * dim
    v[axis] = float(sign)
    return v


def box_face(half: Sequence[float], face: str, n_grid: int, mu: float) -> list[ContactDict]:
    """Contacts on a grid over one face of a box, normals into the box.

    Args:
        half: Half extents, shape (dim,), object frame (m).
        face: Sign and axis letter of the face's outward normal, e.g. ``"-z"``.
        n_grid: Points per in-face axis, corners included.
        mu: Friction coefficient.

    Returns:
        ``n_grid ** (dim - 1)`` contacts, the in-face axes varying in x, y, z order (the
        last fastest), each with normal ``-sign * e_axis`` (the plane pushes inward).
    """
    dim = len(half)
    sign, axis = parse_face(face, dim)
    others = [a for a in range(dim) if a != axis]
    ticks = [np.linspace(-half[a], half[a], n_grid) for a in others]
    normal = axis_vector(axis, -sign, dim)
    contacts = []
    for values in np.stack(np.meshgrid(*ticks, indexing="ij"), axis=-1).reshape(-1, dim - 1):
        point = [0.0] * dim
        point[axis] = sign * half[axis]
        for a, x in zip(others, values, strict=True):
            point[a] = float(x)
        contacts.append(contact(point, normal, mu=mu))
    return contacts


def box_finger(half: Sequence[float], hand: FacePoint) -> ContactDict:
    """A fingertip on a box face (see :data:`FacePoint`), pressing into the box."""
    face, *fractions = hand
    dim = len(half)
    sign, axis = parse_face(face, dim)
    others = [a for a in range(dim) if a != axis]
    if len(fractions) != len(others) or any(abs(f) > 1.0 for f in fractions):
        raise InvalidOption(
            f"hands: expected {face!r} and {len(others)} fractions in [-1, 1], got {hand!r}"
        )
    point = [0.0] * dim
    point[axis] = sign * half[axis]
    for a, f in zip(others, fractions, strict=True):
        point[a] = f * half[a]
    return finger(point, axis_vector(axis, -sign, dim))


def on_circle(
    radius: float, azimuth: tuple[float, float], normal_dir: tuple[float, float]
) -> tuple[list[float], list[float], list[float]]:
    """Point, normal and azimuthal tangent at one azimuth of a horizontal circle at z = 0.

    Args:
        radius: Circle radius (m).
        azimuth: ``(cos φ, sin φ)`` of the azimuth from +x.
        normal_dir: ``(inward, up)`` components of the normal: ``(1, 0)`` points at the
            axis, ``(0, 1)`` is ``+z``, ``(sin β, cos β)`` is tilted by β from ``+z``.

    Returns:
        Point ``(r cos φ, r sin φ, 0)``, normal ``(-in cos φ, -in sin φ, up)`` and tangent
        ``(-sin φ, cos φ, 0)``, each shape (3,).
    """
    c, s = azimuth
    inward, up = normal_dir
    return [radius * c, radius * s, 0.0], [-inward * c, -inward * s, up], [-s, c, 0.0]


def lift(point: list[float], z: float) -> list[float]:
    """The point ``(x, y, 0)`` of :func:`on_circle` moved to height ``z``, shape (3,)."""
    return [point[0], point[1], z]


def ring(
    radius: float, z: float, n: int, normal_dir: tuple[float, float], *, mu: float
) -> list[ContactDict]:
    """``n`` evenly spaced contacts on a horizontal circle (the first at azimuth 0).

    Normals follow ``normal_dir`` (see :func:`on_circle`). Contacts whose normal is the
    axis ``+z`` share DESIGN.md's default tangent, as contacts on one flat surface do;
    the others get the azimuthal tangent, so the ring's friction pyramids are symmetric.
    """
    contacts = []
    for i in range(n):
        point, normal, tangent = on_circle(radius, unit_angle(360.0 * i / n), normal_dir)
        axial = normal_dir[0] == 0.0
        contacts.append(contact(lift(point, z), normal, mu=mu, tangent=None if axial else tangent))
    return contacts
