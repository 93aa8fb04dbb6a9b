"""Contacting–separating modes by polar convex hull and face lattice (AMP Alg. 1).

The cs-modes are the faces of the cone ``C = {v : N v >= 0}``. Alg. 1 finds a point ``r``
in its relative interior by LP (none when a least-squares point is already strictly
inside), splits the rows into the always-contacting ``N_c`` (zero at ``r``: the cone's
implicit equalities) and the rest, works in ``Null(N_c)``, removes the lineality space
and merges parallel rows (Alg. 6), and takes the polar: with
``K = {y : U y >= 0}`` pointed and full-dimensional and ``z = U r > 0``, the points
``p_i = U_i / z_i`` lie on the hyperplane ``{y : r · y = 1}`` and span the polytope
``P* = conv(p_i)`` (a cross-section of the dual cone ``K* = cone(U_i)``). A face of
``P*`` with point set ``G`` is the cs-mode whose contacting rows are ``G`` (plus
``N_c``); the empty face is the whole cone, ``P*`` itself the lineality space.
The face lattice of ``P*`` comes from its point–facet incidences by the closure
algorithm of Kaibel and Pfetsch (2002), rank by rank.
How it follows the paper, its departures and its numerics:
docs/algorithms.md#cs-modes-polar-convex-hull-and-face-lattice-alg-1.

- Departure: the offsets are ``z = U r > 0`` (the paper's ``z = -N̂ r`` reads ``N v <= 0``) (docs/algorithms.md#cs-modes-polar-convex-hull-and-face-lattice-alg-1).
- Departure: point–facet incidences come from the signs of the input rows at each facet's extreme ray, not from Qhull (docs/algorithms.md#cs-modes-polar-convex-hull-and-face-lattice-alg-1).
- Departure: existence and rank follow the existence rule of every enumerator, with a local completion search near degenerate input (docs/algorithms.md#cs-modes-polar-convex-hull-and-face-lattice-alg-1).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from amp_gym.bitsets import bits, bits_rows, unbits
from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes.face_lattice import face_lattice_closure
from amp_gym.modes.interior import certify_faces, positive_alone, relative_interior_point
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import face_dims, null_space, preprocess_rows
from amp_gym.modes.signs import sign_array
from amp_gym.tolerances import INTERIOR_MARGIN, RANK_TOL
from amp_gym.types import FloatArray

__all__ = [
    "enumerate_cs_hull",
    "polar_points",
    "CompletionStats",
    "COMPLETION_STATS",
    "MAX_COMPLETION_LPS",
]

_ZERO, _PLUS = ord("0"), ord("+")

#: The most existence LPs one call's completion search (:func:`_complete`) may spend. It
#: runs only on near-degenerate input (never on exact or snapped scenes); on 300 noisy
#: boxes of ``tests/modes`` it spent up to 462 (a budget of 256 lost faces on 5 of them).
#: Past the budget the search stops with a ``RuntimeWarning``: the lattice may then miss
#: faces that exist only through the existence rule's snapping (``amp_gym.tolerances``).
MAX_COMPLETION_LPS = 1024


@dataclass
class CompletionStats:
    """Cumulative record of Alg. 1's completion search, the one non-exact path of the hull.

    Attributes:
        n_calls: :func:`enumerate_cs_hull` calls.
        n_completions: Calls whose lattice was not certified exactly, so that the search
            of :func:`_complete` ran.
        n_truncated: Searches stopped by the budget (:data:`MAX_COMPLETION_LPS`).
        n_lps: Existence LPs the searches solved.
        n_found: Faces they added.
        time_ms: Wall time spent in them (ms).
    """

    n_calls: int = 0
    n_completions: int = 0
    n_truncated: int = 0
    n_lps: int = 0
    n_found: int = 0
    time_ms: float = 0.0

    def snapshot(self) -> dict[str, float]:
        """The counters as a dict (subtract two snapshots to measure a stretch of work)."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    def reset(self) -> None:
        """Set every counter to zero."""
        for k in self.__dataclass_fields__:
            setattr(self, k, type(getattr(self, k))())


#: The process-wide record every :func:`enumerate_cs_hull` call adds to.
COMPLETION_STATS = CompletionStats()


