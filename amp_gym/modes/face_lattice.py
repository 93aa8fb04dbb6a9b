"""Face lattices from point–facet incidences by the closure algorithm of Kaibel and Pfetsch.

V. Kaibel and M. E. Pfetsch, "Computing the face lattice of a polytope from its
vertex-facet incidences", Computational Geometry 23(3), 2002. Shared by Alg. 1 (the polar
polytope of the cs cone, :mod:`~amp_gym.modes.cs_hull`) and Alg. 2 (the zonotope,
:mod:`~amp_gym.modes.ss_zonotope`). Point and facet sets are Python ``int`` bitsets
(bit i = point / facet i; :mod:`amp_gym.bitsets` converts to and from numpy).
"""

from __future__ import annotations

import numpy as np

from amp_gym.bitsets import bits_rows

__all__ = ["face_lattice_closure"]


def face_lattice_closure(
    incidence: np.ndarray,
) -> tuple[list[int], list[int], np.ndarray, list[tuple[int, int]]]:
    """All faces of a polytope from its point–facet incidences (Kaibel & Pfetsch 2002).

    A face is a closed set ``cl(S) = ∩ {facets ⊇ S}`` of points (all points when no facet
    contains S), generated level by level from ``cl(∅)``: the covers of a face H are the
    inclusion-minimal ``cl(H ∪ {p})``, ``p ∉ H``, and ``cl(H ∪ {p})`` is minimal exactly
    when every one of its points outside H generates it (the counting test). Only the
    points sharing a facet with H can generate anything but the set of all points, so
    only they are tried (all points then cover H exactly when none is left). Closures are
    memoized by facet set. Points need not be vertices: a non-vertex point lies on exactly
    the faces that contain it. Pass the transposed incidence to walk the polar lattice
    (facets as points) instead.

    Levels are breadth-first: on the incidences of a polytope a face of dimension j has
    level j + 1 (``cl(∅)`` is the empty face, level 0). On incidences that are not a
    polytope's (numerical noise) a face can be reached at two levels; it keeps the first.

    Args:
        incidence: Shape (n_points, n_facets), bool: point i lies on facet f.

    Returns:
        ``(points, facets, levels, covers)``: per face its point set and the facets
        containing it (int bitsets), its level, shape (n_faces,) (0 for ``cl(∅)``, +1 per
        cover), and the pairs ``(g, h)`` of face indices with h covering g.
    """
    M = np.asarray(incidence, dtype=bool)
    n_points, n_facets = M.shape
    facets_of = bits_rows(M)  # per point: the facets containing it
    points_of = bits_rows(M.T)  # per facet: the points on it
    all_points = (1 << n_points) - 1
    closure_of: dict[int, int] = {}  # facet set -> the points on all of its facets

    def closure(facets: int) -> int:
        points = closure_of.get(facets)
        if points is None:
            points = all_points
            rest = facets
            while rest:
                low = rest & -rest
                points &= points_of[low.bit_length() - 1]
                rest ^= low
            closure_of[facets] = points
        return points

    all_facets = (1 << n_facets) - 1
    face_points, face_facets, levels = [closure(all_facets)], [all_facets], [0]
    index = {face_points[0]: 0}
    covers: list[tuple[int, int]] = []
    current = [0]
    while current:
        following: list[int] = []
        for h in current:
            H, phi_H = face_points[h], face_facets[h]
            if H == all_points:
                continue
            touching = 0  # points sharing a facet with H
            rest = phi_H
            while rest:
                low = rest & -rest
                touching |= points_of[low.bit_length() - 1]
                rest ^= low
            touching &= ~H
            candidates: dict[int, list[int]] = {}  # cl(H ∪ {p}) -> [n generators, facets]
            if not touching:
                candidates[all_points] = [all_points.bit_count() - H.bit_count(), 0]
            while touching:
                low = touching & -touching
                touching ^= low
                phi = phi_H & facets_of[low.bit_length() - 1]
                c = closure(phi)
                entry = candidates.get(c)
                if entry is None:
                    candidates[c] = [1, phi]
                else:
                    entry[0] += 1
            size_H = H.bit_count()
            for c, (count, phi) in candidates.items():
                if count != c.bit_count() - size_H:
                    continue  # not minimal: some point of c \ H generates a smaller face
                g = index.get(c)
                if g is None:
                    g = index[c] = len(face_points)
                    face_points.append(c)
                    face_facets.append(phi)
                    levels.append(levels[h] + 1)
                    following.append(g)
                covers.append((h, g))
        current = following
    return face_points, face_facets, np.array(levels, dtype=np.int64), covers
