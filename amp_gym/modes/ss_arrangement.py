"""Sliding–sticking modes by incremental partial hyperplane arrangement (AMP Alg. 3).

For a cs-mode the ss-modes are the faces of ``Null(N_c) ∩ H(N_s, 0) ∩ A(T_c)`` whose
separating rows are strictly positive (AMP Thm. 3.6.1, Eq. 25). The rows ``[N_s; T_c]`` are
projected onto ``Null(N_c)`` and preprocessed (Alg. 6), which makes the arrangement
*essential*: every face but the minimal one, ``{0}``, is a pointed polyhedral cone and is
determined by its extreme rays. The face poset is then built the way Edelsbrunner's
incremental algorithm builds an arrangement (Edelsbrunner 2005, Procedures 7.3–7.5) on its
incidence graph, with rays in the role of vertices (the arrangement cut by the unit sphere)
and 2-faces in the role of edges: initialised from independent rows (orthant faces), each
remaining row inserted by colouring the rays and splitting the faces it cuts, and the faces
positive on every ``N_s`` row read off. :func:`enumerate_ss_arrangement_all` runs it for
every cs-mode of a scene with the per-cs-mode set-up batched.
How it follows the paper, its departures and its numerics:
docs/algorithms.md#ss-modes-incremental-partial-hyperplane-arrangement-alg-3.

- Departure: when ``rank(N_s) = d_eff`` the remaining ``N_s`` rows are inserted as halfspaces instead of the paper's polar convex hull (docs/algorithms.md#ss-modes-incremental-partial-hyperplane-arrangement-alg-3).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass
from typing import cast

import numpy as np

from amp_gym.bitsets import bits, unbits
from amp_gym.modes.interior import certify_faces, certify_faces_many
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.preprocess import (
    ProjectedRows,
    ReducedRows,
    preprocess_rows_all,
    project_rows_all,
)
from amp_gym.modes.signs import sign_array, sign_strings
from amp_gym.tolerances import COLOURING_FINEST_TOL, COLOURING_REFINE, RANK_TOL, SIGN_TOL
from amp_gym.types import FloatArray

__all__ = ["enumerate_ss_arrangement", "enumerate_ss_arrangement_all", "PartialArrangement"]

_RED = 2  # colour of a face cut by the inserted hyperplane (the others are -1, 0, +1)


def enumerate_ss_arrangement(
    N: FloatArray, T: FloatArray, cs_mode: str, k: int, tol: float = SIGN_TOL
) -> Lattice:
    """ss-modes of one cs-mode by the partial hyperplane arrangement (AMP Alg. 3).

    Args:
        N: Normal rows, shape (n_contacts, d); ``N v >= 0`` is non-penetration.
        T: Tangent rows, shape (n_contacts * k, d), contact-major (row ``i * k + j``).
        cs_mode: One character per contact, ``'0'`` contacting, ``'+'`` separating.
        k: Tangent rows per contact.
        tol: Relative tolerance of the colouring (module docstring): a reduced point x is
            on the hyperplane of the unit reduced row h when ``|h · x| <= tol ‖x‖``.

    Returns:
        The ss lattice of ``cs_mode``: sign vectors over the tangent rows of its contacting
        contacts (scene order, k per contact), ranks = face dimensions in the d-dimensional
        twist space, interior points, shape (n_modes, d), in the coordinates N acts on
        (each with ``N_c v = 0``, ``N_s v > 0`` and exactly its sign vector), and covers.
        Empty when no velocity keeps ``N_c v = 0`` with ``N_s v > 0`` (not a cs-mode).
    """
    return enumerate_ss_arrangement_all(N, T, [cs_mode], k, tol)[cs_mode]


def enumerate_ss_arrangement_all(
    N: FloatArray, T: FloatArray, cs_modes: list[str], k: int, tol: float = SIGN_TOL
) -> dict[str, Lattice]:
    """ss-modes of many cs-modes of one scene (Alg. 3 for each), the set-up shared.

    The null-space projections (Alg. 3 line 3) and the column spaces of Alg. 6 are taken
    for all cs-modes in one batched SVD per matrix shape; each lattice is then the one
    :func:`enumerate_ss_arrangement` gives for that cs-mode alone (bitwise: LAPACK factors
    each matrix of a stack on its own).

    Args:
        N: Normal rows, shape (n_contacts, d).
        T: Tangent rows, shape (n_contacts * k, d), contact-major.
        cs_modes: The cs-modes, one ``'0'``/``'+'`` per contact each.
        k: Tangent rows per contact.
        tol: Relative tolerance of the colouring (as for :func:`enumerate_ss_arrangement`).

    Returns:
        cs-mode -> its ss lattice.
    """
    N = np.asarray(N, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    d = N.shape[1]
    # Alg. 3 line 3: coordinates of Null(N_c) (B, shape (d, d0)); H = [N_s; T_c] B.
    projected = project_rows_all(N, T, list(cs_modes), k)
    # Alg. 3 line 4: Alg. 6, halfspaces (N_s) first so that T_c rows merge into them; a
    # row in the span of N_c (relative to its own norm) vanishes on Null(N_c).
    reduced = preprocess_rows_all(
        [proj.H for _, _, proj in projected],
        [np.arange(proj.A.shape[0]) < n_s for _, n_s, proj in projected],
        row_scales=[proj.norm_A for _, _, proj in projected],
    )
    out: dict[str, Lattice] = {}
    pending: dict[str, _Candidates] = {}
    for cs_mode, (N_c, n_s, proj), R in zip(cs_modes, projected, reduced, strict=True):
        found = _ss_candidates(cs_mode, N_c, n_s, proj, R, d, tol)
        if isinstance(found, Lattice):
            out[cs_mode] = found
        else:
            pending[cs_mode] = found
    # The existence rule for every cs-mode's candidates at once (stacked by shape).
    certified = certify_faces_many([c.problem for c in pending.values()])
    for (cs_mode, cand), (ok, twists) in zip(pending.items(), certified, strict=True):
        out[cs_mode] = cand.lattice(ok, twists)
    return {m: out[m] for m in cs_modes}


def _ss_candidates(
    cs_mode: str,
    N_c: FloatArray,
    n_s: int,
    proj: ProjectedRows,
    R: ReducedRows,
    d: int,
    tol: float,
) -> Lattice | _Candidates:
    """One cs-mode's candidate ss-modes (Alg. 3 from line 5), or its lattice if it has none."""
    if (R.row_map[:n_s] < 0).any():
        # A separating row vanishes on Null(N_c): N_s v > 0 is impossible.
        return _empty(d)
    if R.one_sided.all():
        # Every tangent row vanished or merged into a halfspace: no arrangement to build.
        cone = _cone_interior(R, proj.B, proj.A, N_c, n_s, tol)
        if cone is not None:
            return cone
    arrangement = PartialArrangement(R.rows, R.one_sided, tol=tol)
    if arrangement.n_inconsistent:
        warnings.warn(
            f"ss arrangement of cs-mode {cs_mode!r}: {arrangement.n_inconsistent} row "
            "insertion(s) coloured the arrangement inconsistently (input within the sign "
            "tolerance of a degeneracy); the ss lattice may miss or merge faces",
            stacklevel=3,
        )
    return arrangement.ss_candidates(R, proj.B, proj.A, N_c, n_s)


