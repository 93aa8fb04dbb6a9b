"""Fingertip placements generated from the object's geometry (object frame), and the free ones.

A placement is one fingertip point or two opposite ones, each with its normal into the
object; :func:`candidate_placements` generates them by kind (face centre, face edge, face
corner, edge, grasp, pinch) from the shape's geometry with size-independent names, and
:func:`free_placements` drops those whose fingertip would start inside the environment
(docs/simulation.md#sim-placements).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from amp_gym.errors import InvalidOption
from amp_gym.scene import HandContact, make_contacts
from amp_gym.sim.geometry import (
    AXIS_LABELS,
    CylinderGeometry,
    EnvironmentBox,
    Face,
    PrismGeometry,
)
from amp_gym.sim.specs import ObjectSpec
from amp_gym.sim.transforms import transform_points
from amp_gym.types import FloatArray

__all__ = [
    "KINDS",
    "NEAR_EDGE",
    "PLACEMENT_CLEARANCE",
    "SIDE_FACES",
    "Placement",
    "PlacementGroup",
    "candidate_placements",
    "free_placements",
    "join_labels",
]

#: The kinds of placement, in generation order.
KINDS = ("face-centre", "face-edge", "face-corner", "edge", "grasp", "pinch")
#: The labels of a box's four side faces (and the cylinder's four axis-facing side patches).
SIDE_FACES = ("+x", "-x", "+y", "-y")
#: An off-centre point lies this fraction of the way from the face centre to the edge's
#: midpoint (or the corner), so a quarter of the half-extent from the edge.
NEAR_EDGE = 0.75
#: A fingertip sphere must keep this gap (m) from every environment body to start there.
PLACEMENT_CLEARANCE = 1e-3
_CYLINDER_PATCHES = 8  # azimuths of the cylinder's side patches (every 45°)
#: Geometric decisions of the generator: points closer than this (m) coincide, unit-vector
#: components smaller than this are zero, faces with ``cos + 1`` below it are opposite, and
#: an antipode must lie this far (m) inside the opposite face's polygon.
_GEOMETRY_TOL = 1e-9
_CACHE_SIZE = 64  # object specs whose placements are kept (a spec is frozen, so hashable)
#: Stacking every placement's fingertip centres changes their coordinates by round-off
#: (~1e-17 m); a clearance margin closer than this to 0 (m) is decided one placement at a
#: time, as each placement alone gives it.
_ROUNDOFF_GUARD = 1e-9
_HAND_CACHE_SIZE = 4  # (friction, force limit) combinations whose hand contacts a placement keeps
_STACKED_KEPT = 8  # (placements, radii) whose stacked fingertip centres free_placements keeps
#: free_placements' stacked layouts: (placements, radii) -> (per_n, r, local, ends).
_STACKED: dict[
    tuple[Any, ...], tuple[dict[int, FloatArray], FloatArray, FloatArray, list[int]]
] = {}


@dataclass(frozen=True, eq=False)
class Placement:
    """Where the fingertips touch the object.

    Attributes:
        name: Placement name (module docstring), unique per shape and the same for every
            size of it.
        points: Contact points on the object surface, shape (n_fingers, 3), object
            frame (m); row i is fingertip i's.
        normals: Unit normals, shape (n_fingers, 3), object frame, from the fingertip
            into the object.
        kind: One of :data:`KINDS`.
        face: Label of finger 0's face (``"+x"``), or of both faces for an ``edge``
            (``"+x+z"``).
        toward: For off-centre kinds (``face-edge``, ``face-corner``, ``pinch``), the
            label of the edge's other face or the corner's two other faces (``"+z"``,
            ``"+y+z"``); ``""`` for the others.
    """

    name: str
    points: FloatArray
    normals: FloatArray
    kind: str
    face: str
    toward: str = ""
    _hands: dict[
        tuple[tuple[float, ...], tuple[float | None, ...], tuple[float, ...]],
        tuple[HandContact, ...],
    ] = field(init=False, repr=False, default_factory=dict)

    @property
    def n_fingers(self) -> int:
        """Number of fingertips the placement uses (1 or 2)."""
        return int(self.points.shape[0])

    def fingertip_centres(
        self, radii: float | Sequence[float] | FloatArray, standoff: float = 0.0
    ) -> FloatArray:
        """Centres of the fingertip spheres touching (or ``standoff`` away from) the points.

        Args:
            radii: Fingertip radius (m), one for all or one per finger.
            standoff: Extra distance (m) along the outward normal (> 0: not yet touching).

        Returns:
            Shape (n_fingers, 3), object frame (m).
        """
        r = _per_finger(radii, self.n_fingers, "radii")
        return self.points - (r + standoff)[:, None] * self.normals

    def hand_contacts(
        self,
        mu: float | Sequence[float],
        max_normal_force: float | Sequence[float] | None = None,
        torsional_friction: float | Sequence[float] = 0.0,
    ) -> tuple[HandContact, ...]:
        """The placement as AMP hand contacts (as ``scene_from_dict`` would make them).

        The contacts are fixed in the object frame, so the last few combinations of
        friction and force limits are kept and returned again (their arrays are read-only).

        Args:
            mu: Friction coefficient of each fingertip-object contact (one or per finger).
            max_normal_force: Bound on each normal force (N), one or per finger, or None.
            torsional_friction: Soft-finger ``γ`` of each contact (m), one or per finger.

        Returns:
            One :class:`~amp_gym.scene.HandContact` per finger, object frame.
        """
        n = self.n_fingers
        mus = _finger_values(mu, n, "mu")
        forces = (
            (None,) * n
            if max_normal_force is None
            else _finger_values(max_normal_force, n, "max_normal_force")
        )
        gammas = _finger_values(torsional_friction, n, "torsional_friction")
        key = (mus, forces, gammas)
        hands = self._hands.get(key)
        if hands is None:
            hands = make_contacts(
                self.points,
                self.normals,
                mus,
                max_normal_force=forces,
                torsional_friction=gammas,
                hand=True,
            )
            for h in hands:
                for array in (h.point, h.normal, h.tangent):
                    array.setflags(write=False)
            if len(self._hands) >= _HAND_CACHE_SIZE:
                del self._hands[next(iter(self._hands))]
            self._hands[key] = hands
        return hands


@dataclass(frozen=True)
class PlacementGroup:
    """A task's choice of placements by kind and face (never by coordinates).

    A placement belongs to the group when its kind is one of ``kinds``, its face one of
    ``faces`` (None: any) and, for the off-centre kinds, its ``toward`` one of ``toward``
    (None: any). Membership is by name and kind only, so it is the same for every size
    of a shape: a slot built on a group keeps its meaning across resets.

    Attributes:
        name: Group name (the first half of a slot name, ``"<group>/<motion>"``).
        kinds: Kinds of :data:`KINDS`.
        faces: Face labels (``Placement.face``), or None for every face.
        toward: Offset labels (``Placement.toward``) of the off-centre members, or None.

    Raises:
        InvalidOption: An empty name or kinds, or a kind not in :data:`KINDS`.
    """

    name: str
    kinds: tuple[str, ...]
    faces: tuple[str, ...] | None = None
    toward: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if not self.name or "/" in self.name:
            raise InvalidOption(
                f"PlacementGroup.name: expected a name without '/', got {self.name!r}"
            )
        unknown = [k for k in self.kinds if k not in KINDS]
        if not self.kinds or unknown:
            raise InvalidOption(
                f"PlacementGroup.kinds ({self.name}): expected kinds of {', '.join(KINDS)}, "
                f"got {self.kinds!r}"
            )

    def contains(self, placement: Placement) -> bool:
        """Whether ``placement`` is a member."""
        if placement.kind not in self.kinds:
            return False
        if self.faces is not None and placement.face not in self.faces:
            return False
        return not (
            self.toward is not None and placement.toward and placement.toward not in self.toward
        )

    def select(self, placements: Sequence[Placement]) -> tuple[Placement, ...]:
        """The members among ``placements``, in their order."""
        return tuple(p for p in placements if self.contains(p))


@functools.lru_cache(maxsize=_CACHE_SIZE)
def candidate_placements(spec: ObjectSpec) -> tuple[Placement, ...]:
    """Every placement generated from an object's geometry (module docstring).

    Generated once per spec (memoized); the arrays of the placements are read-only.

    Args:
        spec: The object (shape and size decide the points).

    Returns:
        The placements, object frame, in a fixed order for the shape: by kind as in
        :data:`KINDS`, then by face. The names (and their order) are the same for every
        size of a shape; box, book, block and rhomboid share them.
    """
    geometry = spec.geometry()
    if isinstance(geometry, CylinderGeometry):
        patches, edges = _cylinder_patches(geometry)
    elif isinstance(geometry, PrismGeometry):
        patches, edges = _prism_patches(geometry)
    else:  # pragma: no cover - every shape is a prism or a cylinder
        raise InvalidOption(f"object.shape: no placements for {spec.shape!r}")
    singles: list[Placement] = []
    pairs: list[Placement] = []
    for patch in patches:
        for kind, toward, point in patch.points:
            name = f"face{patch.label}" + (f"@{toward}" if toward else "")
            single = Placement(
                name, point[None, :], -patch.normal[None, :], kind, patch.label, toward
            )
            singles.append(single)
            if patch.antipode is None:
                continue
            other = patch.antipode(point)
            if other is None:
                continue
            pair_kind = "grasp" if kind == "face-centre" else "pinch"
            pair_name = f"grasp{patch.label}" if not toward else f"pinch{patch.label}@{toward}"
            pairs.append(
                Placement(
                    pair_name,
                    np.array([point, other]),
                    np.array([-patch.normal, patch.normal]),
                    pair_kind,
                    patch.label,
                    toward,
                )
            )
    out = sorted([*singles, *edges, *pairs], key=lambda p: KINDS.index(p.kind))  # stable
    for placement in out:
        placement.points.setflags(write=False)
        placement.normals.setflags(write=False)
    return tuple(out)


def free_placements(
    placements: Sequence[Placement],
    object_position: FloatArray,
    object_quaternion: FloatArray,
    boxes: Sequence[EnvironmentBox],
    radii: float | Sequence[float],
    clearance: float = PLACEMENT_CLEARANCE,
) -> tuple[Placement, ...]:
    """The placements whose fingertip spheres start clear of the environment.

    Args:
        placements: Candidates, object frame.
        object_position: Object origin, shape (3,), world frame (m).
        object_quaternion: Object orientation, shape (4,), xyzw, world frame.
        boxes: The fixed environment bodies.
        radii: Fingertip radius (m), one for all or one per fingertip (finger i of a
            placement is fingertip i).
        clearance: Required gap (m) between each sphere and every box.

    Returns:
        The free placements, in the given order.
    """
    if not placements:
        return ()
    per_n, r, local, ends = _stacked(placements, radii)
    centres = transform_points(local, object_position, object_quaternion)
    margins = np.array([box.signed_distance(centres) for box in boxes]).reshape(-1, len(r))
    margins = margins - (r + clearance)
    rows_clear = np.all(margins >= 0.0, axis=0).tolist()
    rows_close = np.any(np.abs(margins) <= _ROUNDOFF_GUARD, axis=0).tolist()
    kept = []
    for placement, end in zip(placements, ends, strict=True):
        n = placement.n_fingers
        rows = slice(end - n, end)
        if any(rows_close[rows]):
            # ... and where a margin is within round-off of 0, the placement's own centres
            # decide, as one placement at a time computes them
            centres_p = transform_points(
                placement.fingertip_centres(per_n[n]), object_position, object_quaternion
            )
            clear = all(
                bool(np.all(box.signed_distance(centres_p) >= per_n[n] + clearance))
                for box in boxes
            )
        else:
            clear = all(rows_clear[rows])
        if clear:
            kept.append(placement)
    return tuple(kept)


def _stacked(
    placements: Sequence[Placement], radii: float | Sequence[float]
) -> tuple[dict[int, FloatArray], FloatArray, FloatArray, list[int]]:
    """Every fingertip centre of the placements at once, object frame, kept per input.

    Returns:
        ``(per_n, r, local, ends)``: the radii per finger count, each centre's radius,
        shape (m,), the centres (each placement's ``fingertip_centres``, stacked), shape
        (m, 3), and where each placement's rows end. Arrays shared: read only.
    """
    radii_key = (
        (radii,) if isinstance(radii, float) else tuple(np.asarray(radii, dtype=float).ravel())
    )
    key = (tuple(placements), radii_key)
    stacked = _STACKED.get(key)
    if stacked is None:
        per_n = {n: _per_finger(radii, n, "radii") for n in {p.n_fingers for p in placements}}
        r = np.concatenate([per_n[p.n_fingers] for p in placements])
        local = np.vstack([p.points for p in placements]) - r[:, None] * np.vstack(
            [p.normals for p in placements]
        )
        ends = np.cumsum([p.n_fingers for p in placements]).tolist()
        if len(_STACKED) >= _STACKED_KEPT:
            _STACKED.clear()
        stacked = _STACKED[key] = (per_n, r, local, ends)
    return stacked


def join_labels(labels: Sequence[str]) -> str:
    """Face labels joined in axis order (x, y, z): ``["+z", "-x"]`` -> ``"-x+z"``."""
    return "".join(sorted(labels, key=lambda s: "xyz".index(s[-1])))


# --------------------------------------------------------------------------- helpers


@dataclass(frozen=True, eq=False)
class _Patch:
    """A flat face (or a cylinder side patch) and its single-finger points.

    ``points``: ``(kind, toward, point)``; ``antipode``: the point opposite a point of
    the patch along its normal, or None when it misses the opposite face -- set only on
    the first patch of each opposite pair.
    """

    label: str
    normal: FloatArray  # outward unit normal, body frame
    points: tuple[tuple[str, str, FloatArray], ...]
    antipode: Callable[[FloatArray], FloatArray | None] | None


def _prism_patches(geometry: PrismGeometry) -> tuple[list[_Patch], list[Placement]]:
    faces, labels = geometry.faces, geometry.face_labels
    neighbours: dict[int, list[tuple[int, FloatArray]]] = {k: [] for k in range(len(faces))}
    for edge in geometry.edges:
        a, b = edge.faces
        neighbours[a].append((b, edge.points))
        neighbours[b].append((a, edge.points))
    patches = []
    for k, face in enumerate(faces):
        centre = face.centre
        points: list[tuple[str, str, FloatArray]] = [("face-centre", "", centre)]
        edge_points = sorted(neighbours[k], key=lambda nb: AXIS_LABELS.index(labels[nb[0]]))
        for j, ends in edge_points:
            points.append(
                ("face-edge", labels[j], centre + NEAR_EDGE * (ends.mean(axis=0) - centre))
            )
        corners = []
        for vertex in face.vertices:
            others = [labels[j] for j, ends in neighbours[k] if _has_point(ends, vertex)]
            corners.append((join_labels(others), vertex))
        for toward, vertex in sorted(corners, key=lambda c: _label_key(c[0])):
            points.append(("face-corner", toward, centre + NEAR_EDGE * (vertex - centre)))
        opposite = [
            j
            for j, other in enumerate(faces)
            if abs(float(other.normal @ face.normal) + 1.0) < _GEOMETRY_TOL
        ]
        antipode = None
        if opposite and labels[k].startswith("+"):
            antipode = _plane_antipode(face.normal, faces[opposite[0]])
        patches.append(_Patch(labels[k], face.normal, tuple(points), antipode))
    patches.sort(key=lambda p: _label_key(p.label))
    edges = []
    for edge in geometry.edges:
        a, b = edge.faces
        label = join_labels([labels[a], labels[b]])
        normal = faces[a].normal + faces[b].normal
        normal = -normal / np.linalg.norm(normal)
        edges.append(
            Placement(
                f"edge{label}", edge.points.mean(axis=0)[None, :], normal[None, :], "edge", label
            )
        )
    edges.sort(key=lambda p: _label_key(p.face))
    return patches, edges


def _cylinder_patches(geometry: CylinderGeometry) -> tuple[list[_Patch], list[Placement]]:
    r, h = geometry.radius, geometry.half_height
    azimuths = [2.0 * math.pi * k / _CYLINDER_PATCHES for k in range(_CYLINDER_PATCHES)]
    radial = [np.array([math.cos(a), math.sin(a), 0.0]) for a in azimuths]
    radial = [np.where(np.abs(u) < _GEOMETRY_TOL, 0.0, u) for u in radial]
    names = [_azimuth_label(u) for u in radial]
    patches = []
    for k, (u, label) in enumerate(zip(radial, names, strict=True)):
        points = (
            ("face-centre", "", r * u),
            ("face-edge", "+z", r * u + [0.0, 0.0, NEAR_EDGE * h]),
            ("face-edge", "-z", r * u - [0.0, 0.0, NEAR_EDGE * h]),
        )
        antipode = _across_axis if k < _CYLINDER_PATCHES // 2 else None
        patches.append(_Patch(label, u, points, antipode))
    for sign, label in ((1.0, "+z"), (-1.0, "-z")):
        centre = np.array([0.0, 0.0, sign * h])
        cap_points = [("face-centre", "", centre)]
        cap_points += [
            ("face-edge", name, centre + NEAR_EDGE * r * u)
            for u, name in zip(radial, names, strict=True)
        ]
        antipode = _across_caps if sign > 0 else None
        patches.append(_Patch(label, np.array([0.0, 0.0, sign]), tuple(cap_points), antipode))
    edges = []
    for sign, cap in ((1.0, "+z"), (-1.0, "-z")):
        for u, name in zip(radial, names, strict=True):
            normal = -(u + [0.0, 0.0, sign]) / math.sqrt(2.0)
            point = r * u + [0.0, 0.0, sign * h]
            label = name + cap
            edges.append(Placement(f"edge{label}", point[None, :], normal[None, :], "edge", label))
    return patches, edges


def _across_axis(p: FloatArray) -> FloatArray:
    """The cylinder: the point opposite a side point (through the axis, same height)."""
    return np.array([-p[0], -p[1], p[2]])


def _across_caps(p: FloatArray) -> FloatArray:
    """The cylinder: the point of the bottom cap under a top-cap point."""
    return np.array([p[0], p[1], -p[2]])


def _plane_antipode(
    normal: FloatArray, opposite: Face
) -> Callable[[FloatArray], FloatArray | None]:
    """Ray from a point along ``-normal`` to the opposite face; None if it misses it."""
    offset = float(opposite.vertices[0] @ opposite.normal)
    ring = opposite.vertices
    sides = np.roll(ring, -1, axis=0) - ring

    def antipode(p: FloatArray) -> FloatArray | None:
        t = offset + float(p @ normal)  # opposite.normal == -normal
        q = p - t * normal
        # inside: left of every counter-clockwise side (about the outward normal)
        cross = np.cross(sides, q - ring) @ opposite.normal
        return q if bool(np.all(cross > _GEOMETRY_TOL * np.linalg.norm(sides, axis=1))) else None

    return antipode


def _azimuth_label(u: FloatArray) -> str:
    parts = [
        f"{'+' if c > 0 else '-'}{axis}" for c, axis in zip(u[:2], "xy", strict=True) if c != 0
    ]
    return join_labels(parts)


def _label_key(label: str) -> tuple[int, ...]:
    """Order labels like ``"+x"``, ``"-x+y"``: by their parts' positions in AXIS_LABELS."""
    parts = [label[i : i + 2] for i in range(0, len(label), 2)]
    return (len(parts), *(AXIS_LABELS.index(p) for p in parts))


def _has_point(points: FloatArray, x: FloatArray) -> bool:
    return bool(np.any(np.all(np.abs(points - x) < _GEOMETRY_TOL, axis=1)))


def _finger_values(value: float | Sequence[float], n: int, where: str) -> tuple[float, ...]:
    """:func:`_per_finger` as a tuple of floats (quickly for a list of n floats)."""
    if (
        isinstance(value, (list, tuple))
        and len(value) == n
        and all(isinstance(v, float) and math.isfinite(v) for v in value)
    ):
        return tuple(value)
    return tuple(_per_finger(value, n, where).tolist())


def _per_finger(value: float | Sequence[float] | FloatArray, n: int, where: str) -> FloatArray:
    if isinstance(value, float) and math.isfinite(value):  # the common case, quickly
        return np.full(n, value)
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    if arr.shape == (1,):
        arr = np.repeat(arr, n)
    if arr.shape[0] < n or arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise InvalidOption(f"{where}: expected one finite number or {n} of them, got {value!r}")
    return arr[:n]