def enumerate_cs_hull(N: FloatArray, max_completion_lps: int = MAX_COMPLETION_LPS) -> Lattice:
    """cs-modes as the face lattice of the cone ``{v : N v >= 0}`` (AMP Alg. 1).

    Args:
        N: Normal rows, shape (n_contacts, d); ``N v >= 0`` is non-penetration. Any
            coordinates (``enumerate_modes`` passes length-scaled rows).
        max_completion_lps: Budget of the completion search on near-degenerate input
            (:data:`MAX_COMPLETION_LPS`); what it spends is added to
            :data:`COMPLETION_STATS`.

    Returns:
        The cs lattice: one element per face, its sign string over the rows of N
        (``'0'`` contacting, ``'+'`` separating), its dimension in velocity space (rank),
        an interior twist, shape (n_modes, d), in the coordinates N acts on, and the
        covering relations.

    Raises:
        DegenerateGeometryError: N is not a 2-D array, or the polar hull is numerically
            degenerate beyond what Alg. 6 snaps (Qhull refuses it).
    """
    N = np.asarray(N, dtype=np.float64)
    if N.ndim != 2:
        raise DegenerateGeometryError(f"N: expected a 2-D array of rows, got shape {N.shape}")
    n, d = N.shape
    COMPLETION_STATS.n_calls += 1
    budget = int(max_completion_lps)

    # 1. Relative-interior point; rows never positive are the implicit equalities N_c.
    r, positive, bound = relative_interior_point(N, return_bound=True)
    # rows the interior point's LPs already decided one by one (see _loose_equalities)
    decided = ~positive if bound <= INTERIOR_MARGIN else np.zeros(n, dtype=bool)
    while True:
        if not np.any(positive):
            return _all_contacting(N, decided, budget)
        sep = np.flatnonzero(positive)
        con = np.flatnonzero(~positive)

        # 2. Work in Null(N_c): x-coordinates with v = B x.
        B = null_space(N[con]) if con.size else np.eye(d)  # (d, d1)

        # 3. Alg. 6 on the separable rows (all halfspaces): drops the lineality space
        #    (column-space projection) and merges parallel (duplicate) rows.
        reduced = preprocess_rows(
            N[sep] @ B, np.ones(sep.size, dtype=bool), row_scale=np.linalg.norm(N[sep], axis=1)
        )
        if np.any(reduced.row_map < 0):
            # Positive at r only through implicit equalities that are positive below the
            # margin there: such a row vanishes on Null(N_c), so it is one of them.
            positive[sep[reduced.row_map < 0]] = False
            continue
        U = reduced.rows  # (m, d2), unit rows; y-coordinates with v = lift @ y
        m, d2 = U.shape
        if d2 == 0:
            raise DegenerateGeometryError(
                "N: rows positive at the interior point vanish on Null(N_c); the cone is "
                "numerically degenerate"
            )
        lift = B @ reduced.basis  # (d, d2), orthonormal columns

        # 4. Polar: the interior point in y-coordinates, offsets z = U r > 0.
        r_y = lift.T @ r
        if np.any(sign_array(U, r_y) <= 0):  # projection onto Null(N_c) lost strictness
            r_y, strict = relative_interior_point(U)
            if not np.all(strict):  # the same: implicit equalities of the reduced cone
                positive[sep[~strict[reduced.row_map]]] = False
                continue
        break
    # One input row represents each reduced row: signs are decided on input rows.
    rep = sep[np.unique(reduced.row_map, return_index=True)[1]]  # (m,)

    # 5. Convex hull of the polar points -> extreme rays of K (one per facet of P*).
    rays_y = _extreme_rays(polar_points(U, r_y), r_y)  # (n_fac, d2)
    rays = rays_y @ lift.T  # (n_fac, d), unit rows
    incidence, rays, nested = _facet_incidence(N[rep], rays)  # (m, n_fac) bool

    # 6. Face lattice of P* by Kaibel–Pfetsch closure.
    pts_bits, fac_bits, _, covers = face_lattice_closure(incidence)
    face_pts = unbits(pts_bits, m)  # (k_faces, m)
    face_fac = unbits(fac_bits, rays.shape[0])  # (k_faces, n_fac)

    # 7. Map polar faces to cone faces: contacting rows, interior point, existence, rank.
    k_faces = face_pts.shape[0]
    contacting = np.zeros((k_faces, n), dtype=bool)
    contacting[:, con] = True
    contacting[:, sep] = face_pts[:, reduced.row_map]
    points = face_fac.astype(np.float64) @ rays  # (k_faces, d): sum of the face's rays
    scale = np.max(np.abs(points), axis=1)
    points[scale > 0] /= scale[scale > 0, None]
    ray_sums = points
    exists, points = certify_faces(N, np.where(contacting, 0, 1), points)
    ranks = face_dims(N, contacting)
    # Polar cover G ⊂ H (H one level up) is the cone cover H < G.
    pairs = np.array(covers, dtype=np.int64).reshape(-1, 2)  # (low, high) polar
    up: list[list[int]] | None = None  # None: the order's covers (near-degenerate input)
    loose = _loose_equalities(N, con, decided)  # implicit equalities the search must try
    exact = (
        not loose
        and not _snaps_lineality(N[sep] @ B)
        and not nested
        and np.all(exists)
        and np.array_equal(points, ray_sums)  # every face certified by its ray sum
        and np.all(ranks[pairs[:, 0]] == ranks[pairs[:, 1]] + 1)
    )
    if exact:
        up = [[] for _ in range(k_faces)]
        for low, high in covers:
            up[high].append(low)
    rejected = contacting[~exists]
    keep = np.flatnonzero(exists)
    if keep.size < k_faces:
        contacting, ranks, points = contacting[keep], ranks[keep], points[keep]
    if not exact:
        # 8. Near-degenerate input: the faces of the existence rule need not be those of
        #    one polytope; search around the certified faces for the rest.
        groups = [sep[reduced.row_map == g] for g in range(m)] + [np.array([i]) for i in loose]
        contacting, points, ranks = _complete(
            N, groups, contacting, points, ranks, rejected, budget
        )
    return Lattice(_mode_strings(contacting), ranks, points, up)


