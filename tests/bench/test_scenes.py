"""Benchmark scenes: the committed files, their geometry, and the scaling-study generator."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from amp_gym.bench.builders import (
    CUBE,
    SCALING_KINDS,
    box_against_planes,
    peg_in_hole,
    scaling_scene,
)
from amp_gym.bench.scenes import (
    BENCHMARK_SCENES,
    benchmark_readme,
    benchmark_scene,
    write_benchmark_scenes,
)
from amp_gym.bench.suite import GROUPS, SUITE
from amp_gym.errors import InvalidOption
from amp_gym.scene import STANDARD_GRAVITY, Scene, dump_scene, load_scene

SCENE_DIR = Path(__file__).resolve().parents[2] / "assets" / "scenes"
NAMES = list(BENCHMARK_SCENES)

# n_cs of every scene, from the face oracle below (and DESIGN.md for the 3-wall corner).
EXPECTED_N_CS = {
    "sphere_on_table": 2,
    "cylinder_on_side": 4,
    "box_tilted_on_edge": 4,
    "box_on_table": 10,
    "box_on_slope_30deg": 10,
    "book_flat": 10,
    "book_flat_grid": 10,
    "cup_on_table_4": 10,
    "cup_on_table_6": 14,
    "cup_on_table_8": 18,
    "cup_on_table_16": 34,
    "cup_against_wall": 30,
    "box_corner_2walls": 46,
    "box_corner_3walls": 136,
    "box_in_bin": 2,
    "book_in_stack": 1,
    "book_sandwiched": 4,
    "book_shelf_corner": 136,
    "peg_in_hole_4": 1,
    "peg_in_hole_8": 1,
    "peg_in_hole_16": 1,
    "peg_in_hole_bottomed": 2,
    "peg_jammed": 4,
    "sphere_in_bowl_3": 8,
    "sphere_in_bowl_6": 14,
    "bowl_in_bowl_4": 10,
    "bowl_in_bowl_8": 10,
    "bowl_in_bowl_16": 18,
    "bowl_on_foot_in_bowl": 50,
    "block_on_ground_2d": 4,
    "block_corner_2d": 10,
    "parallelogram_wall_2d": 8,
}


def arrays(scene: Scene, hands: bool = False) -> tuple[np.ndarray, np.ndarray]:
    contacts = scene.hand_contacts if hands else scene.contacts
    return np.array([c.point for c in contacts]), np.array([c.normal for c in contacts])


def normal_rows(scene: Scene) -> np.ndarray:
    """Unit rows [n, p × n / L] (planar [n, (p × n) / L]), independent of amp_gym.contact."""
    P, Nn = arrays(scene)
    L = max(1.0, float(np.max(np.linalg.norm(P, axis=1))))
    if scene.dim == 2:
        moment = (P[:, 0] * Nn[:, 1] - P[:, 1] * Nn[:, 0]) / L
    else:
        moment = np.cross(P / L, Nn)
    R = np.column_stack([Nn, moment])
    return R / np.linalg.norm(R, axis=1, keepdims=True)


def count_faces(R: np.ndarray) -> int:
    """Number of faces of the cone {v : R v >= 0} (= n_cs), by LP, independently of modes/.

    A face is the set Z of rows tight on it. closure(S) solves max Σ t_i s.t. R_S v = 0,
    R_i v >= t_i, 0 <= t_i <= 1 (v free): rows that are not implied equalities reach
    t_i = 1 (scale a relative-interior point), implied ones stay at 0. Every face is
    reached from the top face by repeatedly closing Z ∪ {i}.
    """
    n, d = R.shape

    def closure(S: frozenset[int]) -> frozenset[int]:
        free = [i for i in range(n) if i not in S]
        if not free:
            return S
        m, tight = len(free), sorted(S)
        res = linprog(
            np.r_[np.zeros(d), -np.ones(m)],
            A_ub=np.column_stack([-R[free], np.eye(m)]),
            b_ub=np.zeros(m),
            A_eq=np.column_stack([R[tight], np.zeros((len(tight), m))]) if tight else None,
            b_eq=np.zeros(len(tight)) if tight else None,
            bounds=[(None, None)] * d + [(0.0, 1.0)] * m,
            method="highs",
        )
        assert res.status == 0, res.message
        return S | {free[j] for j in range(m) if res.x[d + j] < 0.5}

    top = closure(frozenset())
    seen, stack = {top}, [top]
    while stack:
        Z = stack.pop()
        for i in range(n):
            if i not in Z and (child := closure(Z | {i})) not in seen:
                seen.add(child)
                stack.append(child)
    return len(seen)


# --------------------------------------------------------------------------- the suite


def test_exactly_32_uniquely_named_scenes():
    assert len(BENCHMARK_SCENES) == 32
    assert [entry.name for entry in SUITE] == NAMES  # no two suite entries share a name
    names = [benchmark_scene(name).name for name in NAMES]
    assert names == NAMES
    assert len(set(names)) == 32
    assert all(re.fullmatch(r"[a-z0-9_]+", name) for name in names)
    assert set(EXPECTED_N_CS) == set(NAMES)


def test_every_scene_has_one_line_description_and_group():
    for name, entry in BENCHMARK_SCENES.items():
        assert entry.description and "\n" not in entry.description, name
        assert "|" not in entry.description, name  # it goes into a markdown table
        assert entry.group in GROUPS, name
    groups = {entry.group for entry in BENCHMARK_SCENES.values()}
    assert groups == set(GROUPS) == {"open", "constrained", "planar"}


def test_committed_files_are_exactly_the_registry():
    assert sorted(p.stem for p in SCENE_DIR.glob("*.json")) == sorted(NAMES)


#: Absolute difference (m, or unitless for normals) below which a committed scene's number
#: equals its generator's: the rounding of one trigonometric evaluation, not a geometry.
FILE_ATOL = 1e-15


def _assert_json_close(a, b, where: str) -> None:
    """``a == b`` as parsed JSON, except that numbers may differ by ``FILE_ATOL``."""
    if isinstance(a, dict) and isinstance(b, dict):
        assert list(a) == list(b), f"{where}: keys {list(a)} != {list(b)}"
        for key in a:
            _assert_json_close(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list) and isinstance(b, list):
        assert len(a) == len(b), f"{where}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_json_close(x, y, f"{where}[{i}]")
    elif isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        assert type(a) is type(b) and abs(a - b) <= FILE_ATOL, f"{where}: {a!r} != {b!r}"
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


def test_json_close_tolerates_float_rounding_only():
    _assert_json_close({"p": [0.0, 1.0], "n": "x"}, {"p": [2.4e-17, 1.0], "n": "x"}, "")
    for other in (
        {"p": [1e-9, 1.0], "n": "x"},
        {"p": [0.0, 1.0], "n": "y"},
        {"p": [0.0], "n": "x"},
        {"n": "x", "p": [0.0, 1.0]},
        {"p": [0, 1.0], "n": "x"},
    ):
        with pytest.raises(AssertionError):
            _assert_json_close({"p": [0.0, 1.0], "n": "x"}, other, "")


@pytest.mark.parametrize("name", NAMES)
def test_committed_file_loads_and_equals_generator(name, tmp_path):
    path = SCENE_DIR / f"{name}.json"
    loaded = load_scene(path)
    generated = benchmark_scene(name)
    dump_scene(generated, tmp_path / "generated.json")
    # Same fields, strings and layout; numbers equal up to the last bits of a float (the
    # generator's trigonometry may give 2.4e-17 where the committed file has 0.0).
    _assert_json_close(
        json.loads(path.read_text()),
        json.loads((tmp_path / "generated.json").read_text()),
        f"{path.name} differs from its generator (run `python -m amp_gym.bench.scenes`) at ",
    )
    assert loaded.name == name
    for a, b in zip(
        (*loaded.contacts, *loaded.hand_contacts),
        (*generated.contacts, *generated.hand_contacts),
        strict=True,
    ):
        np.testing.assert_allclose(a.point, b.point, rtol=0, atol=FILE_ATOL)
        np.testing.assert_allclose(a.normal, b.normal, rtol=0, atol=FILE_ATOL)


def test_committed_readme_equals_generator():
    assert (SCENE_DIR / "README.md").read_text() == benchmark_readme(), (
        "assets/scenes/README.md differs from its generator: run `python -m amp_gym.bench.scenes`"
    )
    for name in NAMES:
        assert f"| `{name}` |" in benchmark_readme()


def test_write_benchmark_scenes(tmp_path):
    paths = write_benchmark_scenes(tmp_path / "out")
    assert [p.name for p in paths] == [f"{n}.json" for n in NAMES] + ["README.md"]
    for name in ("box_corner_3walls", "parallelogram_wall_2d"):
        assert (tmp_path / "out" / f"{name}.json").read_text() == (
            SCENE_DIR / f"{name}.json"
        ).read_text()


def test_contact_counts_span_the_papers_range():
    counts = {benchmark_scene(name).n_contacts for name in NAMES}
    assert min(counts) == 1
    assert max(counts) >= 16
    assert {1, 2, 3, 4, 6, 8, 12, 16} <= counts


def test_covers_the_papers_environments():
    for needle in (
        "cup_on_table",
        "book_sandwiched",
        "book_shelf_corner",
        "box_corner_3walls",
        "peg_in_hole",
        "sphere_in_bowl",
        "bowl_in_bowl",
        "slope",
        "_2d",
    ):
        assert any(needle in name for name in NAMES), needle
    assert {4, 6, 8} <= {
        benchmark_scene(n).n_contacts for n in NAMES if n.startswith("cup_on_table")
    }
    assert {4, 8} <= {benchmark_scene(n).n_contacts for n in NAMES if n.startswith("peg_in_hole")}
    assert len([n for n in NAMES if "bowl_in_bowl" in n]) >= 3


@pytest.mark.parametrize("name", NAMES)
def test_scene_conventions(name):
    scene = benchmark_scene(name)
    assert scene.dim in (2, 3)
    assert scene.k == (2 if scene.dim == 3 else 1)
    assert 1 <= len(scene.hand_contacts) <= 2
    for hand in scene.hand_contacts:
        assert hand.mu == pytest.approx(0.8)
        assert 20.0 <= hand.max_normal_force <= 50.0
    assert 0.1 <= scene.mass <= 2.0
    np.testing.assert_array_equal(scene.com, np.zeros(scene.dim))  # object frame at the COM
    assert np.linalg.norm(scene.gravity) == pytest.approx(STANDARD_GRAVITY, rel=1e-12)
    for c in scene.contacts:
        assert 0.0 < c.mu <= 1.0
    # realistic sizes: everything within 0.2 m of the centre of mass
    P, _ = arrays(scene)
    assert np.max(np.linalg.norm(P, axis=1)) < 0.2


@pytest.mark.parametrize("name", NAMES)
def test_normals_point_into_the_object(name):
    # Every object is convex (a cup or bowl by its convex hull) and its centre of mass is
    # inside, so a normal into the object points to the COM's side of the tangent plane.
    scene = benchmark_scene(name)
    for hands in (False, True):
        P, Nn = arrays(scene, hands)
        inward = np.einsum("ij,ij->i", scene.com - P, Nn)
        assert np.all(inward > 1e-4), (name, "hand" if hands else "env", inward)


@pytest.mark.parametrize("name", NAMES)
def test_no_duplicate_contacts(name):
    P, Nn = arrays(benchmark_scene(name))
    keys = {(tuple(p), tuple(n)) for p, n in zip(P.tolist(), Nn.tolist(), strict=True)}
    assert len(keys) == len(P)


def test_gravity_in_the_object_frame():
    def angle_to_down(scene):  # angle between gravity and the supporting normal's opposite
        n = scene.contacts[0].normal
        cos = -scene.gravity @ n / np.linalg.norm(scene.gravity)
        return math.degrees(math.acos(min(1.0, cos)))

    assert angle_to_down(benchmark_scene("box_on_slope_30deg")) == pytest.approx(30.0)
    np.testing.assert_allclose(
        benchmark_scene("box_on_slope_30deg").gravity,
        [-STANDARD_GRAVITY / 2, 0.0, -STANDARD_GRAVITY * 0.75**0.5],
    )
    assert angle_to_down(benchmark_scene("box_tilted_on_edge")) == pytest.approx(0.0, abs=1e-6)
    assert angle_to_down(benchmark_scene("box_on_table")) == 0.0
    np.testing.assert_array_equal(
        benchmark_scene("block_corner_2d").gravity, [0.0, -STANDARD_GRAVITY]
    )


# --------------------------------------------------------------------------- exact geometry


def test_corner_box_is_exact():
    scene = benchmark_scene("box_corner_3walls")
    P, Nn = arrays(scene)
    assert scene.n_contacts == 12
    assert set(np.abs(P).ravel().tolist()) == {0.05}  # every contact is a cube vertex
    for axis in range(3):  # each face: 4 contacts with the same normal e_axis, on x_axis = -0.05
        on_face = Nn[:, axis] == 1.0
        assert on_face.sum() == 4
        assert np.all(P[on_face, axis] == -0.05)
    # the corner vertex is shared by the three faces
    assert (P == -0.05).all(axis=1).sum() == 3


def test_opposite_ring_contacts_have_exactly_opposite_rows():
    scene = peg_in_hole(4)
    R = normal_rows(scene)
    # contacts i and i + 2 of each ring of 4 are antipodal: N_i = -N_{i+2} exactly
    for ring in (0, 4):
        for i in (0, 1):
            np.testing.assert_array_equal(R[ring + i], -R[ring + i + 2])


@pytest.mark.parametrize(
    ("name", "centre", "radius"),
    [
        ("sphere_in_bowl_3", (0.0, 0.0, 0.0), 0.03),
        ("sphere_in_bowl_6", (0.0, 0.0, 0.0), 0.03),
        ("bowl_in_bowl_8", (0.0, 0.0, 0.04), 0.08),
        ("bowl_in_bowl_16", (0.0, 0.0, 0.04), 0.08),
    ],
)
def test_spherical_contacts_lie_on_the_sphere_with_normals_at_its_centre(name, centre, radius):
    P, Nn = arrays(benchmark_scene(name))
    offsets = np.asarray(centre) - P
    np.testing.assert_allclose(np.linalg.norm(offsets, axis=1), radius, rtol=0, atol=1e-12)
    np.testing.assert_allclose(offsets / radius, Nn, rtol=0, atol=1e-10)


def test_cup_rim_is_coplanar_with_one_tangent_frame():
    scene = benchmark_scene("cup_on_table_8")
    P, Nn = arrays(scene)
    assert np.all(P[:, 2] == -0.04)
    assert np.all(Nn == [0.0, 0.0, 1.0])
    np.testing.assert_allclose(np.linalg.norm(P[:, :2], axis=1), 0.04, rtol=0, atol=1e-12)
    assert len({tuple(c.tangent) for c in scene.contacts}) == 1


def test_no_negative_zero_in_files():
    for path in SCENE_DIR.glob("*.json"):
        assert not re.search(r"-0\.0(?![0-9])", path.read_text()), path.name


# --------------------------------------------------------------------------- mode counts


def test_three_wall_corner_has_136_cs_modes():
    # DESIGN.md's sanity case (and the AMP paper's 136-mode outlier).
    assert count_faces(normal_rows(benchmark_scene("box_corner_3walls"))) == 136


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_cs_mode_counts(name):
    assert count_faces(normal_rows(benchmark_scene(name))) == EXPECTED_N_CS[name]


def test_face_oracle_on_shared_single_box():
    # one box on a table: empty, 4 vertices, 4 edges, the face = 10 cs-modes (DESIGN.md cases)
    assert count_faces(normal_rows(box_against_planes(CUBE, ("-z",)))) == 10


# --------------------------------------------------------------------------- lookup


def test_unknown_scene_suggests_the_closest():
    with pytest.raises(InvalidOption, match=re.escape('did you mean "box_corner_3walls"?')):
        benchmark_scene("box_corner_3wall")


def test_bad_builder_arguments():
    with pytest.raises(InvalidOption, match=re.escape("n_grid: expected >= 2")):
        box_against_planes(CUBE, ("-z",), n_grid=1)
    with pytest.raises(InvalidOption, match=re.escape("face: expected a sign and an axis")):
        box_against_planes((0.1, 0.1), ("-z",), hands=(("+y", 0.0),))
    with pytest.raises(InvalidOption, match="hands"):
        box_against_planes((0.1, 0.1, 0.1), ("-z",), hands=(("+z", 2.0, 0.0),))


# --------------------------------------------------------------------------- scaling study


@pytest.mark.parametrize("kind", SCALING_KINDS)
def test_scaling_scenes(kind):
    for n in (1, 2, 5, 10, 16, 20, 24):
        scene = scaling_scene(n, np.random.default_rng(n), kind)
        assert scene.name == f"scaling_{kind}_{n}"
        assert (scene.dim, scene.k, scene.n_contacts) == (3, 2, n)
        assert len(scene.hand_contacts) == 1
        P, Nn = arrays(scene)
        assert np.all(np.einsum("ij,ij->i", scene.com - P, Nn) > 0.0)
        # the object can always move away: some twist separates every contact
        away = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0] if kind == "ellipsoid" else [1, 1, 1, 0, 0, 0]
        assert np.all(normal_rows(scene) @ np.asarray(away, dtype=float) > 0.0)


@pytest.mark.parametrize("kind", SCALING_KINDS)
def test_scaling_scenes_are_deterministic(kind):
    a = scaling_scene(12, np.random.default_rng(7), kind)
    b = scaling_scene(12, np.random.default_rng(7), kind)
    c = scaling_scene(12, np.random.default_rng(8), kind)
    np.testing.assert_array_equal(arrays(a)[0], arrays(b)[0])
    assert not np.array_equal(arrays(a)[0], arrays(c)[0])


def test_ellipsoid_scaling_scene_is_generic():
    R = normal_rows(scaling_scene(20, np.random.default_rng(0), "ellipsoid"))
    assert np.linalg.matrix_rank(R) == 6
    gram = np.abs(R @ R.T) - np.eye(len(R))
    assert gram.max() < 1.0 - 1e-6  # no two rows parallel


def test_corner_scaling_scene_is_structured():
    _, Nn = arrays(scaling_scene(9, np.random.default_rng(0), "corner"))
    assert {tuple(n) for n in Nn.tolist()} == {(0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)}


def test_scaling_scene_rejects_bad_input():
    rng = np.random.default_rng(0)
    with pytest.raises(InvalidOption, match="kind"):
        scaling_scene(3, rng, "torus")
    with pytest.raises(InvalidOption, match="n_contacts"):
        scaling_scene(0, rng)


def test_committed_files_are_plain_json():
    for name in ("box_on_table", "parallelogram_wall_2d"):
        data = json.loads((SCENE_DIR / f"{name}.json").read_text())
        assert set(data) == {
            "name",
            "dim",
            "k",
            "contacts",
            "hand_contacts",
            "mass",
            "com",
            "gravity",
        }