class PartialArrangement:
    """Face poset of a central partial hyperplane arrangement, built incrementally.

    The faces of ``{x : a_i · x >= 0, i one-sided} ∩ A(rows)`` in ``R^r``, for unit rows
    spanning ``R^r`` (an essential arrangement, as Alg. 6 leaves it). Every face is stored
    as the bitset of its extreme rays (the minimal face ``{0}`` has none), its dimension,
    its sign vector (two bitsets over the rows) and its facets (``down``).

    Args:
        rows: Unit rows, shape (m_rows, r), spanning ``R^r``.
        one_sided: Shape (m_rows,), which rows are halfspaces ``row · x >= 0``.
        tol: Relative sign tolerance for colouring rays against each row, a scalar or
            shape (m_rows,).

    Raises:
        ValueError: The rows do not have rank r.
    """

    def __init__(
        self, rows: FloatArray, one_sided: np.ndarray, tol: float | FloatArray = SIGN_TOL
    ) -> None:
        self.rows = np.asarray(rows, dtype=np.float64)
        self.one_sided = np.asarray(one_sided, dtype=bool)
        m_rows, r = self.rows.shape
        self.tol = np.broadcast_to(np.asarray(tol, dtype=np.float64), (m_rows,))
        self.dim_space = r
        #: Ray coordinates, shape (capacity, r); the first ``n_rays`` are used.
        self._X = np.zeros((max(4 * r, 8), r))
        #: Norm of each ray as computed (``np.linalg.norm(rays, axis=1)``, bitwise), shape
        #: (capacity,): the colouring's scale, kept instead of recomputed per insertion.
        self._X_norms = np.zeros(self._X.shape[0])
        self.n_rays = 0
        # Per face: ray bitset, dimension, '+' rows bitset, '-' rows bitset, facets.
        self.face_rays: list[int] = []
        self.face_dim: list[int] = []
        self.face_pos: list[int] = []
        self.face_neg: list[int] = []
        self.face_down: list[list[int]] = []
        #: Ids of the faces of the current arrangement.
        self.active: list[int] = []
        #: Insertions whose colouring no arrangement realizes (a cut face with a facet in
        #: the new hyperplane, or a cut 2-face with more than two rays) even at the finest
        #: tolerance :meth:`insert` refines to; the enumerator warns when it is not 0. At
        #: ``SIGN_TOL`` this happens within the tolerance of a degeneracy (boxes flush
        #: against planes with a simulator's offsets); refining resolved every such case
        #: seen (module docstring; ``tests/modes/test_ss_colouring.py``), so it has not
        #: been non-zero since.
        self.n_inconsistent = 0
        #: Insertions that refined their colouring tolerance to become realizable.
        self.n_refined = 0
        basis = _independent_rows(self.rows, self.one_sided, r)
        if len(basis) != r:
            raise ValueError(f"rows: rank {len(basis)} < {r} columns; preprocess them first")
        self._init_orthants(basis)
        chosen = set(basis)
        rest = [i for i in range(m_rows) if i not in chosen]
        for j in sorted(rest, key=lambda i: not self.one_sided[i]):  # halfspaces first
            self.insert(j)

    # ------------------------------------------------------------------ construction
    @property
    def rays(self) -> FloatArray:
        """Unit ray coordinates, shape (n_rays, r) (rays of dropped faces included)."""
        return self._X[: self.n_rays]

    def _reserve(self, c: int) -> None:
        """Room for c more rays (capacity doubled as needed)."""
        while self.n_rays + c > self._X.shape[0]:
            self._X = np.vstack([self._X, np.zeros_like(self._X)])
            self._X_norms = np.concatenate([self._X_norms, np.zeros_like(self._X_norms)])

    def _new_ray(self, x: FloatArray) -> int:
        """Append the ray ``x / ‖x‖``, shape (r,); its id."""
        self._reserve(1)
        ray = x / np.sqrt(x @ x)
        self._X[self.n_rays] = ray
        # norm(rays, axis=1) reduces each row on its own: the same sum as this row's
        self._X_norms[self.n_rays] = np.sqrt(np.add.reduce(ray * ray))
        self.n_rays += 1
        return self.n_rays - 1

    def _new_rays(self, x: FloatArray) -> int:
        """Append the rays ``x / ‖x‖``, shape (c, r), as :meth:`_new_ray` each; the first id.

        Each row is divided by the square root of its own ``x @ x``, as one at a time.
        """
        c = x.shape[0]
        self._reserve(c)
        scale = np.array([np.sqrt(row @ row) for row in x])
        new = x / scale[:, None]
        first = self.n_rays
        self._X[first : first + c] = new
        self._X_norms[first : first + c] = np.sqrt(np.add.reduce(new * new, axis=1))
        self.n_rays += c
        return first

    def _face_lists(
        self,
    ) -> tuple[list[int], list[int], list[int], list[int], list[list[int]]]:
        """The per-face lists: ray bitsets, dimensions, '+' rows, '-' rows, facets."""
        return self.face_rays, self.face_dim, self.face_pos, self.face_neg, self.face_down

    def _new_face(self, rays: int, dim: int, pos: int, neg: int, down: list[int]) -> int:
        self.face_rays.append(rays)
        self.face_dim.append(dim)
        self.face_pos.append(pos)
        self.face_neg.append(neg)
        self.face_down.append(down)
        return len(self.face_rays) - 1

    def _init_orthants(self, basis: list[int]) -> None:
        """The partial arrangement of r independent rows: all orthant faces (mixed init).

        In the coordinates ``y = A0 x`` of the basis rows the faces are the sign vectors
        ``s`` (``{0, +}`` on a halfspace, ``{0, +, -}`` on a hyperplane); the rays of ``s``
        are the signed coordinate directions of its non-zero entries, numbered per
        coordinate (``+`` then ``-``). The face lists depend only on which rows are the
        basis and which of them are halfspaces: :func:`_orthant_faces` builds them once
        per such pattern.
        """
        r = self.dim_space
        # Column i of inv(A0) is the direction with A0 x = e_i: on every basis row but i.
        C = np.linalg.inv(self.rows[basis]) if r else np.zeros((0, 0))
        C = cast(FloatArray, C / np.linalg.norm(C, axis=0)[None, :] if r else C)
        radix = tuple(2 if self.one_sided[j] else 3 for j in basis)
        for i in range(r):
            self._new_ray(C[:, i])
            if radix[i] == 3:
                self._new_ray(-C[:, i])
        assert not self.face_rays, "the orthants initialise an empty arrangement"
        rays, dim, pos, neg, down = _orthant_faces(radix, tuple(basis))
        self.face_rays, self.face_dim = list(rays), list(dim)
        self.face_pos, self.face_neg = list(pos), list(neg)
        self.face_down = list(down)  # facet lists are replaced, never changed in place
        self.active = list(range(len(rays)))

    def _colour(
        self, values: FloatArray, h: FloatArray, tol: float
    ) -> tuple[int, int, list[int], list[int]]:
        """Colour the rays and the active faces by the sign of ``h`` (tolerance ``tol``).

        Args:
            values: The rays' dot products with h, shape (n_rays,).
            h: The row.
            tol: Relative sign tolerance.

        Returns:
            ``(P, M, col, red)``: bitsets of the rays strictly on the ``+`` and ``-``
            side, the colour of every face (-1, 0, +1 or ``_RED``; 0 for inactive ones),
            and the red (cut) faces.
        """
        X = self.rays
        s = sign_array(X, h, tol, values=values, norms=self._X_norms[: self.n_rays])
        P = bits(s > 0)
        M = bits(s < 0)
        rays = self.face_rays
        col = [0] * len(rays)
        red: list[int] = []
        for f in self.active:
            rf = rays[f]
            if rf & P:
                if rf & M:
                    col[f] = _RED
                    red.append(f)
                else:
                    col[f] = 1
            elif rf & M:
                col[f] = -1
        return P, M, col, red

    def _realizable(self, red: list[int], col: list[int], P: int, M: int) -> bool:
        """Whether an arrangement can colour its faces so (the checks of :meth:`insert`).

        A cut 2-face is spanned by exactly two rays, one on each side, and no facet of a
        cut face lies in the hyperplane.
        """
        rays, dim, down = self.face_rays, self.face_dim, self.face_down
        on_h = ((1 << self.n_rays) - 1) & ~(P | M)  # the rays coloured 0
        for f in red:
            a = rays[f]
            if dim[f] == 2 and not (_one_bit(a & P) and _one_bit(a & M) and not a & on_h):
                return False
            # a facet in h has all its rays (a subset of f's) on h
            if a & on_h and any(col[F] == 0 for F in down[f]):
                return False
        return True

    def insert(self, j: int) -> None:
        """Insert row j (Edelsbrunner's update; a halfspace drops its negative side).

        Four phases: colour the rays and faces by the row (:meth:`_colour_realizably`),
        record the side of every uncut face and drop the negative ones of a halfspace
        (:meth:`_keep_uncut`), put a new ray on the hyperplane in every cut face
        (:meth:`_cut_rays`), and split every cut face into its ``+`` part, its ``-``
        part (hyperplanes only) and the new face in the hyperplane (:meth:`_split`).

        Args:
            j: Index of the row in ``rows``.
        """
        h = self.rows[j]
        sided = bool(self.one_sided[j])
        values = self.rays @ h
        P, M, col, red = self._colour_realizably(values, h, float(self.tol[j]))
        keep = self._keep_uncut(col, 1 << j, sided)
        if not red:
            self.active = keep
            return
        red.sort(key=self.face_dim.__getitem__)  # facets before the faces they bound
        new_rays, bad_2face = self._cut_rays(red, col, P, M, values)
        added, bad_facet = self._split(red, col, P, M, new_rays, 1 << j, sided)
        self.n_inconsistent += bad_2face or bad_facet
        self.active = keep + added

    def _colour_realizably(
        self, values: FloatArray, h: FloatArray, tol: float
    ) -> tuple[int, int, list[int], list[int]]:
        """Phase 1: :meth:`_colour` at ``tol``, or finer until an arrangement realizes it.

        Finer by ``COLOURING_REFINE`` each time, down to ``COLOURING_FINEST_TOL``: h passes
        within the tolerance of some rays of a face it cuts.
        """
        while True:
            P, M, col, red = self._colour(values, h, tol)
            if not red or tol <= COLOURING_FINEST_TOL or self._realizable(red, col, P, M):
                return P, M, col, red
            tol = max(COLOURING_REFINE * tol, COLOURING_FINEST_TOL)
            self.n_refined += 1

    def _keep_uncut(self, col: list[int], bit: int, sided: bool) -> list[int]:
        """Phase 2: the row's sign on every uncut face; the active faces that stay.

        A face on the ``-`` side of a halfspace is dropped; cut faces stay (they are split).
        """
        pos, neg = self.face_pos, self.face_neg
        keep: list[int] = []
        for f in self.active:
            c = col[f]
            if c == 1:
                pos[f] |= bit
            elif c == -1:
                neg[f] |= bit
                if sided:
                    continue
            keep.append(f)
        return keep

    def _cut_rays(
        self, red: list[int], col: list[int], P: int, M: int, values: FloatArray
    ) -> tuple[dict[int, int], bool]:
        """Phase 3: the bit set of the new rays on the hyperplane, per cut face.

        A cut 2-face gets the new ray between its ray on each side (``values`` = the rays'
        dot products with the row); a higher cut face has those of its cut facets. ``red``
        is sorted by dimension. The new rays are made in one batch (:meth:`_new_rays`), in
        the order of ``red``. Also says whether a cut 2-face had other than two rays.
        """
        rays, dim, down = self.face_rays, self.face_dim, self.face_down
        inconsistent = False
        new_rays: dict[int, int] = {}
        plus: list[int] = []
        minus: list[int] = []
        for f in red:
            if dim[f] != 2:
                break  # sorted by dimension: the cut 2-faces come first (a ray is never cut)
            a = rays[f]
            i1 = (a & P).bit_length() - 1
            i2 = (a & M).bit_length() - 1
            if a != (1 << i1) | (1 << i2):
                inconsistent = True  # a 2-face is spanned by exactly two rays
            plus.append(i1)
            minus.append(i2)
        if plus:
            X = self._X
            x = values[plus][:, None] * X[minus] - values[minus][:, None] * X[plus]
            first = self._new_rays(x)
            for t, f in enumerate(red[: len(plus)]):
                new_rays[f] = 1 << (first + t)
        for f in red[len(plus) :]:  # the higher cut faces, their facets' rays known
            nr = 0
            for F in down[f]:
                if col[F] == _RED:
                    nr |= new_rays[F]
            new_rays[f] = nr
        return new_rays, inconsistent

    def _split(
        self,
        red: list[int],
        col: list[int],
        P: int,
        M: int,
        new_rays: dict[int, int],
        bit: int,
        sided: bool,
    ) -> tuple[list[int], bool]:
        """Phase 4: split every cut face; the new faces, and whether a facet lay in h.

        Each cut face f keeps its ``+`` part (its id), gets the face in the hyperplane
        (``cut``) and, for a hyperplane, its ``-`` part (``minus``); their facets are those
        of f's facets on their side, the cut parts of f's cut facets, and (for ``cut``)
        the faces in the hyperplane that bound f's facets.
        """
        rays, dim, pos, neg, down = self._face_lists()
        inconsistent = False
        minus_id: dict[int, int] = {}
        cut_id: dict[int, int] = {}
        added: list[int] = []
        for f in red:
            rf, nr = rays[f], new_rays[f]
            g = self._new_face((rf & ~(P | M)) | nr, dim[f] - 1, pos[f], neg[f], [])
            cut_id[f] = g
            added.append(g)
            if not sided:
                minus_id[f] = self._new_face((rf & ~P) | nr, dim[f], pos[f], neg[f] | bit, [])
                added.append(minus_id[f])
        for f in red:
            g = cut_id[f]
            plus_down: list[int] = []
            minus_down: list[int] = []
            cut_down: list[int] = []
            in_h: dict[int, None] = {}
            for F in down[f]:
                c = col[F]
                if c == _RED:
                    plus_down.append(F)
                    if not sided:
                        minus_down.append(minus_id[F])
                    cut_down.append(cut_id[F])
                    continue
                if c == 1:
                    plus_down.append(F)
                elif c == -1:
                    minus_down.append(F)
                else:
                    inconsistent = True  # a facet of a cut face cannot lie in h
                for z in down[F]:
                    if col[z] == 0:
                        in_h[z] = None
            cut_down.extend(in_h)
            plus_down.append(g)
            down[g] = cut_down
            down[f] = plus_down
            rays[f] = (rays[f] & ~M) | new_rays[f]
            pos[f] |= bit
            if not sided:
                minus_down.append(g)
                down[minus_id[f]] = minus_down
        return added, inconsistent

    # ------------------------------------------------------------------ read-out
    def sign_matrix(self, faces: list[int]) -> np.ndarray:
        """Sign vectors of faces over the rows, as integers, shape (n_faces, m_rows)."""
        m_rows = self.rows.shape[0]
        return unbits([self.face_pos[f] for f in faces], m_rows).astype(np.int8) - unbits(
            [self.face_neg[f] for f in faces], m_rows
        ).astype(np.int8)

    def interior_points(self, faces: list[int]) -> FloatArray:
        """Normalized sum of each face's unit rays, shape (n_faces, r) (``{0}``: zero)."""
        incidence = unbits([self.face_rays[f] for f in faces], self.n_rays)
        x = incidence @ self.rays
        norms = np.linalg.norm(x, axis=1)
        norms[norms == 0.0] = 1.0
        return x / norms[:, None]

    def ss_lattice(
        self, R: ReducedRows, B: FloatArray, A: FloatArray, N_c: FloatArray, n_s: int
    ) -> Lattice:
        """The ss lattice of :meth:`ss_candidates` (same arguments), its faces certified."""
        found = self.ss_candidates(R, B, A, N_c, n_s)
        return found if isinstance(found, Lattice) else found.certified()

    def ss_candidates(
        self, R: ReducedRows, B: FloatArray, A: FloatArray, N_c: FloatArray, n_s: int
    ) -> Lattice | _Candidates:
        """The faces with every halfspace row ``+``, as an ss lattice in twist space.

        A face is reported when it exists by the project's one rule,
        :func:`~amp_gym.modes.interior.certify_faces` (``INTERIOR_MARGIN``; the brute
        force's rule): its interior point, the sum of its unit rays, certifies it when it
        reads exactly its sign vector on ``[N_c; A]`` with margin; the rare face it does
        not (a sliver) gets the largest-margin LP and is dropped when that margin is not
        above ``INTERIOR_MARGIN`` either: such a face is thinner than the tolerances
        (noise around a degenerate configuration, or a sliver of a generic one) and is not
        a mode (see :mod:`amp_gym.tolerances`). When a face is dropped, the covers are
        those of the sign-vector order among the kept faces.

        Args:
            R: The preprocessing these rows came from (for the map to the input rows).
            B: Basis of ``Null(N_c)``, shape (d, d0), that ``R`` was computed in.
            A: The input rows ``[N_s; T_c]``, shape (n_s + m, d).
            N_c: Contacting normal rows, shape (n_c, d).
            n_s: Number of leading input rows that are separating normals.

        Returns:
            The candidate faces (:class:`_Candidates`; :meth:`_Candidates.certified` gives
            the lattice: sign vectors over the input rows after the first ``n_s``, ranks,
            interior points, shape (n_modes, d), and covers), or the empty lattice.
        """
        d, d0 = B.shape
        halfspaces = bits(self.one_sided)
        faces = [f for f in self.active if self.face_pos[f] & halfspaces == halfspaces]
        if not faces:
            return _empty(d)
        S = self.sign_matrix(faces)  # (n_faces, m_reduced)
        points = self.interior_points(faces)  # (n_faces, r)
        ranks = [self.face_dim[f] + d0 - self.dim_space for f in faces]
        index = {f: i for i, f in enumerate(faces)}
        up: list[list[int]] = [[] for _ in faces]
        for i, f in enumerate(faces):
            for F in self.face_down[f]:
                if F in index:
                    up[index[F]].append(i)
        return _Candidates.build(R, B, A, N_c, n_s, S, points, ranks, up)