def polar_points(U: FloatArray, r: FloatArray) -> FloatArray:
    """The polar points ``p_i = U_i / (U_i · r)`` of the cone ``{y : U y >= 0}``.

    They lie on the hyperplane ``{y : r · y = 1}``; their convex hull is the cross-section
    of the dual cone ``cone(U_i)`` there, whose faces are the cone's faces, reversed.

    Args:
        U: Rows, shape (m, d2), each strictly positive at r.
        r: Interior point of the cone, shape (d2,).

    Returns:
        Shape (m, d2).
    """
    z = U @ r
    return U / z[:, None]


# --------------------------------------------------------------------------- helpers


def _mode_strings(contacting: np.ndarray) -> list[str]:
    """cs-mode strings of contacting masks, shape (n_modes, n_contacts): '0' contacting."""
    n = contacting.shape[1]
    raw = np.where(contacting, _ZERO, _PLUS).astype(np.uint8).tobytes().decode("ascii")
    return [raw[i * n : (i + 1) * n] for i in range(contacting.shape[0])]


def _all_contacting(N: FloatArray, decided: np.ndarray, budget: int) -> Lattice:
    """The cone is a linear subspace: one mode, every contact contacting.

    Unless a row can be positive by the existence rule's margin on its own (see
    :func:`_loose_equalities`; ``decided`` as there): the search of :func:`_complete` then
    starts from there.
    """
    n, d = N.shape
    contacting = np.ones((1, n), dtype=bool)
    points, ranks = np.zeros((1, d)), face_dims(N, contacting)
    loose = _loose_equalities(N, np.arange(n), decided)
    if loose:
        groups = [np.array([i]) for i in loose]
        empty = np.zeros((0, n), dtype=bool)
        contacting, points, ranks = _complete(N, groups, contacting, points, ranks, empty, budget)
    return Lattice(_mode_strings(contacting), ranks, points)


def _loose_equalities(N: FloatArray, con: np.ndarray, decided: np.ndarray) -> list[int]:
    """The implicit equalities that can be positive alone with a margin above the rule's.

    :func:`~amp_gym.modes.interior.relative_interior_point` decides which rows are
    implicit equalities by LPs that maximize a *sum* of margins; a row whose own largest
    margin (the others kept >= 0) is just above ``INTERIOR_MARGIN`` can still fall below
    it there, and the existence rule then accepts faces with that row separating. When
    its last LP's optimum is at most the margin, that bounds every row it left (exact
    input, the common case): those rows are ``decided`` and need no LP of their own.

    Args:
        N: Normal rows, shape (n_contacts, d).
        con: Indices of the implicit equalities.
        decided: Shape (n_contacts,): rows known to reach at most ``INTERIOR_MARGIN``.

    Returns:
        The rows of ``con`` whose largest margin exceeds ``INTERIOR_MARGIN``
        (:func:`~amp_gym.modes.interior.positive_alone`).
    """
    con = np.asarray(con, dtype=np.int64)
    con = con[~decided[con]]
    return [int(i) for i in con[positive_alone(N, con)]] if con.size else []


