"""Convex geometry of the simulated bodies: prisms, cylinders, faces, support features, inertia.

Every body the world builds is convex and described here in its own *body frame* (origin
at the centroid, which is the centre of mass for uniform density): boxes, the tall block
and the book are rectangular prisms, the rhomboid is a prism over a parallelogram in the
body's x-z plane, the bottle is a cylinder along the body z axis. The same description
generates the URDF (:mod:`amp_gym.sim.urdf`), turns PyBullet's contact manifold into
contact polygons (:mod:`amp_gym.sim.contacts`) and places fingertips
(:mod:`amp_gym.sim.placements`), so the three cannot disagree about a shape.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np

from amp_gym.sim.transforms import rotation_matrix
from amp_gym.types import FloatArray

__all__ = [
    "AXIS_LABELS",
    "Edge",
    "Face",
    "Feature",
    "Geometry",
    "EnvironmentBox",
    "PrismGeometry",
    "CylinderGeometry",
    "box_geometry",
    "rhomboid_geometry",
    "axis_labels",
]

#: Number of vertices of the regular polygon that stands for a cylinder's flat cap in
#: contact polygons; one vertex lies on the body +x axis, so a pivot about the +x or -x
#: rim point is a vertex.
DISK_POINTS = 6

FeatureKind = Literal["point", "segment", "face"]

#: The six body-frame axis directions that name faces, in naming order.
AXIS_LABELS = ("+x", "-x", "+y", "-y", "+z", "-z")
_SUPPORTS_KEPT = 16  # support answers kept per geometry (cleared when full)
_AXIS_DIRECTIONS = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64
)


@dataclass(frozen=True, eq=False)
class Face:
    """A flat face of a convex body.

    Attributes:
        vertices: Polygon corners, shape (m, 3), body frame (m), counter-clockwise about
            ``normal`` (right-hand rule).
        normal: Outward unit normal, shape (3,), body frame.
    """

    vertices: FloatArray
    normal: FloatArray

    @property
    def centre(self) -> FloatArray:
        """Mean of the corners, shape (3,), body frame (m); the centroid for the shapes here."""
        return self.vertices.mean(axis=0)


@dataclass(frozen=True, eq=False)
class Edge:
    """An edge of a convex polyhedron: where two flat faces meet.

    Attributes:
        faces: Indices of the two faces into ``geometry.faces``, in increasing order.
        points: The two end points, shape (2, 3), body frame (m).
    """

    faces: tuple[int, int]
    points: FloatArray


@dataclass(frozen=True, eq=False)
class Feature:
    """The part of a body that is extreme in a direction (its support set, with a tolerance).

    Attributes:
        kind: ``"point"`` (one vertex or rim point), ``"segment"`` (an edge or a
            cylinder's side line) or ``"face"`` (a flat face).
        points: Shape (1, 3), (2, 3) or (m, 3), body frame (m); a face's corners are
            counter-clockwise about its outward normal.
        normal: Outward unit normal of a face, shape (3,), body frame; ``None`` otherwise.
    """

    kind: FeatureKind
    points: FloatArray
    normal: FloatArray | None = None


class Geometry:
    """Base of the convex body descriptions; subclasses fill the attributes below.

    Attributes:
        faces: The flat faces.
        extents: Full size of the axis-aligned bounding box, shape (3,), body frame (m).
    """

    faces: tuple[Face, ...]
    extents: FloatArray

    @cached_property
    def face_edges(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The faces' corners and edges, stacked (computed once; the geometry is fixed).

        Returns:
            ``(vertices, starts, ends)``: every face's corners in face order, shape
            (n_v, 3), and each face's edges from each corner to the next, shape (n_v, 3)
            twice, body frame (m).
        """
        polygons = [face.vertices for face in self.faces]
        V = np.vstack(polygons)
        B = np.vstack([np.concatenate([poly[1:], poly[:1]]) for poly in polygons])
        for array in (V, B):
            array.setflags(write=False)
        return V, V, B

    @property
    def half_height(self) -> float:
        """Distance (m) from the origin down to the lowest point (the body rests on z = -h)."""
        return float(-self.support(np.array([0.0, 0.0, -1.0]), 0.0).points[:, 2].max())

    def support(self, direction: FloatArray, tol: float) -> Feature:
        """The feature of points extreme along ``direction``.

        The last answers are kept by the exact bytes of ``direction`` and ``tol`` (the
        contact read-out asks each body twice along the same normal); the feature
        returned is shared: read it only.

        Args:
            direction: Shape (3,), body frame; need not be unit length.
            tol: A point belongs to the feature when its coordinate along the unit
                direction is within ``tol`` (m, absolute) of the maximum.

        Returns:
            The point, segment or face extreme along ``direction``.
        """
        key = (np.asarray(direction, dtype=np.float64).tobytes(), float(tol))
        kept: dict[tuple[bytes, float], Feature] | None = self.__dict__.get("_supports")
        if kept is None:
            kept = self.__dict__["_supports"] = {}
        feature = kept.get(key)
        if feature is None:
            if len(kept) >= _SUPPORTS_KEPT:
                kept.clear()
            feature = kept[key] = self._support(direction, tol)
        return feature

    def _support(self, direction: FloatArray, tol: float) -> Feature:
        """:meth:`support` without the memo (each subclass's own)."""
        raise NotImplementedError

    def inertia(self, mass: float) -> FloatArray:
        """Inertia tensor about the centroid for uniform density.

        Args:
            mass: Body mass (kg).

        Returns:
            Shape (3, 3), body frame axes (kg m^2).
        """
        raise NotImplementedError


class PrismGeometry(Geometry):
    """A right prism: a convex polygon in the body x-z plane extruded along the body y axis.

    Args:
        profile: Polygon corners, shape (n, 2), as ``(x, z)`` pairs (m), counter-clockwise
            with x to the right and z up; its area centroid must be the origin.
        half_depth: Half the extrusion length along y (m).

    Attributes:
        vertices: Shape (2n, 3), body frame (m): the profile at y = -half_depth, then at
            y = +half_depth.
        edges: The 3n edges, each between two faces.
        face_labels: One name per face, from :data:`AXIS_LABELS` for a quadrilateral
            profile (:func:`axis_labels`), else ``"f<k>"``.
    """

    def __init__(self, profile: FloatArray, half_depth: float) -> None:
        profile = np.asarray(profile, dtype=np.float64)
        self.profile = profile
        self.half_depth = float(half_depth)
        n = profile.shape[0]
        lo = np.column_stack([profile[:, 0], np.full(n, -half_depth), profile[:, 1]])
        hi = np.column_stack([profile[:, 0], np.full(n, half_depth), profile[:, 1]])
        self.vertices: FloatArray = np.vstack([lo, hi])  # shape (2n, 3): y = -hd then y = +hd
        faces: list[tuple[list[int], FloatArray]] = []
        for i in range(n):
            j = (i + 1) % n
            dx, dz = profile[j] - profile[i]
            normal = np.array([dz, 0.0, -dx]) / math.hypot(dx, dz)  # outward for a CCW profile
            faces.append(([i, j, n + j, n + i], normal))
        faces.append((list(range(n, 2 * n)), np.array([0.0, 1.0, 0.0])))
        faces.append((list(range(n)), np.array([0.0, -1.0, 0.0])))
        self._face_indices = tuple(_ccw_about(self.vertices, idx, nrm) for idx, nrm in faces)
        self._face_sets = tuple(frozenset(idx) for idx in self._face_indices)
        self.faces = tuple(
            Face(vertices=self.vertices[idx], normal=nrm)
            for idx, (_, nrm) in zip(self._face_indices, faces, strict=True)
        )
        self.extents = self.vertices.max(axis=0) - self.vertices.min(axis=0)
        self.edges = _edges(self.vertices, self._face_indices)
        self.face_labels = axis_labels(np.array([f.normal for f in self.faces]))

    def _support(self, direction: FloatArray, tol: float) -> Feature:
        """See :meth:`Geometry.support`."""
        d = _unit(direction)
        values = self.vertices @ d
        members = set(np.flatnonzero(values >= values.max() - tol).tolist())
        if len(members) >= 3:
            candidates = [
                (float(face.normal @ d), k)
                for k, (face, idx) in enumerate(zip(self.faces, self._face_sets, strict=True))
                if idx <= members
            ]
            if candidates:
                face = self.faces[max(candidates)[1]]
                return Feature("face", face.vertices, face.normal)
        points = self.vertices[sorted(members)]
        if len(points) == 1:
            return Feature("point", points)
        # Two or more points on one edge: keep its two ends.
        gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
        a, b = np.unravel_index(int(np.argmax(gaps)), gaps.shape)
        if gaps[a, b] <= 0.0:
            return Feature("point", points[:1])
        return Feature("segment", points[[a, b]])

    def inertia(self, mass: float) -> FloatArray:
        """See :meth:`Geometry.inertia`; exact for the polyhedron (tetrahedral decomposition)."""
        centre = self.vertices.mean(axis=0)  # inside a convex body: apex of the tetrahedra
        volume = 0.0
        second = np.zeros((3, 3))  # ∫ x x^T dV about the origin
        for idx in self._face_indices:
            a = self.vertices[idx[0]]
            for b_i, c_i in zip(idx[1:-1], idx[2:], strict=True):
                tet = np.array([centre, a, self.vertices[b_i], self.vertices[c_i]])
                v = abs(float(np.linalg.det(tet[1:] - tet[0]))) / 6.0
                s = tet.sum(axis=0)
                second += v / 20.0 * (tet.T @ tet + np.outer(s, s))
                volume += v
        covariance = second * (mass / volume)  # the centroid is the origin (profile centred)
        return np.trace(covariance) * np.eye(3) - covariance


class CylinderGeometry(Geometry):
    """A solid cylinder along the body z axis, centred at the origin.

    In contact polygons each flat cap is the regular :data:`DISK_POINTS`-gon inscribed in
    it; the curved side is handled exactly (a side line or a rim point).

    Args:
        radius: Radius (m).
        half_height: Half the length along z (m).
    """

    def __init__(self, radius: float, half_height: float) -> None:
        self.radius = float(radius)
        self._half_height = float(half_height)
        angles = 2.0 * math.pi * np.arange(DISK_POINTS) / DISK_POINTS
        ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
        top = np.column_stack([ring, np.full(DISK_POINTS, half_height)])
        bottom = np.column_stack([ring, np.full(DISK_POINTS, -half_height)])[::-1]
        self.faces = (
            Face(vertices=top, normal=np.array([0.0, 0.0, 1.0])),
            Face(vertices=bottom, normal=np.array([0.0, 0.0, -1.0])),
        )
        self.extents = np.array([2.0 * radius, 2.0 * radius, 2.0 * half_height])

    @property
    def half_height(self) -> float:
        """Half the cylinder's length (m)."""
        return self._half_height

    def _support(self, direction: FloatArray, tol: float) -> Feature:
        """See :meth:`Geometry.support`."""
        d = _unit(direction)
        radial = math.hypot(d[0], d[1])
        extreme = self._half_height * abs(d[2]) + self.radius * radial
        if d[2] != 0.0:
            cap = self.faces[0] if d[2] > 0.0 else self.faces[1]
            if float((cap.vertices @ d).min()) >= extreme - tol:
                return Feature("face", cap.vertices, cap.normal)
        rim = self.radius * np.array([d[0], d[1], 0.0]) / radial
        ends = np.array([rim + [0.0, 0.0, self._half_height], rim - [0.0, 0.0, self._half_height]])
        ends = ends[ends @ d >= extreme - tol]
        return Feature("segment" if len(ends) == 2 else "point", ends)

    def inertia(self, mass: float) -> FloatArray:
        """See :meth:`Geometry.inertia`."""
        r, h = self.radius, 2.0 * self._half_height
        side = mass * (3.0 * r * r + h * h) / 12.0
        return np.diag([side, side, mass * r * r / 2.0])


def box_geometry(size: FloatArray | Sequence[float]) -> PrismGeometry:
    """A rectangular box centred at the origin.

    Args:
        size: Full extents ``(x, y, z)``, shape (3,), body frame (m).
    """
    hx, hy, hz = (float(s) / 2.0 for s in size)
    profile = np.array([[-hx, -hz], [hx, -hz], [hx, hz], [-hx, hz]])
    return PrismGeometry(profile, hy)


def rhomboid_geometry(size: FloatArray, lean: float) -> PrismGeometry:
    """A prism over a parallelogram in the body x-z plane (bottom and top faces horizontal).

    Args:
        size: ``(width, depth, height)`` (m): width of the top and bottom faces along x,
            extrusion depth along y, height along z.
        lean: Angle (rad) by which the two side faces lean from vertical about the body y
            axis; the top face is shifted towards +x by ``height * tan(lean)``. A negative
            lean mirrors the prism.
    """
    w, depth, h = (float(s) for s in size)
    shift = h * math.tan(lean)
    profile = np.array(
        [
            [-w / 2 - shift / 2, -h / 2],
            [w / 2 - shift / 2, -h / 2],
            [w / 2 + shift / 2, h / 2],
            [-w / 2 + shift / 2, h / 2],
        ]
    )
    return PrismGeometry(profile, depth / 2.0)


def axis_labels(normals: FloatArray) -> tuple[str, ...]:
    """Name faces by the axis directions they face, one to one.

    Pairs (face, axis direction) are taken greedily by decreasing alignment, each face and
    each direction once, so a strongly leaning rhomboid side still gets ``"+x"`` when its
    top and bottom faces have taken ``"+z"`` and ``"-z"``. The names depend only on the
    directions of the normals, not on the body's size.

    Args:
        normals: Outward unit normals, shape (n_faces, 3), body frame.

    Returns:
        One label of :data:`AXIS_LABELS` per face when n_faces <= 6, else ``"f<k>"``
        (k = face index) for every face.
    """
    normals = np.reshape(np.asarray(normals, dtype=np.float64), (-1, 3))
    n = normals.shape[0]
    if n > len(AXIS_LABELS):
        return tuple(f"f{k}" for k in range(n))
    cosines = normals @ _AXIS_DIRECTIONS.T  # (n_faces, 6)
    order = sorted(
        ((float(-cosines[i, j]), i, j) for i in range(n) for j in range(len(AXIS_LABELS))),
    )
    labels: dict[int, str] = {}
    used: set[int] = set()
    for _, i, j in order:
        if i not in labels and j not in used:
            labels[i] = AXIS_LABELS[j]
            used.add(j)
    return tuple(labels[i] for i in range(n))


def _edges(vertices: FloatArray, face_indices: tuple[list[int], ...]) -> tuple[Edge, ...]:
    """The edges of a polyhedron given its faces' corner cycles (each edge in two faces)."""
    owner: dict[tuple[int, int], int] = {}
    found: list[Edge] = []
    for k, idx in enumerate(face_indices):
        for a, b in zip(idx, [*idx[1:], idx[0]], strict=True):
            key = (min(a, b), max(a, b))
            if key in owner:
                found.append(Edge(faces=(owner[key], k), points=vertices[list(key)]))
            else:
                owner[key] = k
    return tuple(found)


def _unit(v: FloatArray) -> FloatArray:
    v = np.asarray(v, dtype=np.float64)
    return v / math.sqrt(float(v @ v))  # equal to np.linalg.norm, without its checks


def _ccw_about(vertices: FloatArray, idx: list[int], normal: FloatArray) -> list[int]:
    """Order a face's corner indices counter-clockwise about its outward normal."""
    pts = vertices[idx]
    area = np.cross(pts[1] - pts[0], pts[2] - pts[0]) @ normal
    return idx if area > 0.0 else idx[::-1]


@dataclass(frozen=True, eq=False)
class EnvironmentBox:
    """A fixed box of the environment (table, wall, shelf board, obstacle) in the world.

    Attributes:
        name: Body name.
        half_extents: Shape (3,), box frame (m).
        position: Centre, shape (3,), world frame (m).
        quaternion: Orientation, shape (4,), xyzw, world frame.
    """

    name: str
    half_extents: FloatArray
    position: FloatArray
    quaternion: FloatArray

    @cached_property
    def rotation(self) -> FloatArray:
        """The box frame's rotation, shape (3, 3), world frame (computed once; read only)."""
        R = rotation_matrix(self.quaternion)
        R.setflags(write=False)
        return R

    def signed_distance(self, points: FloatArray) -> FloatArray:
        """Signed distance (m) of world points to the box: negative inside.

        Args:
            points: Shape (n, 3), world frame (m).

        Returns:
            Shape (n,) (m).
        """
        # world -> box frame, as inverse_transform_points with the rotation computed once
        local = (
            np.asarray(np.reshape(points, (-1, 3)), dtype=np.float64)
            - np.asarray(self.position, dtype=np.float64)
        ) @ self.rotation
        q = np.abs(local) - self.half_extents
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside
