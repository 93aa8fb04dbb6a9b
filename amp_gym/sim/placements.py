"""Candidate fingertip placements on the object (object frame), and the ones free to start.

A placement is where the fingertips touch the object: one point (push, press, pivot) or
two (a grasp across opposite faces, or a pinch of a thin object's edge), each with the
normal from the fingertip into the object. The set per shape is small and fixed
(11 placements), so an env can map discrete action slots to placements; the names say
where the fingers go, not what motion follows:

====================  ==============================================================
``side+x`` ...        centre of the side face whose outward normal is most +x
                      (also ``-x``, ``+y``, ``-y``); the cylinder's side at mid-height
``side+x_high``       the +x (-x) side face near its top edge (toppling, pivoting)
``top``               centre of the top face (press-pull)
``top_edge+x``        the top face near its +x (-x) edge (pivoting on the far edge)
``bottom_edge+x``     book: the bottom face near its +x (-x) edge (from under an
                      overhang)
``grasp_x``           two fingers at the centres of the +x and -x sides (also ``_y``)
``pinch+x``           book: ``top_edge+x`` and ``bottom_edge+x`` together
====================  ==============================================================

Placements whose fingertip sphere would start inside (or within a clearance of) the
environment are dropped by :func:`free_placements` -- e.g. ``bottom_edge+x`` while the
book lies fully on the table, or a side placement against a wall.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from amp_gym.errors import InvalidOption
from amp_gym.scene import HandContact, scene_from_dict
from amp_gym.sim.geometry import CylinderGeometry, EnvironmentBox, Face, Geometry
from amp_gym.sim.specs import ObjectSpec
from amp_gym.sim.transforms import transform_points
from amp_gym.types import FloatArray

__all__ = [
    "NEAR_EDGE",
    "PLACEMENT_CLEARANCE",
    "Placement",
    "candidate_placements",
    "free_placements",
]

#: A "near an edge" point lies this fraction of the way from the face centre to the
#: midpoint of the edge (so a quarter of the half-extent from the edge).
NEAR_EDGE = 0.75
_EDGE_TOL = 1e-9  # m: corners this close to the extreme one along a direction form the edge
#: A fingertip sphere must keep this gap (m) from every environment body to start there.
PLACEMENT_CLEARANCE = 1e-3


@dataclass(frozen=True, eq=False)
class Placement:
    """Where the fingertips touch the object.

    Attributes:
        name: Placement name (module docstring), unique per shape.
        points: Contact points on the object surface, shape (n_fingers, 3), object
            frame (m); row i is fingertip i's.
        normals: Unit normals, shape (n_fingers, 3), object frame, from the fingertip
            into the object.
    """

    name: str
    points: FloatArray
    normals: FloatArray

    @property
    def n_fingers(self) -> int:
        """Number of fingertips the placement uses (1 or 2)."""
        return int(self.points.shape[0])

    def fingertip_centres(
        self, radii: float | Sequence[float], standoff: float = 0.0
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
        self, mu: float | Sequence[float], max_normal_force: float | Sequence[float] | None = None
    ) -> tuple[HandContact, ...]:
        """The placement as AMP hand contacts (validated through ``scene_from_dict``).

        Args:
            mu: Friction coefficient of each fingertip-object contact (one or per finger).
            max_normal_force: Bound on each normal force (N), one or per finger, or None.

        Returns:
            One :class:`~amp_gym.scene.HandContact` per finger, object frame.
        """
        mus = _per_finger(mu, self.n_fingers, "mu")
        forces = (
            [None] * self.n_fingers
            if max_normal_force is None
            else _per_finger(max_normal_force, self.n_fingers, "max_normal_force").tolist()
        )
        entries = []
        for point, normal, m, f in zip(self.points, self.normals, mus, forces, strict=True):
            entry: dict[str, object] = {
                "point": point.tolist(),
                "normal": normal.tolist(),
                "mu": float(m),
            }
            if f is not None:
                entry["max_normal_force"] = float(f)
            entries.append(entry)
        return scene_from_dict({"dim": 3, "contacts": [], "hand_contacts": entries}).hand_contacts


def candidate_placements(spec: ObjectSpec) -> tuple[Placement, ...]:
    """The fixed candidate placements of an object (module docstring), in a fixed order.

    Args:
        spec: The object (shape and size decide the points).

    Returns:
        11 placements, object frame, for the object resting on its bottom face (-z).
    """
    geometry = spec.geometry()
    if isinstance(geometry, CylinderGeometry):
        singles = _cylinder_singles(geometry)
    else:
        singles = _prism_singles(geometry)
    one = {name: (p, n) for name, p, n in singles}

    def single(name: str) -> Placement:
        p, n = one[name]
        return Placement(name, p[None, :], n[None, :])

    def pair(name: str, a: str, b: str) -> Placement:
        (pa, na), (pb, nb) = one[a], one[b]
        return Placement(name, np.array([pa, pb]), np.array([na, nb]))

    sides = [single(s) for s in ("side+x", "side-x", "side+y", "side-y")]
    top = [single("top"), single("top_edge+x"), single("top_edge-x")]
    if spec.shape == "book":
        under = [single("bottom_edge+x"), single("bottom_edge-x")]
        pinches = [
            pair("pinch+x", "top_edge+x", "bottom_edge+x"),
            pair("pinch-x", "top_edge-x", "bottom_edge-x"),
        ]
        return (*sides, *top, *under, *pinches)
    high = [single("side+x_high"), single("side-x_high")]
    grasps = [pair("grasp_x", "side+x", "side-x"), pair("grasp_y", "side+y", "side-y")]
    return (*sides, *top, *high, *grasps)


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
    kept = []
    for placement in placements:
        r = _per_finger(radii, placement.n_fingers, "radii")
        centres = transform_points(
            placement.fingertip_centres(r), object_position, object_quaternion
        )
        clear = all(bool(np.all(box.signed_distance(centres) >= r + clearance)) for box in boxes)
        if clear:
            kept.append(placement)
    return tuple(kept)


# --------------------------------------------------------------------------- helpers


def _per_finger(value: float | Sequence[float], n: int, where: str) -> FloatArray:
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    if arr.shape == (1,):
        arr = np.repeat(arr, n)
    if arr.shape[0] < n or arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise InvalidOption(f"{where}: expected one finite number or {n} of them, got {value!r}")
    return arr[:n]


def _face_towards(geometry: Geometry, direction: Sequence[float]) -> Face:
    """The flat face whose outward normal is most aligned with ``direction``."""
    d = np.asarray(direction, dtype=np.float64)
    return max(geometry.faces, key=lambda f: float(f.normal @ d))


def _near_edge(face: Face, direction: Sequence[float]) -> FloatArray:
    """Point of ``face`` NEAR_EDGE of the way from its centre to its edge along ``direction``."""
    d = np.asarray(direction, dtype=np.float64)
    values = face.vertices @ d
    edge = face.vertices[values >= values.max() - _EDGE_TOL]
    return face.centre + NEAR_EDGE * (edge.mean(axis=0) - face.centre)


def _prism_singles(geometry: Geometry) -> list[tuple[str, FloatArray, FloatArray]]:
    out = []
    for label, axis in (
        ("+x", (1, 0, 0)),
        ("-x", (-1, 0, 0)),
        ("+y", (0, 1, 0)),
        ("-y", (0, -1, 0)),
    ):
        face = _face_towards(geometry, axis)
        out.append((f"side{label}", face.centre, -face.normal))
        if label in ("+x", "-x"):
            out.append((f"side{label}_high", _near_edge(face, (0, 0, 1)), -face.normal))
    top = _face_towards(geometry, (0, 0, 1))
    bottom = _face_towards(geometry, (0, 0, -1))
    out.append(("top", top.centre, -top.normal))
    for label, axis in (("+x", (1, 0, 0)), ("-x", (-1, 0, 0))):
        out.append((f"top_edge{label}", _near_edge(top, axis), -top.normal))
        out.append((f"bottom_edge{label}", _near_edge(bottom, axis), -bottom.normal))
    return out


def _cylinder_singles(geometry: CylinderGeometry) -> list[tuple[str, FloatArray, FloatArray]]:
    r, h = geometry.radius, geometry.half_height
    out = []
    for label, axis in (
        ("+x", (1, 0, 0)),
        ("-x", (-1, 0, 0)),
        ("+y", (0, 1, 0)),
        ("-y", (0, -1, 0)),
    ):
        radial = np.array(axis, dtype=np.float64)
        out.append((f"side{label}", r * radial, -radial))
        if label in ("+x", "-x"):
            out.append((f"side{label}_high", r * radial + [0, 0, NEAR_EDGE * h], -radial))
    down = np.array([0.0, 0.0, -1.0])
    out.append(("top", np.array([0.0, 0.0, h]), down))
    for label, sign in (("+x", 1.0), ("-x", -1.0)):
        out.append((f"top_edge{label}", np.array([sign * NEAR_EDGE * r, 0.0, h]), down))
        out.append((f"bottom_edge{label}", np.array([sign * NEAR_EDGE * r, 0.0, -h]), -down))
    return out