def _extreme_rays(p: FloatArray, r: FloatArray) -> FloatArray:
    """Extreme rays of ``{y : U y >= 0}``, one per facet of the polar polytope ``conv(p)``.

    The points lie on ``{y : r · y = 1}``; in an orthonormal basis W of ``r^⊥`` they are
    ``q = p W`` (shape (m, e), e = d2 - 1) and span it affinely. A facet
    ``a · q + b = 0`` (inside ``<= 0``) is the linear form ``y ↦ -(W a + b r) · y``,
    zero on the facet's points and positive on the others: its extreme ray.

    Args:
        p: Polar points, shape (m, d2).
        r: Interior point, shape (d2,).

    Returns:
        Unit rays, shape (n_facets, d2) (triangulated pieces of one facet repeat).

    Raises:
        DegenerateGeometryError: Qhull refuses the points.
    """
    d2 = r.shape[0]
    if d2 == 1:  # P* is one point; its only facet is the empty face, its ray is r itself
        return np.sign(r).reshape(1, 1)
    W = _orthogonal_complement(r)  # (d2, e)
    q = p @ W
    e = W.shape[1]
    if e == 1:  # a segment: facets are its two ends (scipy's Qhull needs >= 2-D)
        t = q[:, 0]
        equations = np.array([[-1.0, t.min()], [1.0, -t.max()]])
    else:
        try:
            # Qhull convention: equations are [normal, offset], normal · q + offset <= 0
            # inside; scipy triangulates ("Qt"), so a non-simplicial facet comes in pieces.
            equations = ConvexHull(q).equations
        except QhullError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
            raise DegenerateGeometryError(
                f"N: the polar points of the cone are degenerate for Qhull ({first})"
            ) from None
    rays = -(equations[:, :e] @ W.T + equations[:, e:] * r[None, :])
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def _orthogonal_complement(r: FloatArray) -> FloatArray:
    """Orthonormal basis of ``r^⊥``, shape (d2, d2 - 1), by one Householder reflection."""
    u = r / np.linalg.norm(r)
    u[0] += 1.0 if u[0] >= 0 else -1.0  # reflect r onto ∓e_0; no cancellation
    H = np.eye(r.shape[0]) - np.outer(u, u) * (2.0 / (u @ u))
    return H[:, 1:]


def _snaps_lineality(A: FloatArray) -> bool:
    """Whether Alg. 6's column space drops a singular value of A that is not round-off.

    Dropping ``σ <= RANK_TOL σ_max`` moves a face's twist by up to ``σ / σ_min`` of its own
    zero rows (``σ_min > RANK_TOL``), which stays below ``INTERIOR_MARGIN`` only when
    ``σ <= RANK_TOL INTERIOR_MARGIN σ_max / d``; a larger dropped value can hide faces.

    Args:
        A: The separable rows in ``Null(N_c)`` coordinates, shape (m, d1).
    """
    if A.size == 0:
        return False
    s = np.linalg.svd(A, compute_uv=False)
    low = RANK_TOL * INTERIOR_MARGIN * s[0] / A.shape[1]
    return bool(np.any((s > low) & (s <= RANK_TOL * s[0])))


def _facet_incidence(A: FloatArray, rays: FloatArray) -> tuple[np.ndarray, FloatArray, bool]:
    """Which rows vanish on which extreme ray, decided by the one sign function.

    Duplicate zero sets (pieces of one triangulated facet) merge. A zero set contained in
    another one is kept: two extreme rays can be far apart (margins far above
    ``INTERIOR_MARGIN`` on the rows that tell them apart) while the sign function reads
    one's zero rows as a subset of the other's (a row within ``SIGN_TOL`` of zero at one
    of them). Dropping the smaller set, as this function once did, lost genuine faces on
    noisy boxes; the existence rule decides instead.

    Args:
        A: One input row per reduced row, shape (m, d).
        rays: Candidate extreme rays in the coordinates of A, shape (n_cand, d).

    Returns:
        ``(incidence, rays, nested)``: shape (m, n_facets) bool, one ray per facet,
        shape (n_facets, d), in first-seen order, and whether some zero set is contained
        in another (the incidences are then not a polytope's).
    """
    m, n_cand = A.shape[0], rays.shape[0]
    # |A_i · ρ| <= SIGN_TOL ‖A_i‖ ‖ρ‖ is symmetric in (A_i, ρ): loop over the shorter side.
    if m <= n_cand:
        signs = np.array([sign_array(rays, a) for a in A]).reshape(m, n_cand)
    else:
        signs = np.array([sign_array(A, ray) for ray in rays]).reshape(n_cand, m).T
    assert np.all(signs >= 0), "cs_hull: an extreme ray violates N v >= 0"
    zero = signs == 0  # (m, n_cand)
    first: dict[int, int] = {}  # zero set (bitset over rows) -> first candidate with it
    for f, key in enumerate(bits_rows(zero.T)):
        first.setdefault(key, f)
    nested = any(o != key and key & o == key for key in first for o in first)
    keep = list(first.values())
    return zero[:, keep], rays[keep], nested