def _cone_interior(
    R: ReducedRows, B: FloatArray, A: FloatArray, N_c: FloatArray, n_s: int, tol: float
) -> _Candidates | None:
    """The ss lattice when every reduced row is a halfspace (no tangent row cuts the cone).

    The arrangement is then the cone ``{x : R x >= 0}`` alone, and the only face with every
    halfspace ``+`` is its interior: one ss-mode, whose tangent signs are those the rows
    merged with (0 for the rows that vanished), of dimension ``d0``. The interior point is
    the normalized sum of the unit reduced rows when it is strictly inside (it is for the
    near-orthogonal walls of a corner, where this case arises); the existence rule then
    decides as for any face. None when that point is not inside (the caller builds the
    arrangement instead).

    Args:
        R: Alg. 6's reduction of the projected rows (all one-sided).
        B: Basis of ``Null(N_c)``, shape (d, d0).
        A: The input rows ``[N_s; T_c]``, shape (n_s + m, d).
        N_c: Contacting normal rows, shape (n_c, d).
        n_s: Number of leading input rows that are separating normals.
        tol: The colouring's relative sign tolerance.

    Returns:
        The one candidate (its lattice has one mode, or none if it does not exist), or None.
    """
    x = R.rows.sum(axis=0)  # shape (r,); r = 0: the cone is {0} plus the lineality
    size = float(np.sqrt(x @ x))
    if R.rows.shape[0] and not (R.rows @ x > tol * size).all():
        return None
    points = (x / size if size > 0.0 else x)[None, :]
    signs = np.ones((1, R.rows.shape[0]), dtype=np.int8)
    return _Candidates.build(R, B, A, N_c, n_s, signs, points, [B.shape[1]], [[]])


