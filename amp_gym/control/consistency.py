"""A contact mode along a plan: environment contacts followed knot by knot (consistent shooting).

Single shooting holds one body twist ``ξ`` (object frame) and checks the mode at every
knot. The check must move the *environment* with the plan, not only gravity: the table is
fixed in the world, so in the object frame its contacts move. Each environment contact has
a kind (:class:`ContactTrack`): a point of the object on an environment face, a point of
the environment under an object face, or the crossing of an object edge and a face's
boundary edge; the plan is cut at the first knot where a contact leaves its surface.
How it follows the paper, its departures and its numerics:
docs/algorithms.md#consistent-single-shooting-a-contact-mode-along-a-plan.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from amp_gym.amp import contact_dynamics, solve_feasibility
from amp_gym.contact import scene_rows
from amp_gym.control.twist import mode_cone
from amp_gym.errors import DegenerateGeometryError
from amp_gym.scene import Contact, HandContact, Scene, default_tangent
from amp_gym.tolerances import (
    KNOT_EDGE_REACH,
    KNOT_GAP_TOL,
    KNOT_SAME_SCENE,
    KNOT_SIGN_TOL,
    ZERO_VECTOR_TOL,
)
from amp_gym.types import FloatArray, ModeString, Twist
from amp_gym.vec import cross3, norm3

__all__ = [
    "ContactTrack",
    "EdgeCrossing",
    "Kind",
    "ModeAlongPlan",
    "inside_polygon",
    "twist_in_frame",
]

_EDGE_PLANES_KEPT = 4096  # polygons whose edge planes are kept (a few per scene in practice)
_EDGE_PLANES: dict[bytes, tuple[FloatArray, FloatArray]] = {}
_OBJECT = "object"  # the contact point is a point of the object
_WORLD = "world"  # the contact point is a point of the environment


@dataclass(frozen=True, eq=False)
class ContactTrack:
    """What the simulator knows about one environment contact's geometry.

    Attributes:
        on_object_vertex: The contact point is a vertex of the object (a corner on an
            environment face). Otherwise it is a point of the environment under an object
            face (an edge or corner of a fixed body), or where an object edge crosses an
            environment edge.
        environment_face: The environment face the contact lies on: its corners, shape
            (m, 3), in the object frame at the start of the plan (the face is fixed in the
            world); None: unbounded.
        object_face: The object face the contact lies on: its corners, shape (m, 3),
            object frame (the face moves with the object); None: unknown.
    """

    on_object_vertex: bool = True
    environment_face: FloatArray | None = None
    object_face: FloatArray | None = None

    def kinds(
        self, point: FloatArray, normal: FloatArray, tol: float, reach: float = 0.0
    ) -> tuple[Kind, ...]:
        """The ways the contact at ``point`` (start object frame) may continue, best first.

        Always as a point of the object on the environment face; also as a point of the
        environment on the object face when the point lies on the environment face's
        boundary (an edge or corner of the fixed body, within ``tol``, m; a vertex of
        the object within ``max(tol, reach)``: a corner that short of the edge is at the
        edge to the fingers that carry it there, see
        :data:`~amp_gym.tolerances.KNOT_EDGE_REACH`) and the object face is known. A
        vertex continues with the object first, any other point with
        the environment first -- after the crossings (:class:`EdgeCrossing`) of each
        object edge through it with each environment boundary edge through it that is
        not parallel to it within ``tol`` (a point on both faces' boundaries, not a vertex
        of the object).
        """
        near = max(tol, reach) if self.on_object_vertex else tol
        on_edge = self.object_face is not None and (
            self.environment_face is None
            or not inside_polygon(point, self.environment_face, normal, -near)
        )
        if not on_edge:
            return (_OBJECT,)
        if self.on_object_vertex:
            return (_OBJECT, _WORLD)
        crossings: tuple[Kind, ...] = ()
        if self.environment_face is not None and self.object_face is not None:
            crossings = tuple(
                EdgeCrossing(a, b, c, d)
                for a, b in _edges_through(self.object_face, point, tol)
                for c, d in _edges_through(self.environment_face, point, tol)
                if not _parallel(b - a, d - c, tol)
            )
        return (*crossings, _WORLD, _OBJECT)


@dataclass(frozen=True, eq=False)
class EdgeCrossing:
    """A contact where an object edge crosses an environment face's boundary edge.

    Attributes:
        a, b: The object edge's ends, shape (3,) each, object frame (fixed in the object).
        c, d: The environment edge's ends, shape (3,) each, object frame at the start of
            the plan (fixed in the world).
    """

    a: FloatArray
    b: FloatArray
    c: FloatArray
    d: FloatArray


#: How an environment contact continues along a plan: ``"object"``, ``"world"`` or a crossing.
Kind = str | EdgeCrossing


class ModeAlongPlan:
    """Checks a contact mode at successive knots of a plan, following its contacts.

    The start must be where the mode is feasible (AMP's answer, with the held twist from
    the closest-twist QP): knots whose moved scene is the start's are not judged again.
    Call it on the knots in order: a knot that holds commits which kind each contact
    continues as; a failing knot changes nothing, so a caller may then look for the cut
    between the last good knot and the failing one.

    Args:
        scene: The scene at the start of the plan (object frame), with the hand contacts.
        cs: cs-mode, one character per environment contact.
        ss: ss-mode, k characters per contacting contact.
        twist: The held body twist, shape (6,), object frame (m/s, rad/s).
        tracks: One :class:`ContactTrack` per environment contact; None: every contact
            is an object point on an unbounded face.
        frame: ``"object"`` (the knot's object frame) or ``"world"``: where the knot's
            scene is expressed for the velocity and force checks.
        pose: World-from-object transform at the start, shape (4, 4); used with
            ``frame="world"`` (default identity).
        interval: The time (s) between knots; None: only solver noise is tolerated in the
            velocity rows.
        gravity_snap: Maps the knot's object-frame gravity (3,) to the grid of the scenes
            AMP judges (the env's ``snap_gravity``), so that a knot is judged as AMP would
            judge the scene there: solver noise in the twist far below the grid (a 1e-6
            rad roll of a book held in a two-finger pinch, whose axis resists no moment)
            cannot fail a knot. None: exact gravity.

    Attributes:
        last_failure: Why the last call returned False (``""`` after a True).

    Raises:
        DegenerateGeometryError: A 3D scene is needed; tracks must match the contacts;
            unknown frame.
    """

    def __init__(
        self,
        scene: Scene,
        cs: ModeString,
        ss: ModeString,
        twist: Twist,
        tracks: Sequence[ContactTrack] | None = None,
        frame: str = "object",
        pose: FloatArray | None = None,
        interval: float | None = None,
        gravity_snap: Callable[[FloatArray], FloatArray] | None = None,
    ) -> None:
        if scene.dim != 3:
            raise DegenerateGeometryError(f"scene.dim: consistent shooting is 3D, got {scene.dim}")
        tracks = tuple(tracks) if tracks is not None else (ContactTrack(),) * scene.n_contacts
        if len(tracks) != scene.n_contacts or len(cs) != scene.n_contacts:
            raise DegenerateGeometryError(
                f"tracks, cs: expected {scene.n_contacts} entries each (one per environment "
                f"contact), got {len(tracks)} and {len(cs)}"
            )
        if frame not in (_OBJECT, _WORLD):
            raise DegenerateGeometryError(f"frame: expected 'object' or 'world', got {frame!r}")
        self.scene, self.cs, self.ss, self.frame = scene, cs, ss, frame
        self.twist = np.asarray(twist, dtype=np.float64)
        self.pose = np.eye(4) if pose is None else np.asarray(pose, dtype=np.float64)
        self.tracks = tracks
        self.gravity_snap = gravity_snap
        self._gap_tol = KNOT_GAP_TOL * scene.length_scale
        self._drift = 0.0 if interval is None else self._gap_tol / float(interval)  # m/s
        reach = KNOT_EDGE_REACH * scene.length_scale  # m: a corner this near an edge is on it
        self._kinds = [
            list(t.kinds(c.point, c.normal, self._gap_tol, reach))
            for t, c in zip(tracks, scene.contacts, strict=True)
        ]
        # each contact's faces as edge planes, in the face's frame: the environment face
        # in the start frame (fixed in the world), the object face in the object frame
        self._faces = [
            {
                kind: None if corners is None else _edge_planes(corners, c.normal)
                for kind, corners in ((_OBJECT, t.environment_face), (_WORLD, t.object_face))
            }
            for t, c in zip(tracks, scene.contacts, strict=True)
        ]
        # the contacts' start vectors stacked, (n, 3) each: every knot moves them at once
        self._p0, self._n0, self._t0 = (
            np.array([getattr(c, name) for c in scene.contacts], dtype=np.float64).reshape(-1, 3)
            for name in ("point", "normal", "tangent")
        )
        self._pending: list[list[Kind]] = []
        self._apart: list[bool] = []  # per contact at the last knot_scene: lifted off
        self._answers: dict[bytes, str] = {}  # moved scene -> "" or the failure
        self.last_failure = ""
        # the start is the scene AMP judged feasible, and the twist realizes the mode
        # there (the QP): knots whose moved scene is the start's (any translation, turns
        # about a table normal) need no second look
        start = self.knot_scene(np.eye(4))
        if start is not None:
            self._answers[self._key(*start)] = ""

    def __call__(self, motion: FloatArray) -> bool:
        """Whether the mode holds at a knot.

        Args:
            motion: The object frame at the knot in the start object frame, shape (4, 4)
                (``exp(t ξ)``).

        Returns:
            True when the contact set is unchanged (but for contacts that let go), the
            twist realizes the mode in the moved rows and Problem 7.1 is feasible there.
        """
        moved = self.knot_scene(motion)
        if moved is None:
            return False
        scene, twist = moved
        kinds, apart = self._pending, self._apart
        key = self._key(scene, twist) + bytes(apart)
        if key not in self._answers:
            self._answers[key] = self._judge(scene, twist, apart)
        self.last_failure = self._answers[key]
        if self.last_failure:
            return False
        self._kinds = kinds
        return True

    @staticmethod
    def _key(scene: Scene, twist: Twist) -> bytes:
        return _scene_key(scene) + (np.round(twist / KNOT_SAME_SCENE) + 0.0).tobytes()

    def _judge(self, scene: Scene, twist: Twist, apart: Sequence[bool]) -> str:
        """Velocity rows, then Problem 7.1, at a moved scene: ``""`` or why it fails.

        Args:
            scene: The moved scene.
            twist: The held twist, in the scene's frame.
            apart: Per environment contact, whether it is off its surface's plane on the
                free side (lifted off).
        """
        rows = scene_rows(scene)
        v = twist.copy()
        v[3:] *= rows.length_scale  # the rows' scaled coordinates
        tol = max(KNOT_SIGN_TOL * float(np.linalg.norm(v)), self._drift)  # m/s per unit row
        speeds = rows.N @ v > tol * np.linalg.norm(rows.N, axis=1)
        lifted = [c == "0" and bool(speeds[i] or apart[i]) for i, c in enumerate(self.cs)]
        cs, ss = _lift_off(self.cs, self.ss, lifted, scene.k)
        A_eq, A_ge = mode_cone(rows, cs, ss)
        if A_eq.shape[0]:
            eq = np.abs(A_eq @ v) > tol * np.linalg.norm(A_eq, axis=1)
            if np.any(eq):
                return "velocity: a contacting or sticking row is not 0"
        if A_ge.shape[0]:
            ge = A_ge @ v < -tol * np.linalg.norm(A_ge, axis=1)
            if np.any(ge):
                return "velocity: a separating or sliding row lost its sign"
        if not solve_feasibility(contact_dynamics(scene), cs, ss).feasible:
            return "force: Problem 7.1 is infeasible"
        return ""

    def knot_scene(self, motion: FloatArray) -> tuple[Scene, Twist] | None:
        """The scene and the twist at a knot, in :attr:`frame`; None if the contact set changed.

        Args:
            motion: The object frame at the knot in the start object frame, shape (4, 4).

        Returns:
            ``(scene, twist)``: the moved scene (environment and hand contacts, centre of
            mass, gravity) and the held twist, both in the knot's object frame or the
            world; None (with :attr:`last_failure` set) when a contacting contact left
            its surface or a separating one would penetrate. Commits nothing.
        """
        G = np.asarray(motion, dtype=np.float64)
        R = G[:3, :3]
        knot = _Knot(R, G[:3, 3], self._p0, self._n0, self._t0)
        contacts: list[Contact] = []
        self._pending, self._apart = [], []
        for i, (c, mode) in enumerate(zip(self.scene.contacts, self.cs, strict=True)):
            kinds = list(self._kinds[i])
            lifted = self._lifted(i, knot) if mode == "0" else None
            if lifted is not None:  # off its plane on the free side: judged as separating
                point, normal, tangent = lifted[:3]
            while kinds and lifted is None:
                followed = self._follow(i, kinds[0], knot)
                if followed is not None:
                    point, normal, tangent, gap, outside = followed
                    ok = gap >= -self._gap_tol
                    if mode == "0":
                        ok = ok and gap <= self._gap_tol and outside <= self._gap_tol
                    if ok:
                        break
                    if mode == "0" and isinstance(kinds[0], EdgeCrossing):
                        # the faces still overlap flush, but a corner of one came onto
                        # the other: a new patch vertex, the contact set changes
                        kinds = []
                        break
                kinds.pop(0)
            if not kinds:
                what = "left its surface" if mode == "0" else "would penetrate"
                self.last_failure = f"contact set: environment contact {i} {what}"
                return None
            self._pending.append(kinds)
            self._apart.append(lifted is not None)
            contacts.append(Contact(point=point, normal=normal, tangent=tangent, mu=c.mu))
        hands = tuple(self.scene.hand_contacts)  # sticking: fixed in the object frame
        gravity = R.T @ self.scene.gravity
        if self.gravity_snap is not None:
            gravity = np.asarray(self.gravity_snap(gravity), dtype=np.float64)
        scene = Scene(
            name=self.scene.name,
            dim=3,
            k=self.scene.k,
            contacts=tuple(contacts),
            hand_contacts=hands,
            mass=self.scene.mass,
            com=self.scene.com,
            gravity=gravity,
        )
        if self.frame == _OBJECT:
            return scene, self.twist.copy()
        T = self.pose @ G  # world from the knot's object frame
        return _to_frame(scene, T), twist_in_frame(self.twist, T)

    def _lifted(
        self, i: int, knot: _Knot
    ) -> tuple[FloatArray, FloatArray, FloatArray, float, float] | None:
        """Contacting contact ``i`` at a knot if it lifted off there (as :meth:`_follow`).

        No kind keeps it on its surface and, continuing as its first kind defined there
        (a crossing is not once the faces part), it is beyond the gap tolerance on the
        free side of the surface's plane: a contact that lets go, not one that slides off
        its face's extent or into the surface. None: it did not.
        """
        first = None  # the first kind defined at this knot
        for other in self._kinds[i]:
            followed = self._follow(i, other, knot)
            if followed is None:
                continue
            if abs(followed[3]) <= self._gap_tol and followed[4] <= self._gap_tol:
                return None
            first = followed if first is None else first
        return first if first is not None and first[3] > self._gap_tol else None

    def _follow(
        self, i: int, kind: Kind, knot: _Knot
    ) -> tuple[FloatArray, FloatArray, FloatArray, float, float] | None:
        """Environment contact ``i`` at a knot, continuing as ``kind``.

        Args:
            i: The contact's index.
            kind: How it continues.
            knot: The knot: its object frame's rotation and origin in the start object
                frame, and the contacts moved by it.

        Returns:
            Point, normal and tangent in the knot's object frame; the gap to the face's
            plane (m, positive: apart); how far (m) the point is off its face (outside the
            polygon; for a crossing, outside either segment or apart from the other edge),
            -inf when unbounded. None: a crossing of edges that became parallel, or whose
            faces part by more than the gap tolerance across the scene (no longer flush).
            The same answer (not a copy) for the same contact and kind at this knot.
        """
        key = (i, kind)
        if key in knot.followed:
            return knot.followed[key]
        contact = self.scene.contacts[i]
        p0, n0, t0 = contact.point, contact.normal, contact.tangent
        if isinstance(kind, EdgeCrossing):
            followed = self._follow_crossing(kind, n0, t0, knot.R, knot.t)
        else:
            face = self._faces[i][kind]
            if kind == _OBJECT:
                # fixed in the object; the environment's plane (p0, n0) is fixed in the world
                x = knot.x[i]  # the point in the start frame
                normal = knot.normal[i]
                point, tangent, gap = p0.copy(), knot.tangent(i), knot.gap[i]
            else:
                # fixed in the world: in the knot's object frame it is R^T (p0 - t); the
                # object face through p0 with inward normal n0 moves with the object
                x = point = knot.world_point[i]
                normal, tangent, gap = n0.copy(), t0.copy(), knot.world_gap[i]
            outside = -np.inf if face is None else _outside(x, face)
            followed = point, normal, tangent, float(gap), outside
        knot.followed[key] = followed
        return followed

    def _follow_crossing(
        self, kind: EdgeCrossing, n0: FloatArray, t0: FloatArray, R: FloatArray, t: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, float, float] | None:
        """An edge crossing at a knot (see :meth:`_follow`), in the start frame."""
        a, u = R @ kind.a + t, R @ (kind.b - kind.a)  # the object edge, moved
        c, w = kind.c, kind.d - kind.c  # the environment edge, fixed
        tilt = norm3(R @ n0 - n0)  # the object face's normal turned away
        if _parallel(u, w, self._gap_tol) or tilt * self.scene.length_scale > self._gap_tol:
            return None  # no crossing, or the faces part across the scene: not flush
        # closest points a + s u, c + r w of the two lines
        e = a - c
        uu, uw, ww = float(u @ u), float(u @ w), float(w @ w)
        det = uu * ww - uw * uw
        s = (uw * float(e @ w) - ww * float(e @ u)) / det
        r = (uu * float(e @ w) - uw * float(e @ u)) / det
        x, y = a + s * u, c + r * w
        lu, lw = np.sqrt(uu), np.sqrt(ww)
        outside = max(max(-s, s - 1.0) * lu, max(-r, r - 1.0) * lw, norm3(x - y))
        normal = R.T @ n0
        point = kind.a + s * (kind.b - kind.a)  # the object's point, knot object frame
        return point, normal, _project_tangent(t0, normal), float((x - c) @ n0), outside


def twist_in_frame(twist: Twist, pose: FloatArray) -> Twist:
    """A body twist expressed in another frame (the adjoint map).

    Args:
        twist: ``[v, w]``, shape (6,), object frame: velocity of the object point at the
            object origin and the angular velocity.
        pose: The object frame in the new frame, shape (4, 4).

    Returns:
        ``[v', w']``, shape (6,), new frame: velocity of the object point at the new
        frame's origin (``R v + p × R w``) and ``R w``.
    """
    R, p = pose[:3, :3], pose[:3, 3]
    w = R @ twist[3:]
    return np.concatenate([R @ twist[:3] + cross3(p, w), w])


# --------------------------------------------------------------------------- helpers


class _Knot:
    """One knot's motion ``(R, t)`` applied to every environment contact at once.

    The stacked products are computed as the per-contact ones (``R @ p + t``, ``R^T n``,
    ``(x - p) @ n``), to the last bit, so batching changes no answer.

    Attributes:
        R: Rotation of the knot's object frame in the start object frame, (3, 3).
        t: Its origin in the start object frame, (3,) (m).
        x: The contacts' start points moved with the object, start frame, (n, 3).
        normal: The contacts' start normals (fixed in the world), knot frame, (n, 3).
        projected: The start tangents (fixed in the object) projected onto the plane of
            ``normal`` (``t0 - (t0 · n) n``), (n, 3), and their lengths, (n,).
        gap: ``(x - p0) · n0`` per contact (m), (n,).
        world_point: The start points (fixed in the world), knot frame, (n, 3).
        world_gap: ``-(world_point - p0) · n0`` per contact (m), (n,).
        followed: ``(contact, kind)`` -> :meth:`ModeAlongPlan._follow`'s answer here.
    """

    __slots__ = (
        "R",
        "t",
        "x",
        "normal",
        "projected",
        "gap",
        "world_point",
        "world_gap",
        "followed",
    )

    def __init__(
        self, R: FloatArray, t: FloatArray, p0: FloatArray, n0: FloatArray, t0: FloatArray
    ) -> None:
        stacked, stacked_t = R[None], R.T[None]  # broadcast over the contacts
        self.R, self.t = R, t
        self.x = (stacked @ p0[:, :, None])[:, :, 0] + t
        self.normal = (stacked_t @ n0[:, :, None])[:, :, 0]
        along = t0 - (t0 * self.normal).sum(axis=1)[:, None] * self.normal
        self.projected = along, np.sqrt((along * along).sum(axis=1))
        self.gap = ((self.x - p0) * n0).sum(axis=1)
        self.world_point = (stacked_t @ (p0 - t)[:, :, None])[:, :, 0]
        self.world_gap = (-(self.world_point - p0) * n0).sum(axis=1)
        self.followed: dict[tuple[int, Kind], tuple | None] = {}

    def tangent(self, i: int) -> FloatArray:
        """Contact ``i``'s tangent at the knot, as :func:`_project_tangent` gives it."""
        along, size = self.projected[0][i], float(self.projected[1][i])
        return along / size if size > ZERO_VECTOR_TOL else default_tangent(self.normal[i])


def _lift_off(
    cs: ModeString, ss: ModeString, lifted: Sequence[bool], k: int
) -> tuple[ModeString, ModeString]:
    """The mode with the lifted contacting contacts separating (their ss characters dropped)."""
    out_cs, out_ss, slot = [], [], 0
    for c, up in zip(cs, lifted, strict=True):
        if c == "0":
            if not up:
                out_ss.append(ss[slot : slot + k])
            slot += k
        out_cs.append("+" if up else c)
    return "".join(out_cs), "".join(out_ss)


def _edges_through(
    corners: FloatArray, point: FloatArray, tol: float
) -> list[tuple[FloatArray, FloatArray]]:
    """The edges of a polygon within ``tol`` (m) of a point.

    Returns:
        ``(start, end)`` per edge, shape (3,) each; corners in order, shape (m, 3).
    """
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 3)
    found = []
    following = np.concatenate((corners[1:], corners[:1]))  # np.roll(corners, -1, axis=0)
    for a, b in zip(corners, following, strict=True):
        edge = b - a
        length2 = float(edge @ edge)
        if length2 == 0.0:
            continue
        s = min(1.0, max(0.0, float((point - a) @ edge) / length2))
        if norm3(a + s * edge - point) <= tol:
            found.append((a, b))
    return found


def _parallel(u: FloatArray, w: FloatArray, tol: float) -> bool:
    """Whether two segments (vectors, m) are parallel within ``tol`` (m).

    Along the shorter one the lines through a common point part by at most ``tol``: their
    crossing is then not defined to within ``tol``.
    """
    nu, nw = norm3(u), norm3(w)
    if min(nu, nw) <= ZERO_VECTOR_TOL:
        return True
    sine = norm3(cross3(u, w)) / (nu * nw)
    return sine * min(nu, nw) <= tol


def _project_tangent(tangent: FloatArray, normal: FloatArray) -> FloatArray:
    """The object-fixed tangent projected onto the plane of a moved normal, unit length."""
    t = tangent - float((tangent * normal).sum()) * normal  # the sums _Knot batches
    size = math.sqrt(float((t * t).sum()))
    return t / size if size > ZERO_VECTOR_TOL else default_tangent(normal)


def inside_polygon(point: FloatArray, corners: FloatArray, normal: FloatArray, tol: float) -> bool:
    """Whether a point projects into a convex polygon, within ``tol``.

    Args:
        point: Shape (3,) (m).
        corners: The polygon's corners in order, shape (m, 3), either winding about
            ``normal``, same frame.
        normal: The polygon's plane normal, shape (3,), unit.
        tol: Allowed distance (m) outside an edge; negative: inside by at least ``-tol``.

    Returns:
        Whether the point's distance outside every edge line is at most ``tol``
        (fewer than 3 corners: True).
    """
    planes = _edge_planes(corners, normal)
    return planes is None or _outside(point, planes) <= tol


def _edge_planes(corners: FloatArray, normal: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    """A convex polygon's edges as outward unit in-plane normals and offsets.

    The same faces come back at every primitive (the object's faces, the fixed boxes'
    faces), so answers are kept by the exact bytes of the corners and the normal (at most
    :data:`_EDGE_PLANES_KEPT`; the arrays returned are shared: read them only).

    Returns:
        ``(U, b)``, shapes (m, 3) and (m,): a point's distance outside is
        ``max(U p - b)``; None below 3 corners.
    """
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 3)
    if corners.shape[0] < 3:
        return None
    normal = np.asarray(normal, dtype=np.float64)
    key = corners.tobytes() + normal.tobytes()
    planes = _EDGE_PLANES.get(key)
    if planes is None:
        if len(_EDGE_PLANES) >= _EDGE_PLANES_KEPT:
            _EDGE_PLANES.clear()
        planes = _EDGE_PLANES[key] = _compute_edge_planes(corners, normal)
    return planes


def _compute_edge_planes(corners: FloatArray, normal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """:func:`_edge_planes` without the memo; corners (m >= 3, 3), normal (3,)."""
    edges = np.concatenate((corners[1:], corners[:1])) - corners
    # in-plane normals of the edges, edge x normal (outward for one winding)
    n0, n1, n2 = (float(c) for c in normal)
    outward = np.empty_like(edges)
    outward[:, 0] = edges[:, 1] * n2 - edges[:, 2] * n1
    outward[:, 1] = edges[:, 2] * n0 - edges[:, 0] * n2
    outward[:, 2] = edges[:, 0] * n1 - edges[:, 1] * n0
    lengths = np.sqrt(np.einsum("ij,ij->i", outward, outward))
    lengths[lengths == 0.0] = 1.0
    if float(np.einsum("ij,ij->", outward, corners - corners.mean(axis=0))) < 0.0:
        outward = -outward  # the other winding
    unit = outward / lengths[:, None]
    return unit, np.einsum("ij,ij->i", unit, corners)


def _outside(point: FloatArray, planes: tuple[FloatArray, FloatArray]) -> float:
    """Distance (m) of a point outside a polygon's edge lines (negative: inside)."""
    unit, offsets = planes
    return float((unit @ point - offsets).max())


def _to_frame(scene: Scene, pose: FloatArray) -> Scene:
    """A scene's vectors mapped by a rigid transform (points by the pose, directions by R)."""
    R, p = pose[:3, :3], pose[:3, 3]

    def moved(c: Contact) -> dict[str, FloatArray]:
        return {"point": R @ c.point + p, "normal": R @ c.normal, "tangent": R @ c.tangent}

    return Scene(
        name=scene.name,
        dim=3,
        k=scene.k,
        contacts=tuple(Contact(**moved(c), mu=c.mu) for c in scene.contacts),
        hand_contacts=tuple(
            HandContact(
                **moved(h),
                mu=h.mu,
                max_normal_force=h.max_normal_force,
                torsional_friction=h.torsional_friction,
            )
            for h in scene.hand_contacts
        ),
        mass=scene.mass,
        com=R @ scene.com + p,
        gravity=R @ scene.gravity,
    )


def _scene_key(scene: Scene) -> bytes:
    """The moved scene on the :data:`~amp_gym.tolerances.KNOT_SAME_SCENE` grid."""
    vectors = [
        v for c in (*scene.contacts, *scene.hand_contacts) for v in (c.point, c.normal, c.tangent)
    ]
    values = np.array([*vectors, scene.gravity, scene.com], dtype=np.float64).ravel()
    return (np.round(values / KNOT_SAME_SCENE) + 0.0).tobytes()