def _complete(
    N: FloatArray,
    groups: list[np.ndarray],
    contacting: np.ndarray,
    points: FloatArray,
    ranks: np.ndarray,
    rejected: np.ndarray,
    budget: int,
) -> tuple[np.ndarray, FloatArray, np.ndarray]:
    """Add the faces of the existence rule one row group away from the known ones.

    On near-degenerate input (offsets of one to a thousand ``INTERIOR_MARGIN``) the
    existence rule, which snaps each face's zero rows on its own, accepts faces that the
    polytope of the hull does not have: Alg. 6 snaps the lineality space of *all* rows
    (a singular value ``<= RANK_TOL`` can be the product of two gaps of a hundred
    ``RANK_TOL``, while a face whose zero rows have such a gap has margins of a hundred
    ``INTERIOR_MARGIN``), and rows within
    ``SIGN_TOL`` of an extreme ray join its zero set. Those faces differ from a known
    face in one row group (the rows of one reduced row, which agree on every face): each
    such sign vector not yet known is certified by the existence rule's LP
    (:func:`~amp_gym.modes.interior.certify_faces`), and the search repeats from the new
    faces until none is found, or until ``budget`` LPs are spent (then it warns). The
    search is recorded in :data:`COMPLETION_STATS`.

    Args:
        N: Normal rows, shape (n_contacts, d).
        groups: Input rows of each reduced (separable) row.
        contacting: The known faces' contacting masks, shape (n_faces, n_contacts).
        points: Their interior twists, shape (n_faces, d).
        ranks: Their ranks, shape (n_faces,).
        rejected: Contacting masks the existence rule already rejected, shape (k, n_contacts).
        budget: The most existence LPs to spend.

    Returns:
        ``(contacting, points, ranks)`` with the new faces appended.
    """
    t0 = time.perf_counter()
    n, d = N.shape
    known = {bits(c) for c in contacting} | {bits(c) for c in rejected}
    out_c, out_p, out_r = [contacting], [points], [ranks]
    frontier = contacting
    spent, truncated = 0, False
    while frontier.shape[0]:
        fresh = []
        for c in frontier:
            for g in groups:
                flip = c.copy()
                flip[g] = not c[g[0]]
                key = bits(flip)
                if key not in known:
                    known.add(key)
                    fresh.append(flip)
        if not fresh:
            break
        if spent + len(fresh) > budget:
            fresh, truncated = fresh[: budget - spent], True
            if not fresh:
                break
        spent += len(fresh)
        cand = np.array(fresh, dtype=bool).reshape(-1, n)
        ok, pts = certify_faces(N, np.where(cand, 0, 1), np.zeros((cand.shape[0], d)))
        frontier = cand[ok]
        out_c.append(frontier)
        out_p.append(pts[ok])
        out_r.append(face_dims(N, frontier))
        if truncated:
            break
    stats = COMPLETION_STATS
    stats.n_completions += 1
    stats.n_truncated += int(truncated)
    stats.n_lps += spent
    stats.n_found += sum(len(c) for c in out_c[1:])
    stats.time_ms += 1e3 * (time.perf_counter() - t0)
    if truncated:
        warnings.warn(
            f"cs_hull: the completion search on near-degenerate rows stopped after its "
            f"budget of {budget} existence LPs (N: {n} rows); faces that exist only "
            "through the existence rule's snapping may be missing (snap the input)",
            RuntimeWarning,
            stacklevel=3,
        )
    return np.vstack(out_c), np.vstack(out_p), np.concatenate(out_r)