@dataclass(frozen=True, eq=False)
class _Candidates:
    """Candidate faces of one cs-mode, in twist space, before the existence rule.

    Attributes:
        problem: The arguments of :func:`~amp_gym.modes.interior.certify_faces`:
            ``(A, signs, twists, N_c, space)``: the input rows ``[N_s; T_c]``, shape
            (n_s + m, d), the faces' signs over them, shape (n_faces, n_s + m), their
            points, shape (n_faces, d), the contacting normal rows, shape (n_c, d), and
            ``Null(N_c)``, shape (d, d0) (None without contacting contacts).
        n_s: Number of leading input rows that are separating normals.
        ranks: The faces' dimensions in twist space.
        up: Their covers (indices into the faces).
    """

    problem: tuple[FloatArray, np.ndarray, FloatArray, FloatArray, FloatArray | None]
    n_s: int
    ranks: list[int]
    up: list[list[int]]

    @staticmethod
    def build(
        R: ReducedRows,
        B: FloatArray,
        A: FloatArray,
        N_c: FloatArray,
        n_s: int,
        S: np.ndarray,
        points: FloatArray,
        ranks: list[int],
        up: list[list[int]],
    ) -> _Candidates:
        """Candidates from faces in reduced coordinates.

        Args:
            R: The preprocessing the reduced rows came from.
            B: Basis of ``Null(N_c)``, shape (d, d0).
            A: The input rows ``[N_s; T_c]``, shape (n_s + m, d).
            N_c: Contacting normal rows, shape (n_c, d).
            n_s: Number of leading input rows that are separating normals.
            S: The faces' signs over the reduced rows, shape (n_faces, m_reduced).
            points: Their interior points in reduced coordinates, shape (n_faces, r).
            ranks: Their dimensions in twist space.
            up: Their covers (indices into the faces).
        """
        signs = R.original_sign_matrix(S)  # (n_faces, n_s + m)
        lift = R.basis.T @ B.T  # (r, d): reduced point -> twist
        twists = points @ lift  # (n_faces, d)
        space = B if N_c.shape[0] else None  # B = I without contacting contacts
        return _Candidates((A, signs, twists, N_c, space), n_s, ranks, up)

    def certified(self) -> Lattice:
        """The lattice of the faces :func:`~amp_gym.modes.interior.certify_faces` keeps."""
        A, signs, twists, N_c, space = self.problem
        return self.lattice(*certify_faces(A, signs, twists, A_zero=N_c, space=space))

    def lattice(self, ok: np.ndarray, twists: FloatArray) -> Lattice:
        """The lattice of the faces that exist (covers re-derived when one was dropped).

        Args:
            ok: Which faces exist, shape (n_faces,).
            twists: Their certified points, shape (n_faces, d).
        """
        signs, n_s = self.problem[1], self.n_s
        if np.all(ok):
            return Lattice(sign_strings(signs[:, n_s:]), self.ranks, twists, self.up)
        keep = np.flatnonzero(ok)
        ranks = [self.ranks[i] for i in keep]
        return Lattice(sign_strings(signs[keep, n_s:]), ranks, twists[keep], None)


