"""From PyBullet's contact manifold to AMP contacts: object-frame contact polygons and scenes.

The manifold only says which body pairs touch and along which normal; the contacts are the
corners of the overlap of both bodies' support features in the contact plane, snapped onto
the object's exact features after the object's pose is snapped to its exact configuration;
every contact is in the object frame with its normal into the object, with Bullet's combined
friction (docs/simulation.md#sim-contacts).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from amp_gym.scene import HandContact, Scene, default_tangent, make_contacts, make_scene
from amp_gym.sim.geometry import Feature, Geometry
from amp_gym.tolerances import CONTACT_SNAP_TOL
from amp_gym.types import FloatArray
from amp_gym.vec import cross3, norm3

__all__ = [
    "TOUCH_DISTANCE",
    "SUPPORT_TOL",
    "MERGE_DISTANCE",
    "EnvironmentContact",
    "combined_friction",
    "contact_patch",
    "merge_points",
    "snap_points",
    "snap_pose",
    "hand_contact",
    "build_scene",
]

#: A manifold point with signed distance <= TOUCH_DISTANCE (m) counts as touching;
#: Bullet also reports points up to its contact breaking threshold (2 cm) apart.
TOUCH_DISTANCE = 1e-3
#: A vertex is part of a support feature when it is within SUPPORT_TOL (m) of the extreme
#: vertex along the contact normal: a box tilted so that one bottom edge has risen by
#: less than 1 mm still rests on its face (about 1 degree for a 5 cm face).
SUPPORT_TOL = 1e-3
#: Contact points closer than MERGE_DISTANCE (m) are one contact; a polygon corner closer
#: than this to the line through its neighbours is dropped (it adds no new support).
MERGE_DISTANCE = 1e-3
#: Bullet clamps the product of two lateral frictions to this (btManifoldResult).
_BULLET_MAX_FRICTION = 10.0
#: Points within _CLIP_TOL (m) outside a clipping edge are kept (absolute; the bodies
#: are centimetres large, so this only absorbs rounding).
_CLIP_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class EnvironmentContact:
    """One contact between the object and a fixed body, in the object frame.

    Attributes:
        body: Name of the environment body (``"table"`` or a :class:`BoxSpec` name).
        point: Contact point, shape (3,), object frame (m).
        normal: Unit normal, shape (3,), object frame, from the environment into the object.
        mu: Combined friction coefficient of the pair (Bullet: product of the two).
    """

    body: str
    point: FloatArray
    normal: FloatArray
    mu: float


def combined_friction(mu_a: float, mu_b: float) -> float:
    """Bullet's combined friction of two bodies: ``clip(mu_a * mu_b, 0, 10)``."""
    return float(min(max(mu_a * mu_b, 0.0), _BULLET_MAX_FRICTION))


def combined_spinning_friction(mu_a: float, spin_a: float, mu_b: float, spin_b: float) -> float:
    """Bullet's combined spinning friction (m): ``clip(s_a μ_b + s_b μ_a, 0, 10)``.

    ``btManifoldResult::calculateCombinedSpinningFriction``: each body's spinning friction
    times the other's lateral friction. A contact resists a torque about its normal up to
    this times its normal force: the soft-finger ``γ`` of the contact.
    """
    return float(min(max(spin_a * mu_b + spin_b * mu_a, 0.0), _BULLET_MAX_FRICTION))


