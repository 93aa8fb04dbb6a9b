"""Hypothesis strategies for random scenes, and the reference cases of tests/data/cases.

Other test modules import these (``from tests.modes.conftest import scenes``):

- :func:`random_scene_dicts` draws scene mappings in DESIGN.md's file format, 2-D and 3-D,
  1–8 contacts, ``k`` in {1, 2, 3} for 3-D, of four kinds: fully random, box/table-like
  (contacts on the faces of a box: coplanar, parallel and opposite normals), parallel
  normals at scattered points, and repeated (duplicate) contacts; any of them may get a
  rigid motion and a shuffled contact order.
- :func:`scenes` is the same, validated into :class:`~amp_gym.scene.Scene` objects.
- :func:`rigid_motions` / :func:`move_scene` apply a rotation and translation to a scene
  mapping (the mode sets must not change).
- :func:`box_in_corner` builds the box in a three-wall corner (DESIGN.md: 136 cs-modes).
- :func:`retrieve_bottle_scene` is the scene PyBullet reported for ``RetrieveBottle-v1``
  with the carton flush against the wall and the obstacle (the scene Alg. 1 crashed on);
  :func:`flush_box` builds such boxes exactly (``box_against_planes``), optionally with
  relative noise; :func:`box_like_scene_dicts` draws boxes touching planes on a random
  subset of their faces, 1–4 contacts per face; :func:`noisy_box_scene_dicts` adds a
  simulator's offsets (1e-5 to 1e-3 of the box) to the points and noise to the normals.
- :func:`partition_rows`, :func:`ranks_of` and :func:`check_ss_points` are the ss
  enumerators' shared test helpers (a cs-mode's rows, ``{sign: rank}``, interior points).
- :data:`SCENE_SETTINGS` are the Hypothesis settings of the tests that draw these scenes.
- :func:`reference_cases` lists ``tests/data/cases/*.json`` with their expected answers;
  :func:`reference_case_params` wraps them for ``parametrize``.

Coordinates come from coarse grids (or floats rounded to 3 decimals), so degenerate
configurations are exact and near-degenerate ones stay far from the tolerances.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from amp_gym.bench.builders import box_against_planes
from amp_gym.modes import sign_vector
from amp_gym.modes.preprocess import preprocess_rows, project_rows, split_rows
from amp_gym.modes.signs import sign_codes
from amp_gym.modes.ss_zonotope import build_zonotope, zonotope_face_lattice
from amp_gym.scene import Scene, load_scene, scene_from_dict, scene_to_dict
from amp_gym.tolerances import INTERIOR_MARGIN
from tests.conftest import CASES, case_names, load_expected

#: Hypothesis settings of the property tests that enumerate the modes of drawn scenes (an
#: example may take a second): reproducible examples, no deadline, no health check on slow
#: or large draws. A test adds its budget: ``@settings(SCENE_SETTINGS, max_examples=200)``.
SCENE_SETTINGS = settings(
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

#: The kinds of random scene :func:`random_scene_dicts` draws.
SCENE_KINDS = ("random", "faces", "parallel", "duplicates")

_GRID = st.integers(-4, 4).map(lambda i: i / 4)  # points on a 0.25 m grid in [-1, 1]
_ROUNDED = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False).map(lambda x: round(x, 3))


# --------------------------------------------------------------------------- reference cases


class ReferenceCase(NamedTuple):
    """A reference scene of ``tests/data/cases`` and its independently computed answer."""

    name: str
    path: Path
    expected: dict[str, Any]

    def scene(self) -> Scene:
        """The validated scene."""
        return load_scene(self.path)


def reference_cases() -> list[ReferenceCase]:
    """The reference scenes with their expected ``*.modes.json``."""
    return [ReferenceCase(n, CASES / f"{n}.json", load_expected(n)) for n in case_names()]


def reference_case_params() -> list[Any]:
    """``reference_cases()`` as ``pytest.param``s with ids."""
    return [pytest.param(c, id=c.name) for c in reference_cases()]


# --------------------------------------------------------------------------- fixed scenes


def box_in_corner(per_wall: int = 4, half: float = 0.5) -> dict[str, Any]:
    """A cube of half-size ``half`` in a three-wall corner (floor and two walls).

    Args:
        per_wall: Contacts per wall, 1–4 (the face's corners, in a fixed order).
        half: Half edge length (m).

    Returns:
        A scene mapping with ``3 * per_wall`` contacts; with 4 per wall it has
        136 cs-modes (DESIGN.md).
    """
    contacts = []
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        corners = list(itertools.product((-half, half), repeat=2))[:per_wall]
        for s1, s2 in corners:
            p = [0.0, 0.0, 0.0]
            p[axis], p[others[0]], p[others[1]] = -half, s1, s2
            n = [0.0, 0.0, 0.0]
            n[axis] = 1.0
            contacts.append({"point": p, "normal": n})
    return {"name": f"box-in-corner-{per_wall}", "dim": 3, "contacts": contacts}


#: PyBullet's contacts for ``amp_gym/RetrieveBottle-v1`` with no gap between the 6 x 6 x
#: 15 cm carton and the wall (+x) and the obstacle (+y): table, wall and obstacle, four
#: contact points each, object frame (m), snapped to 1e-6 m as the env snaps them. The
#: shared bottom edges are 1–2e-5 m apart (penetration), which puts the scene ten to a
#: hundred margins away from the exact box in a corner (136 cs-modes): 183 cs-modes and
#: 411 contact modes by the brute force.
RETRIEVE_BOTTLE_CONTACTS = (
    ((-0.03, 0.03, -0.075), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), 0.8),
    ((-0.03, -0.03, -0.075), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), 0.8),
    ((0.03, -0.03, -0.075), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), 0.8),
    ((0.03, 0.03, -0.075), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), 0.8),
    ((0.03, -0.03, -0.074978), (-1.0, 0.0, 0.0), (0.0, 0.0, -1.0), 0.3),
    ((0.03, -0.03, 0.075), (-1.0, 0.0, 0.0), (0.0, 0.0, -1.0), 0.3),
    ((0.03, 0.03, 0.075), (-1.0, 0.0, 0.0), (0.0, 0.0, -1.0), 0.3),
    ((0.03, 0.03, -0.074981), (-1.0, 0.0, 0.0), (0.0, 0.0, -1.0), 0.3),
    ((-0.03, 0.03, 0.045014), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), 0.3),
    ((-0.03, 0.03, -0.074986), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), 0.3),
    ((0.029997, 0.03, -0.074981), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), 0.3),
    ((0.029987, 0.03, 0.045019), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), 0.3),
)


def retrieve_bottle_scene() -> dict[str, Any]:
    """The RetrieveBottle scene of :data:`RETRIEVE_BOTTLE_CONTACTS` as a scene mapping."""
    contacts = [
        {"point": list(p), "normal": list(n), "tangent": list(t), "mu": mu}
        for p, n, t, mu in RETRIEVE_BOTTLE_CONTACTS
    ]
    return {"name": "retrieve-bottle-flush", "dim": 3, "contacts": contacts, "mass": 0.3}


def flush_box(faces: tuple[str, ...], eps: float = 0.0, seed: int = 0) -> Scene:
    """The RetrieveBottle carton flush against planes, optionally perturbed.

    Args:
        faces: The flush faces for :func:`~amp_gym.bench.builders.box_against_planes`, e.g.
            ``("-z", "+x", "+y")`` (table, wall, obstacle), corners only.
        eps: Gaussian noise on the contact points, relative to the scene's length scale.
        seed: Seed of the noise.

    Returns:
        The validated scene.
    """
    scene = box_against_planes((0.06, 0.06, 0.15), faces)
    if eps == 0.0:
        return scene
    data = scene_to_dict(scene)
    rng = np.random.default_rng(seed)
    for c in data["contacts"]:
        c["point"] = (
            np.asarray(c["point"]) + eps * scene.length_scale * rng.normal(size=3)
        ).tolist()
    return scene_from_dict(data)


@st.composite
def box_like_scene_dicts(
    draw: st.DrawFn, max_contacts: int = 12, offsets: tuple[float, ...] = (0.0,)
) -> dict[str, Any]:
    """A box touching planes on a random subset of its 6 faces, 1–4 contacts per face.

    Each contact is a distinct corner of its face (so flush faces share edge points, as a
    box in a corner does), normals into the box; a random rigid motion may follow.

    Args:
        draw: Hypothesis' draw function (supplied by ``@st.composite``).
        max_contacts: Contacts beyond this many are left out (the brute force is
            exponential).
        offsets: Relative sizes of a per-contact offset of the points (times the largest
            half extent), as a simulator's penetration and contact-point jitter make
            them; 0 is the exact box.

    Returns:
        A mapping for :func:`~amp_gym.scene.scene_from_dict`.
    """
    half = draw(st.lists(st.sampled_from([0.03, 0.05, 0.075, 0.1]), min_size=3, max_size=3))
    faces = list(itertools.product(range(3), (-1, 1)))
    chosen = draw(st.permutations(faces))[: draw(st.integers(1, 6))]
    offset = draw(st.sampled_from(offsets)) * max(half)
    corners = list(itertools.product((-1.0, 1.0), repeat=2))
    contacts = []
    for axis, side in chosen:
        others = [a for a in range(3) if a != axis]
        picked = draw(st.permutations(range(4)))[: draw(st.integers(1, 4))]
        for c in picked:
            p = [0.0, 0.0, 0.0]
            p[axis] = side * half[axis]
            p[others[0]], p[others[1]] = (
                corners[c][0] * half[others[0]],
                corners[c][1] * half[others[1]],
            )
            if offset:
                jitter = draw(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
                p = [x + offset * j for x, j in zip(p, jitter, strict=True)]
            normal = [0.0, 0.0, 0.0]
            normal[axis] = -float(side)
            contacts.append({"point": p, "normal": normal})
    scene: dict[str, Any] = {"name": "box-like", "dim": 3, "contacts": contacts[:max_contacts]}
    if draw(st.booleans()):
        scene = move_scene(scene, *draw(rigid_motions(3)))
    return scene


@st.composite
def noisy_box_scene_dicts(draw: st.DrawFn, max_contacts: int = 10) -> dict[str, Any]:
    """A :func:`box_like_scene_dicts` box with offsets and normal noise of 1e-5 to 1e-3.

    The points get per-contact offsets of 1e-5, 1e-4 or 1e-3 times the largest half extent,
    the normals Gaussian noise of 1e-5, 1e-4 or 1e-3 (they are normalized on validation):
    ten to a hundred ``INTERIOR_MARGIN`` off a degenerate box, as a simulator reports one.

    Args:
        draw: Hypothesis' draw function (supplied by ``@st.composite``).
        max_contacts: Contacts beyond this many are left out.

    Returns:
        A mapping for :func:`~amp_gym.scene.scene_from_dict`.
    """
    scene = draw(box_like_scene_dicts(max_contacts=max_contacts, offsets=(1e-5, 1e-4, 1e-3)))
    eps = draw(st.sampled_from([1e-5, 1e-4, 1e-3]))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    for c in scene["contacts"]:
        c["normal"] = (np.asarray(c["normal"], dtype=float) + eps * rng.normal(size=3)).tolist()
    return scene


def has_margin(A: np.ndarray, sign: str, v: np.ndarray) -> bool:
    """Whether v realizes the non-zero signs of ``sign`` over the rows of A with margin.

    The existence rule's margin (:data:`~amp_gym.tolerances.INTERIOR_MARGIN`):
    ``s_i a_i · v / (‖a_i‖ ‖v‖_∞) > INTERIOR_MARGIN`` on every non-zero row.
    """
    idx = [i for i, c in enumerate(sign) if c != "0"]
    if not idx:
        return True
    s = np.array([1.0 if sign[i] == "+" else -1.0 for i in idx])
    rows = A[idx]
    margins = s * (rows @ v) / np.linalg.norm(rows, axis=1)
    return bool(np.min(margins) > INTERIOR_MARGIN * np.max(np.abs(v)))


# --------------------------------------------------------------------------- ss checks


def partition_rows(
    N: np.ndarray, T: np.ndarray, cs: str, k: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A cs-mode's ``N_c``, ``N_s``, ``T_c`` (written out here, independent of the package)."""
    d = N.shape[1]
    c = [i for i, ch in enumerate(cs) if ch == "0"]
    s = [i for i, ch in enumerate(cs) if ch == "+"]
    T_c = T[[i * k + j for i in c for j in range(k)]].reshape(-1, d)
    return N[c].reshape(-1, d), N[s].reshape(-1, d), T_c


def ranks_of(lattice: Any) -> dict[str, int]:
    """{sign: rank} of a lattice."""
    return dict(zip(lattice.signs, (int(r) for r in lattice.ranks), strict=True))


def check_ss_points(N: np.ndarray, T: np.ndarray, cs: str, k: int, lattice: Any) -> None:
    """Each ss-mode's interior point reads it (with the rule's margin) and its cs-mode."""
    N_c, N_s, T_c = partition_rows(N, T, cs, k)
    for sign, v in zip(lattice.signs, lattice.interior_points, strict=True):
        assert v.shape == (N.shape[1],)
        # every non-zero sign holds with the existence rule's margin
        assert has_margin(T_c, sign, v) and has_margin(N_s, "+" * N_s.shape[0], v)
        assert sign_vector(T_c, v) == sign
        assert sign_vector(N_s, v) == "+" * N_s.shape[0]
        assert sign_vector(N_c, v) == "0" * N_c.shape[0]
        assert sign_vector(N, v) == cs


# --------------------------------------------------------------------------- rigid motions


def rotation_matrix(dim: int, params: tuple[float, ...]) -> np.ndarray:
    """Rotation of the plane (``params = (angle,)``) or of space (a quaternion, any scale)."""
    if dim == 2:
        c, s = np.cos(params[0]), np.sin(params[0])
        return np.array([[c, -s], [s, c]])
    w, x, y, z = np.asarray(params, dtype=float) / np.linalg.norm(params)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@st.composite
def rigid_motions(draw: st.DrawFn, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """A rotation matrix, shape (dim, dim), and a translation, shape (dim,), in [-1, 1] m."""
    if dim == 2:
        R = rotation_matrix(2, (draw(st.floats(-np.pi, np.pi)),))
    else:
        q = draw(st.tuples(_ROUNDED, _ROUNDED, _ROUNDED, _ROUNDED).filter(_long_enough))
        R = rotation_matrix(3, q)
    t = np.array(draw(st.lists(_ROUNDED, min_size=dim, max_size=dim)))
    return R, t


def move_scene(scene: dict[str, Any], R: np.ndarray, t: np.ndarray) -> dict[str, Any]:
    """The scene mapping moved rigidly: ``p -> R p + t``, ``n -> R n`` (tangents too)."""
    out = dict(scene)
    moved = []
    for c in scene["contacts"]:
        c2 = dict(c)
        c2["point"] = (R @ np.asarray(c["point"], dtype=float) + t).tolist()
        c2["normal"] = (R @ np.asarray(c["normal"], dtype=float)).tolist()
        if "tangent" in c:
            c2["tangent"] = (R @ np.asarray(c["tangent"], dtype=float)).tolist()
        moved.append(c2)
    out["contacts"] = moved
    return out


# --------------------------------------------------------------------------- random scenes


@st.composite
def random_scene_dicts(
    draw: st.DrawFn,
    dims: tuple[int, ...] = (2, 3),
    min_contacts: int = 1,
    max_contacts: int = 8,
    ks: tuple[int, ...] = (1, 2, 3),
    kinds: tuple[str, ...] = SCENE_KINDS,
    move: bool = True,
    shuffle: bool = True,
) -> dict[str, Any]:
    """A random scene mapping in DESIGN.md's format.

    Args:
        draw: Hypothesis' draw function (supplied by ``@st.composite``).
        dims: Allowed scene dimensions (2 planar, 3 spatial).
        min_contacts: Fewest environment contacts.
        max_contacts: Most environment contacts.
        ks: Allowed tangent dividing planes for 3-D scenes (planar scenes have k = 1).
        kinds: Allowed kinds, from :data:`SCENE_KINDS`.
        move: Whether a random rigid motion may be applied.
        shuffle: Whether the contact order may be shuffled.

    Returns:
        A mapping for :func:`~amp_gym.scene.scene_from_dict`.
    """
    dim = draw(st.sampled_from(dims))
    kind = draw(st.sampled_from(kinds))
    n = draw(st.sampled_from(range(min_contacts, max_contacts + 1)))
    contacts = _BUILDERS[kind](draw, dim, n)
    if n >= 2 and kind != "duplicates" and draw(st.integers(0, 3)) == 0:
        # replace a few contacts by copies of others (repeated contacts in any kind)
        n_copies = draw(st.integers(1, max(1, n // 3)))
        for _ in range(n_copies):
            src = draw(st.integers(0, n - 1))
            dst = draw(st.integers(0, n - 1))
            contacts[dst] = dict(contacts[src])
    if shuffle:
        contacts = [contacts[i] for i in draw(st.permutations(range(n)))]
    for c in contacts:
        if draw(st.booleans()):
            c["mu"] = draw(st.sampled_from([0.1, 0.5, 1.0]))
    scene: dict[str, Any] = {"name": f"random-{kind}", "dim": dim, "contacts": contacts}
    if dim == 3:
        scene["k"] = draw(st.sampled_from(ks))
    if move and draw(st.booleans()):
        scene = move_scene(scene, *draw(rigid_motions(dim)))
    return scene


def scenes(**kwargs: Any) -> st.SearchStrategy[Scene]:
    """Validated random scenes; keyword arguments as for :func:`random_scene_dicts`."""
    return random_scene_dicts(**kwargs).map(scene_from_dict)


def _long_enough(v: tuple[float, ...]) -> bool:
    return float(np.linalg.norm(v)) >= 0.1


def _grid_normal(draw: st.DrawFn, dim: int) -> list[float]:
    ints = st.lists(st.integers(-2, 2), min_size=dim, max_size=dim).filter(any)
    return [float(x) for x in draw(ints)]


def _random_contacts(draw: st.DrawFn, dim: int, n: int) -> list[dict[str, Any]]:
    """Fully random: points and normals from rounded floats."""
    vec = st.lists(_ROUNDED, min_size=dim, max_size=dim)
    return [{"point": draw(vec), "normal": draw(vec.filter(_long_enough))} for _ in range(n)]


def _face_contacts(draw: st.DrawFn, dim: int, n: int) -> list[dict[str, Any]]:
    """Box/table-like: contacts on faces of an axis-aligned box, normals into the box.

    Corners, edge midpoints and face centres, so contacts on one face are coplanar, faces
    on one axis have (anti-)parallel normals, and opposite faces can pin the box.
    """
    half = draw(st.lists(st.sampled_from([0.25, 0.5, 1.0]), min_size=dim, max_size=dim))
    faces = list(itertools.product(range(dim), (-1, 1)))
    n_faces = draw(st.sampled_from(range(1, min(len(faces), n) + 1)))
    chosen = draw(st.permutations(faces))[:n_faces]
    if n_faces >= 2 and draw(st.booleans()):  # a pair of opposite walls first: pinned
        axis = chosen[0][0]
        chosen = [(axis, -1), (axis, 1)] + [f for f in chosen if f[0] != axis][: n_faces - 2]
        n_faces = len(chosen)
    contacts = []
    for i in range(n):
        axis, side = chosen[i % n_faces]
        p = [draw(st.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0])) * h for h in half]
        p[axis] = side * half[axis]
        normal = [0.0] * dim
        normal[axis] = -float(side)
        contacts.append({"point": p, "normal": normal})
    return contacts


def _parallel_contacts(draw: st.DrawFn, dim: int, n: int) -> list[dict[str, Any]]:
    """One or two normal directions shared by all contacts, at scattered grid points."""
    normals = [_grid_normal(draw, dim) for _ in range(draw(st.integers(1, 2)))]
    vec = st.lists(_GRID, min_size=dim, max_size=dim)
    return [
        {"point": draw(vec), "normal": list(normals[draw(st.integers(0, len(normals) - 1))])}
        for _ in range(n)
    ]


def _duplicate_contacts(draw: st.DrawFn, dim: int, n: int) -> list[dict[str, Any]]:
    """A few grid contacts, repeated until there are n."""
    vec = st.lists(_GRID, min_size=dim, max_size=dim)
    base = [
        {"point": draw(vec), "normal": _grid_normal(draw, dim)}
        for _ in range(draw(st.integers(1, max(1, (n + 1) // 2))))
    ]
    return [dict(base[draw(st.integers(0, len(base) - 1))]) for _ in range(n)]


_BUILDERS = {
    "random": _random_contacts,
    "faces": _face_contacts,
    "parallel": _parallel_contacts,
    "duplicates": _duplicate_contacts,
}


def combinatorial_ranks(N, T, cs, k) -> list[int]:
    """Sorted ranks ``d0 - dim`` of every zonotope face with '+' on N_s (Eq. 22).

    The faces of the exact arrangement, before the existence rule and the numerical
    dimension; a lattice with these ranks lost no face and moved none.
    """
    N_c, N_s, T_c = split_rows(N, T, cs, k)
    proj = project_rows(N_c, N_s, T_c)
    reduced = preprocess_rows(proj.H, row_scale=proj.norm_A)
    signs, dims, _, _ = zonotope_face_lattice(build_zonotope(reduced.rows))
    full = reduced.original_sign_matrix(sign_codes(signs, reduced.rows.shape[0]))
    plus = np.all(full[:, : N_s.shape[0]] == 1, axis=1)
    return sorted((proj.B.shape[1] - dims[plus]).tolist())