@functools.lru_cache(maxsize=1024)
def _orthant_faces(
    radix: tuple[int, ...], basis: tuple[int, ...]
) -> tuple[list[int], list[int], list[int], list[int], list[list[int]]]:
    """The orthant faces of :meth:`PartialArrangement._init_orthants` (shared; copy them).

    Faces are numbered in mixed radix (digit 0, 1, 2 = sign 0, +, -; the last coordinate
    fastest), so the face with digit i cleared is ``index - digit_i * stride_i``.

    Args:
        radix: Per basis row, 2 for a halfspace, 3 for a hyperplane.
        basis: The basis rows' indices in the arrangement's rows.

    Returns:
        Per face: its ray bitset (rays numbered per coordinate, ``+`` then ``-``), its
        dimension, its ``+`` and ``-`` row bitsets, and its facets.
    """
    r = len(radix)
    # per coordinate and digit (sign 0, +, -): its ray bit, '+' row bit, '-' row bit
    digit_bits: list[list[tuple[int, int, int]]] = []
    n_rays = 0
    for i in range(r):
        row_bit = 1 << basis[i]
        digit_bits.append([(0, 0, 0), (1 << n_rays, row_bit, 0)])
        n_rays += 1
        if radix[i] == 3:
            digit_bits[i].append((1 << n_rays, 0, row_bit))
            n_rays += 1
    stride = [1] * r
    for i in range(r - 2, -1, -1):
        stride[i] = stride[i + 1] * radix[i + 1]
    total = stride[0] * radix[0] if r else 1
    rays, dim, pos, neg = [0], [0], [0], [0]
    down: list[list[int]] = [[]]
    for index in range(1, total):
        # The innermost non-zero digit: clearing it gives a face built before.
        i, q = r - 1, index
        while q % radix[i] == 0:
            q //= radix[i]
            i -= 1
        digit = q % radix[i]
        shift = digit * stride[i]
        parent = index - shift
        ray, plus_bit, minus_bit = digit_bits[i][digit]
        rays.append(rays[parent] | ray)
        dim.append(dim[parent] + 1)
        pos.append(pos[parent] | plus_bit)
        neg.append(neg[parent] | minus_bit)
        down.append([parent] + [f + shift for f in down[parent]])
    return rays, dim, pos, neg, down