def contact_patch(
    object_geometry: Geometry,
    env_geometry: Geometry,
    env_rotation: FloatArray,
    env_position: FloatArray,
    points: FloatArray,
    normals: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Contact polygon between the object and one environment body, in the object frame.

    Args:
        object_geometry: The object's geometry (object frame).
        env_geometry: The environment body's geometry (its own body frame).
        env_rotation: Rotation of the environment body frame in the object frame, shape
            (3, 3): ``x_object = env_rotation @ x_env + env_position``.
        env_position: Shape (3,), object frame (m).
        points: Manifold points on the object, shape (m, 3), object frame (m), m >= 1.
        normals: Manifold normals, shape (m, 3), object frame, into the object.

    Returns:
        ``(contact_points, normal)``: corners of the patch, shape (n, 3), object frame (m),
        counter-clockwise about the normal starting nearest the default tangent axis
        (DESIGN.md), and the unit normal into the object, shape (3,).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    mean_normal = _unit(np.asarray(normals, dtype=np.float64).reshape(-1, 3).sum(axis=0))
    f_obj = object_geometry.support(-mean_normal, SUPPORT_TOL)
    f_env_local = env_geometry.support(env_rotation.T @ mean_normal, SUPPORT_TOL)
    f_env = Feature(
        f_env_local.kind,
        f_env_local.points @ env_rotation.T + env_position,
        None if f_env_local.normal is None else env_rotation @ f_env_local.normal,
    )
    patch = np.zeros((0, 3))
    normal = mean_normal
    if f_obj.kind == "face":
        assert f_obj.normal is not None
        normal = -f_obj.normal  # exact in the object frame: the face's inward normal
        if f_env.kind == "face":
            patch = _clip(f_obj.points, f_env.points, normal)
        else:
            patch = _clip(f_env.points, f_obj.points, normal)
            on_face = (patch - f_obj.points[0]) @ normal
            patch = patch - np.outer(on_face, normal)  # onto the object's face plane
    elif f_env.kind == "face":
        assert f_env.normal is not None
        normal = _unit(f_env.normal)  # outward from the environment = into the object
        patch = _clip(f_obj.points, f_env.points, normal)  # points stay on the object
    if len(patch) == 0:
        patch, normal = points, mean_normal
    normal = normal + 0.0  # turn -0.0 components into 0.0 (cosmetic, stable output)
    snapped = snap_points(_tidy(patch), object_geometry, f_obj)
    return _order(_unique_rows(snapped), normal), normal


def snap_points(
    points: FloatArray,
    geometry: Geometry,
    feature: Feature | None = None,
    tol: float = CONTACT_SNAP_TOL,
) -> FloatArray:
    """Move contact points onto the object's vertices and edges they lie close to.

    A point within ``tol * size`` of a vertex (``size`` = the object's largest extent)
    becomes the nearest such vertex; otherwise, within ``tol * size`` of an edge, it is
    projected onto the nearest such edge; otherwise it is kept. Vertices and edges are
    those of the object's faces plus ``feature`` (e.g. a cylinder's side line, which is
    no face's edge).

    Args:
        points: Shape (n, 3), object frame (m).
        geometry: The object's geometry (object frame).
        feature: The support feature the points come from, or None.
        tol: Snapping distance, relative to the object's largest extent.

    Returns:
        Shape (n, 3), object frame (m), in the order of ``points``.
    """
    P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(P) == 0:
        return P
    radius = tol * float(np.max(geometry.extents))
    V, A, B = geometry.face_edges  # (n_v, 3) vertices; (n_e, 3) edge starts and ends
    if feature is not None:
        V = np.vstack([V, feature.points])
        if len(feature.points) >= 2:
            A = np.vstack([A, feature.points])
            B = np.vstack([B, _next_rows(feature.points)])
    out = P.copy()
    d_vertex = np.linalg.norm(P[:, None, :] - V[None, :, :], axis=2)  # (n, n_v)
    nearest = np.argmin(d_vertex, axis=1)
    at_vertex = (d_vertex[np.arange(len(P)), nearest] <= radius).tolist()
    out[at_vertex] = V[nearest[at_vertex]]
    if all(at_vertex):  # e.g. the corners of a face: no edge to look at
        return out
    E = B - A
    length2 = np.maximum(np.sum(E * E, axis=1), np.finfo(np.float64).tiny)
    t = np.clip(np.einsum("nej,ej->ne", P[:, None, :] - A[None], E) / length2, 0.0, 1.0)
    foot = A[None] + t[:, :, None] * E[None]  # (n, n_e, 3)
    d_edge = np.linalg.norm(P[:, None, :] - foot, axis=2)  # (n, n_e)
    for i in range(len(P)):
        if at_vertex[i]:
            continue
        j = int(np.argmin(d_edge[i]))
        if d_edge[i, j] <= radius:
            out[i] = foot[i, j]
    return out


def snap_pose(
    object_geometry: Geometry,
    env_geometries: Sequence[Geometry],
    env_rotations: Sequence[FloatArray],
    env_positions: Sequence[FloatArray],
    normals: Sequence[FloatArray],
) -> tuple[list[FloatArray], list[FloatArray], list[FloatArray]]:
    """Snap the object's pose relative to the touching bodies to their exact configuration.

    A body touches the object face on face when both support features (along its mean
    manifold normal, within :data:`SUPPORT_TOL`, as in :func:`contact_patch`) are faces;
    :func:`contact_patch` then already takes the object's face as the contact plane and
    its normal as exact. This makes the rest agree with that decision: one rigid motion
    ``x -> Q x + c`` of every body's frame in the object frame (it undoes an error of the
    object's pose) such that ``Q`` makes each such pair's normals exactly opposite (the
    smallest rotation when the object's face normals are all parallel, else the
    least-squares rotation of Kabsch) and ``c``, the shortest translation, makes their
    planes coincide. It is applied only when it is as small as the face-on-face decision
    allows -- rotation angle and each pair's remaining normal error at most
    ``SUPPORT_TOL / w`` rad (``w`` the object's smallest extent: the tilt at which a
    face's far edge rises by ``SUPPORT_TOL``), ``‖c‖`` and each plane's remaining gap
    at most ``SUPPORT_TOL + TOUCH_DISTANCE`` -- and otherwise the poses are unchanged.

    Args:
        object_geometry: The object's geometry (object frame).
        env_geometries: Each touching body's geometry (its body frame).
        env_rotations: Each body's rotation in the object frame, shape (3, 3):
            ``x_object = R @ x_env + t``.
        env_positions: Each body's position ``t`` in the object frame, shape (3,) (m).
        normals: Each body's manifold normals, shape (m_i, 3), object frame, into the object.

    Returns:
        ``(rotations, positions, normals)``: the snapped (or unchanged) poses, and the
        manifold normals turned with them (by ``Q``, so that each still picks the same
        support features), same shapes.
    """
    normals = [np.asarray(n, dtype=np.float64).reshape(-1, 3) for n in normals]
    rotations = [np.asarray(R, dtype=np.float64) for R in env_rotations]
    positions = [np.asarray(t, dtype=np.float64) for t in env_positions]
    angle_tol = SUPPORT_TOL / float(np.min(object_geometry.extents))
    distance_tol = SUPPORT_TOL + TOUCH_DISTANCE
    env_normals, obj_normals, obj_points, env_points = [], [], [], []
    for geometry, R, t, n in zip(env_geometries, rotations, positions, normals, strict=True):
        mean = _unit(n.sum(axis=0))
        f_obj = object_geometry.support(-mean, SUPPORT_TOL)
        f_env = geometry.support(R.T @ mean, SUPPORT_TOL)
        if f_obj.kind == "face" and f_env.kind == "face":
            assert f_obj.normal is not None and f_env.normal is not None
            env_normals.append(R @ f_env.normal)
            obj_normals.append(f_obj.normal)
            obj_points.append(f_obj.points[0])
            env_points.append(R @ f_env.points[0] + t)
    if not env_normals:
        return rotations, positions, normals
    a = np.array(env_normals)  # (n_pairs, 3): environment faces' outward normals
    b = -np.array(obj_normals)  # (n_pairs, 3): where they must point (exact)
    # (one pair: b[0] x b[0] is exactly 0, the products being the same)
    if len(b) == 1 or np.all(np.linalg.norm(np.cross(b, b[0]), axis=1) <= angle_tol):
        Q = _aligning_rotation(a[0], b[0])
    else:
        # Kabsch: Q = argmin sum ||Q a_i - b_i||^2 over rotations.
        U, _, Vt = np.linalg.svd(a.T @ b)
        flip = np.diag([1.0, 1.0, float(np.sign(np.linalg.det(Vt.T @ U.T)))])
        Q = Vt.T @ flip @ U.T
    angle = math.acos(min(1.0, max(-1.0, (float(np.trace(Q)) - 1.0) / 2.0)))
    if angle > angle_tol or np.max(np.linalg.norm(a @ Q.T - b, axis=1)) > angle_tol:
        return rotations, positions, normals
    n_obj = np.array(obj_normals)
    gaps = np.einsum("ij,ij->i", n_obj, np.array(obj_points) - np.array(env_points) @ Q.T)
    c = np.linalg.lstsq(n_obj, gaps, rcond=None)[0]  # shortest c with n_i · c = gap_i
    if norm3(c) > distance_tol or np.max(np.abs(n_obj @ c - gaps)) > distance_tol:
        return rotations, positions, normals
    return [Q @ R for R in rotations], [Q @ t + c for t in positions], [n @ Q.T for n in normals]


def merge_points(points: FloatArray, distance: float = MERGE_DISTANCE) -> FloatArray:
    """Merge points closer than ``distance`` (greedy, in order; a cluster keeps its mean).

    Args:
        points: Shape (m, 3) (m).
        distance: Merge radius (m, absolute).

    Returns:
        Shape (n, 3), n <= m, in order of each cluster's first point.
    """
    clusters: list[list[FloatArray]] = []
    for p in np.asarray(points, dtype=np.float64).reshape(-1, 3):
        for cluster in clusters:
            if _norm(cluster[0] - p) < distance:
                cluster.append(p)
                break
        else:
            clusters.append([p])
    # a one-point cluster's mean is its point, bit for bit (sum of one row, divided by 1)
    means = [c[0] if len(c) == 1 else np.mean(c, axis=0) for c in clusters]
    return np.array(means).reshape(-1, 3)


def hand_contact(
    points: FloatArray,
    normals: FloatArray,
    mu: float,
    max_normal_force: float | None,
    torsional_friction: float = 0.0,
) -> HandContact:
    """One fingertip contact from its manifold points (a sphere touches at one point).

    Args:
        points: Manifold points on the object, shape (m, 3), object frame (m), m >= 1.
        normals: Manifold normals, shape (m, 3), object frame, from the fingertip into
            the object.
        mu: Combined friction coefficient of fingertip and object.
        max_normal_force: Bound on the normal force (N), or None.
        torsional_friction: Soft-finger ``γ`` (m, :func:`combined_spinning_friction`).

    Returns:
        The hand contact at the mean point with the mean normal.
    """
    return make_contacts(
        np.mean(np.reshape(points, (-1, 3)), axis=0)[None, :],
        np.sum(np.reshape(normals, (-1, 3)), axis=0)[None, :],
        [float(mu)],
        max_normal_force=[None if max_normal_force is None else float(max_normal_force)],
        torsional_friction=[float(torsional_friction)],
        hand=True,
    )[0]


def build_scene(
    contacts: Sequence[EnvironmentContact],
    hand_contacts: Sequence[HandContact],
    mass: float,
    com: FloatArray,
    gravity: FloatArray,
    name: str = "pybullet",
    k: int = 2,
) -> Scene:
    """Assemble and validate a 3D scene (equal to :func:`amp_gym.scene.scene_from_dict`'s).

    Built by :func:`amp_gym.scene.make_contacts` and :func:`amp_gym.scene.make_scene`:
    the same checks and arithmetic as :func:`~amp_gym.scene.scene_from_dict` on the same
    values, on all contacts at once.

    Args:
        contacts: Environment contacts, object frame; the scene keeps their order.
        hand_contacts: Fingertip contacts, object frame.
        mass: Object mass (kg).
        com: Centre of mass, shape (3,), object frame (m).
        gravity: Gravity acceleration, shape (3,), object frame (m/s^2).
        name: Scene name.
        k: Tangent dividing planes per contact.

    Returns:
        The scene; environment contacts get DESIGN.md's default tangents derived from the
        normals, hand contacts keep theirs (projected and normalized again).

    Raises:
        SceneError: A value is not valid (e.g. NaN from a diverged simulation).
    """
    env = make_contacts(
        np.array([c.point for c in contacts]).reshape(-1, 3),
        np.array([c.normal for c in contacts]).reshape(-1, 3),
        [c.mu for c in contacts],
    )
    hands: tuple[HandContact, ...] = ()  # none: what make_contacts gives for no rows
    if len(hand_contacts):
        hands = make_contacts(
            np.array([h.point for h in hand_contacts]).reshape(-1, 3),
            np.array([h.normal for h in hand_contacts]).reshape(-1, 3),
            [h.mu for h in hand_contacts],
            tangents=np.array([h.tangent for h in hand_contacts]).reshape(-1, 3),
            max_normal_force=[h.max_normal_force for h in hand_contacts],
            torsional_friction=[h.torsional_friction for h in hand_contacts],
            hand=True,
        )
    return make_scene(
        env,
        hands,
        name=name,
        k=k,
        mass=float(mass),
        com=np.asarray(com, dtype=np.float64),
        gravity=np.asarray(gravity, dtype=np.float64),
    )


# --------------------------------------------------------------------------- helpers


def _norm(v: FloatArray) -> float:
    """``np.linalg.norm`` of one vector, bit for bit (its own arithmetic, without the checks)."""
    return math.sqrt(float(v @ v))


def _next_rows(rows: FloatArray) -> FloatArray:
    """``np.roll(rows, -1, axis=0)``: each row's successor, the last row's is the first."""
    return np.concatenate([rows[1:], rows[:1]])


def _unit(v: FloatArray) -> FloatArray:
    return v / _norm(v)


def _aligning_rotation(a: FloatArray, b: FloatArray) -> FloatArray:
    """The smallest rotation taking unit ``a`` to unit ``b`` (not opposite), shape (3, 3)."""
    axis = cross3(a, b)
    c = float(a @ b)
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c)  # Rodrigues, with sin θ K̂ = K, 1 - cos θ = s²/(1+c)


