"""Velocity-constraint rows N, T and friction generators (DESIGN.md conventions)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from amp_gym.contact import (
    active_generators,
    dividing_directions,
    friction_generators,
    generator_directions,
    generator_sign_table,
    jacobian_rows,
    normal_rows,
    scene_rows,
    stacked_friction_generators,
    tangent_rows,
    wrench_rows,
)
from amp_gym.errors import DegenerateGeometryError
from amp_gym.scene import Scene, scene_from_dict

unit3 = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


def contact3(point, normal, **kw):
    return scene_from_dict(
        {"dim": 3, "k": kw.pop("k", 2), "contacts": [{"point": point, "normal": normal, **kw}]}
    )


def test_normal_row_is_n_and_p_cross_n():
    s = contact3([0.5, 0.5, -0.5], [0, 0, 1])
    np.testing.assert_allclose(normal_rows(s.contacts), [[0, 0, 1, 0.5, -0.5, 0]])


def test_planar_rows():
    s = scene_from_dict({"dim": 2, "contacts": [{"point": [0.5, -0.5], "normal": [0, 1]}]})
    # N = [nx, ny, px*ny - py*nx], t = [-ny, nx] = [-1, 0], T = [tx, ty, px*ty - py*tx]
    np.testing.assert_allclose(normal_rows(s.contacts), [[0, 1, 0.5]])
    np.testing.assert_allclose(tangent_rows(s.contacts, 1), [[-1, 0, -0.5]])


def test_row_value_is_point_velocity_along_direction():
    rng = np.random.default_rng(0)
    p, n = rng.normal(size=3), rng.normal(size=3)
    s = contact3(p.tolist(), n.tolist(), k=3)
    v = rng.normal(size=6)
    point_velocity = v[:3] + np.cross(v[3:], p)
    assert normal_rows(s.contacts)[0] @ v == pytest.approx(s.contacts[0].normal @ point_velocity)
    T = tangent_rows(s.contacts, 3)
    u = dividing_directions(s.contacts[0].normal, s.contacts[0].tangent, 3)
    np.testing.assert_allclose(T @ v, u @ point_velocity)


def test_k2_dividing_directions_are_tx_ty():
    s = contact3([0, 0, 0], [0, 0, 1], tangent=[1, 0, 0])
    u = dividing_directions(s.contacts[0].normal, s.contacts[0].tangent, 2)
    np.testing.assert_allclose(u, [[1, 0, 0], [0, 1, 0]], atol=1e-15)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_generators_are_sector_bisectors(k):
    n, t = np.array([0.0, 0, 1]), np.array([1.0, 0, 0])
    d = generator_directions(n, t, k)
    u = dividing_directions(n, t, k)
    assert d.shape == (2 * k, 3)
    # strictly inside a sector: never on a dividing line, and each sector has exactly one
    dots = d @ u.T
    assert np.all(np.abs(dots) > 1e-9)
    assert len({tuple(np.sign(r)) for r in dots}) == 2 * k
    # equidistant from the two lines bounding its sector (bisector)
    line_angles = np.sort(np.concatenate([np.arctan2(u[:, 1], u[:, 0]) + np.pi / 2] * 1) % np.pi)
    for vec in d:
        a = np.arctan2(vec[1], vec[0]) % np.pi
        gaps = np.abs(((a - line_angles) + np.pi / 2) % np.pi - np.pi / 2)
        assert np.sort(gaps)[0] == pytest.approx(np.pi / (2 * k))


@pytest.mark.parametrize("k", [1, 2, 3])
def test_active_generator_counts(k):
    table = generator_sign_table(k)
    assert active_generators("0" * k, k).sum() == 2 * k  # sticking: all
    for row in table:  # every open sector: one generator, the opposite one
        ss = "".join("+" if x > 0 else "-" for x in row)
        mask = active_generators(ss, k)
        assert mask.sum() == 1
        assert np.all(table[mask][0] == -row)


def test_active_generators_on_a_dividing_line_k2():
    # sliding along +t_y (u_0 · vel = 0, u_1 · vel > 0): two generators beside -t_y
    mask = active_generators("0+", 2)
    d = generator_directions(np.array([0.0, 0, 1]), np.array([1.0, 0, 0]), 2)
    assert mask.sum() == 2
    assert np.all(d[mask][:, 1] < 0)


def test_active_generators_rejects_bad_strings():
    with pytest.raises(ValueError, match="expected 2 characters"):
        active_generators("0", 2)


@settings(max_examples=50, deadline=None, derandomize=True)
@given(unit3, unit3, st.floats(0, 2), st.integers(1, 4))
def test_generator_wrenches(p, n, mu, k):
    s = contact3(p, n, mu=mu, k=k)
    c = s.contacts[0]
    G = friction_generators(c, k)
    # normal component 1 and tangential magnitude mu for every generator
    np.testing.assert_allclose(G[:, :3] @ c.normal, 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(G[:, :3] - c.normal, axis=1), mu, atol=1e-12)
    np.testing.assert_allclose(G[:, 3:], np.cross(c.point, G[:, :3]), atol=1e-12)


def test_scene_rows_are_length_scaled_and_to_physical_inverts():
    s = scene_from_dict(
        {
            "dim": 3,
            "contacts": [
                {"point": [2.0, 0, -1.0], "normal": [0, 0, 1]},
                {"point": [-2.0, 1, -1], "normal": [0, 1, 1]},
            ],
        }
    )
    rows = scene_rows(s)
    L = s.length_scale
    assert L == pytest.approx(np.sqrt(6))
    v_phys = np.array([0.1, -0.2, 0.3, 0.4, 0.5, -0.6])
    v_scaled = v_phys.copy()
    v_scaled[3:] *= L
    np.testing.assert_allclose(rows.N @ v_scaled, normal_rows(s.contacts) @ v_phys)
    np.testing.assert_allclose(rows.to_physical(v_scaled), v_phys)


def test_jacobian_rows_match_rigid_rows():
    s = contact3([0.3, -0.2, 0.1], [0.2, 0.1, 1.0])
    c = s.contacts[0]
    # contact twist Jacobian of a rigid body: point velocity = v + w × p = [I, -[p]x] q
    px = np.array(
        [[0, -c.point[2], c.point[1]], [c.point[2], 0, -c.point[0]], [-c.point[1], c.point[0], 0]]
    )
    J = np.hstack([np.eye(3), -px])[None]
    np.testing.assert_allclose(jacobian_rows(c.normal[None], J), normal_rows(s.contacts))
    with pytest.raises(DegenerateGeometryError, match="jacobians: shape"):
        jacobian_rows(c.normal[None], J[:, :2])


def test_wrench_rows_rejects_mismatched_shapes():
    with pytest.raises(DegenerateGeometryError, match="expected equal shapes"):
        wrench_rows(np.zeros((2, 3)), np.zeros((3, 3)))


#: (dim, k) of the random scenes: planar, and 3D with 1 to 3 dividing planes.
_DIM_K = st.sampled_from([(2, 1), (3, 1), (3, 2), (3, 3)])


def random_scene(seed: int, n: int, dim: int, k: int) -> Scene:
    """``n`` contacts at random points, random normals and friction coefficients."""
    rng = np.random.default_rng(seed)
    contacts = [
        {
            "point": rng.normal(size=dim).tolist(),
            "normal": (rng.normal(size=dim) + 0.1).tolist(),
            "mu": float(rng.uniform(0, 1.5)),
        }
        for _ in range(n)
    ]
    return scene_from_dict({"dim": dim, "k": k, "contacts": contacts})


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.integers(1, 6), _DIM_K)
def test_stacked_generators_equal_one_contact_at_a_time(seed, n, dim_k):
    dim, k = dim_k
    scene = random_scene(seed, n, dim, k)
    L = 0.37
    stacked = stacked_friction_generators(scene.contacts, k, L)
    one_by_one = np.vstack([friction_generators(c, k, L) for c in scene.contacts])
    np.testing.assert_allclose(stacked, one_by_one, atol=1e-15)
    assert stacked.shape == (n * 2 * k, 3 if dim == 2 else 6)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.integers(1, 8), _DIM_K)
def test_stacked_rows_equal_one_contact_at_a_time_bit_for_bit(seed, n, dim_k):
    dim, k = dim_k
    scene = random_scene(seed, n, dim, k)
    contacts = scene.contacts
    normals = np.array([c.normal for c in contacts])
    tangents = np.array([c.tangent for c in contacts])
    stacked = dividing_directions(normals, tangents, k)
    for i, c in enumerate(contacts):
        assert stacked[i].tobytes() == dividing_directions(c.normal, c.tangent, k).tobytes()
    # tangent rows: each contact's dividing directions at its point, contact-major
    T = tangent_rows(contacts, k)
    for i, c in enumerate(contacts):
        dirs = dividing_directions(c.normal, c.tangent, k)
        one = wrench_rows(np.repeat(c.point[None, :], k, axis=0), dirs)
        assert T[i * k : (i + 1) * k].tobytes() == one.tobytes()
    rows = scene_rows(scene)
    L = scene.length_scale
    scaled = [type(c)(point=c.point / L, normal=c.normal, tangent=c.tangent) for c in contacts]
    assert rows.N.tobytes() == normal_rows(scaled).tobytes()
    assert rows.T.tobytes() == tangent_rows(scaled, k).tobytes()


def test_scene_rows_are_kept_per_scene_and_read_only():
    scene = contact3([0.1, 0.0, -0.05], [0.0, 0.0, 1.0])
    rows = scene_rows(scene)
    assert scene_rows(scene) is rows
    with pytest.raises(ValueError, match="read-only"):
        rows.N[0, 0] = 1.0
    other = contact3([0.1, 0.0, -0.05], [0.0, 0.0, 1.0])  # an equal scene: its own rows
    assert scene_rows(other) is not rows
    assert scene_rows(other).N.tobytes() == rows.N.tobytes()