def _one_bit(x: int) -> bool:
    return x != 0 and x & (x - 1) == 0


def _empty(d: int) -> Lattice:
    return Lattice([], [], np.zeros((0, d)))


def _independent_rows(rows: FloatArray, one_sided: np.ndarray, r: int) -> list[int]:
    """The r basis rows of the mixed initialisation, halfspaces first (pivoted Gram–Schmidt).

    Each step takes the row with the largest residual against the rows taken so far:
    among the halfspaces while one has a residual above ``RANK_TOL`` (they are the
    paper's ``d_s`` independent one-sided rows), then among all rows until r are taken
    (the rows span ``R^r``, so the largest residual is positive).

    Args:
        rows: Unit rows, shape (m_rows, r).
        one_sided: Shape (m_rows,), which rows are halfspaces.
        r: Dimension.

    Returns:
        Row indices, at most r (fewer only when the rows do not span ``R^r``).
    """
    W = np.array(rows, dtype=np.float64)
    free = np.ones(rows.shape[0], dtype=bool)
    chosen: list[int] = []
    for pool, floor in ((np.asarray(one_sided, dtype=bool), RANK_TOL), (free, 0.0)):
        while len(chosen) < r:
            cand = (pool & free).nonzero()[0]
            if cand.size == 0:
                break
            W_cand = W[cand]
            res = np.sqrt(np.einsum("ij,ij->i", W_cand, W_cand))
            best = int(res.argmax())
            if res[best] <= floor:
                break
            i = int(cand[best])
            free[i] = False
            chosen.append(i)
            if len(chosen) < r:  # the last row taken needs no deflation
                q = W[i] / res[best]
                W -= (W @ q)[:, None] * q  # np.outer's product, without its wrapper
    return chosen