def _unique_rows(points: FloatArray) -> FloatArray:
    """Drop exact repeats (two corners snapped onto one vertex), keeping the first."""
    seen: set[tuple[float, ...]] = set()
    first = []
    for i, row in enumerate(points.tolist()):
        key = tuple(row)
        if key not in seen:  # as np.unique(axis=0): rows equal as numbers (0.0 == -0.0)
            seen.add(key)
            first.append(i)
    return points[first]


def _plane_basis(normal: FloatArray) -> FloatArray:
    """Rows ``t_x, t_y`` spanning the plane orthogonal to ``normal``, shape (2, 3)."""
    t = default_tangent(normal)
    return np.array([t, cross3(normal, t)])


def _clip(subject: FloatArray, clip: FloatArray, normal: FloatArray) -> FloatArray:
    """Sutherland-Hodgman: the part of ``subject`` inside the convex polygon ``clip``.

    Both are projected onto the plane orthogonal to ``normal``; output points are
    interpolated on ``subject`` in 3D, so they stay on the subject's feature.

    Args:
        subject: A point, segment or convex polygon, shape (m, 3).
        clip: A convex polygon, shape (k, 3), k >= 3.
        normal: Unit plane normal, shape (3,).

    Returns:
        Shape (n, 3), possibly with repeated points; empty if there is no overlap.
    """
    basis = _plane_basis(normal)
    c2 = clip @ basis.T
    c2_next = _next_rows(c2)
    area2 = float(np.sum(c2[:, 0] * c2_next[:, 1] - c2_next[:, 0] * c2[:, 1]))
    if abs(area2) <= 0.0:
        return np.zeros((0, 3))
    if area2 < 0.0:
        c2 = c2[::-1]
        c2_next = _next_rows(c2)
    out3 = [p for p in subject]
    for a, b in zip(c2, c2_next, strict=True):
        if not out3:
            break
        e = b - a
        slack = _CLIP_TOL * _norm(e)
        pts2 = np.array(out3) @ basis.T
        # > 0: inside (left); plain floats from here (the same IEEE arithmetic, no scalars)
        side = (e[0] * (pts2[:, 1] - a[1]) - e[1] * (pts2[:, 0] - a[0])).tolist()
        inside = [s >= -slack for s in side]
        kept: list[FloatArray] = []
        for i in range(len(out3)):
            j = i - 1  # previous vertex (wraps around)
            if inside[i] != inside[j]:
                t = side[j] / (side[j] - side[i])
                kept.append(out3[j] + t * (out3[i] - out3[j]))
            if inside[i]:
                kept.append(out3[i])
        out3 = kept
    return np.array(out3).reshape(-1, 3)


def _tidy(points: FloatArray) -> FloatArray:
    """Merge near-duplicates, then drop polygon corners lying on their neighbours' line."""
    pts = merge_points(points)
    changed = len(pts) >= 3
    while changed and len(pts) >= 3:
        changed = False
        for i in range(len(pts)):
            prev, nxt = pts[i - 1], pts[(i + 1) % len(pts)]
            if _distance_to_line(pts[i], prev, nxt) < MERGE_DISTANCE:
                pts = np.delete(pts, i, axis=0)
                changed = True
                break
    return pts


def _distance_to_line(p: FloatArray, a: FloatArray, b: FloatArray) -> float:
    d = b - a
    length = _norm(d)
    if length == 0.0:
        return _norm(p - a)
    return _norm(cross3(p - a, d)) / length


def _order(points: FloatArray, normal: FloatArray) -> FloatArray:
    """Counter-clockwise about ``normal`` around the centroid, from the tangent axis."""
    if len(points) <= 1:
        return points
    basis = _plane_basis(normal)
    rel = (points - points.mean(axis=0)) @ basis.T
    angles = np.mod(np.arctan2(rel[:, 1], rel[:, 0]), 2.0 * math.pi)
    return points[np.argsort(angles, kind="stable")]
