"""Generator matrix, external wrench and active sets of Problem 7.1."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.amp import SceneDynamics, contact_dynamics, gravity_wrench, split_mode
from amp_gym.contact import active_generators, friction_generators
from amp_gym.errors import DegenerateGeometryError
from amp_gym.highs import INF
from amp_gym.scene import scene_from_dict
from tests.amp.helpers import G, box_scene


def test_columns_are_the_contact_generators_then_the_hand_generators():
    hand = {"point": [0, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8, "max_normal_force": 20.0}
    scene = box_scene(hands=[hand])
    dyn = contact_dynamics(scene)
    L = scene.length_scale
    assert dyn.B.shape == (5 * 4, 6) and dyn.n_gen == 20 and dyn.n_per_contact == 4
    for i, c in enumerate(scene.contacts):
        np.testing.assert_allclose(dyn.B[dyn.contact_columns(i)], friction_generators(c, 2, L))
    np.testing.assert_allclose(
        dyn.B[dyn.hand_columns(0)], friction_generators(scene.hand_contacts[0], 2, L)
    )
    # every generator has unit normal component: a weight is a normal force (N)
    normals = np.array([c.normal for c in (*scene.contacts, *scene.hand_contacts)])
    np.testing.assert_allclose(
        np.einsum("gi,gi->g", dyn.B[:, :3], np.repeat(normals, 4, axis=0)), 1.0
    )
    S, limit = dyn.hand_rows
    assert S.shape == (1, 20) and S[0, 16:].tolist() == [1.0] * 4 and S[0, :16].sum() == 0
    np.testing.assert_allclose(limit, [20.0 / (1.0 * G)])


def test_external_wrench_is_gravity_at_the_com_scaled_by_length_and_force():
    data = {
        "dim": 3,
        "contacts": [{"point": [0, 0, -2.0], "normal": [0, 0, 1]}],
        "mass": 2.0,
        "com": [0.5, -0.25, 0.0],
        "gravity": [0, 0, -9.81],
    }
    scene = scene_from_dict(data)
    dyn = contact_dynamics(scene)
    F, L = 2.0 * 9.81, 2.0
    assert dyn.force_scale == pytest.approx(F) and dyn.length_scale == pytest.approx(L)
    f = np.array([0, 0, -F])
    expected = np.r_[f, np.cross(np.array([0.5, -0.25, 0.0]) / L, f)] / F
    np.testing.assert_allclose(dyn.w_ext, expected)
    np.testing.assert_allclose(gravity_wrench(scene), expected * F)
    extra = np.array([1.0, 0, 0, 0, 0, 4.0])  # 1 N along x, 4 N·m about z
    dyn2 = contact_dynamics(scene, extra_wrench=extra)
    np.testing.assert_allclose(dyn2.w_ext - dyn.w_ext, np.array([1.0, 0, 0, 0, 0, 4.0 / L]) / F)
    with pytest.raises(DegenerateGeometryError, match="extra_wrench"):
        contact_dynamics(scene, extra_wrench=np.zeros(3))


def test_planar_wrench_and_generators():
    scene = scene_from_dict(
        {
            "dim": 2,
            "contacts": [{"point": [1.0, -1.0], "normal": [0, 1], "mu": 0.5}],
            "com": [0.5, 0.0],
        }
    )
    dyn = contact_dynamics(scene)
    L = np.sqrt(2.0)
    assert dyn.B.shape == (2, 3)
    # n - μ t, n + μ t with t = [-1, 0]: forces (0.5, 1) and (-0.5, 1); moment p/L × f
    p = np.array([1.0, -1.0]) / L
    for row, f in zip(dyn.B, ([0.5, 1.0], [-0.5, 1.0]), strict=True):
        np.testing.assert_allclose(row, [f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    np.testing.assert_allclose(dyn.w_ext, [0.0, -1.0, (0.5 / L) * -1.0])


@pytest.mark.parametrize(
    ("ss", "n_active"),
    [("00", 4), ("+0", 2), ("0-", 2), ("++", 1), ("-+", 1)],
)
def test_active_sets_follow_design_md(ss, n_active):
    """Sticking: all 2k; sliding along a dividing line: the two beside the opposite ray;
    in an open sector: the one in the opposite sector; separating: none."""
    scene = box_scene()
    dyn = contact_dynamics(scene)
    cs = "0+++"
    mask = dyn.active_mask(cs, ss)
    assert mask[dyn.contact_columns(0)].sum() == n_active
    assert not mask[4:].any()  # separating contacts: no generator
    np.testing.assert_array_equal(mask[:4], active_generators(ss, 2))
    # friction opposes sliding: every active generator's tangent part has u_j · f < 0
    # on each sliding row j
    u = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    for m in np.flatnonzero(mask[:4]):
        for j, ch in enumerate(ss):
            if ch != "0":
                assert np.sign(u[j] @ dyn.B[m, :3]) == -(1 if ch == "+" else -1)
    upper = dyn.column_upper(cs, ss)
    assert set(upper.tolist()) <= {0.0, INF} and (upper == INF).sum() == n_active


def test_hand_contacts_are_always_sticking():
    scene = box_scene(hands=[{"point": [0, 0, 0.5], "normal": [0, 0, -1]}])
    dyn = contact_dynamics(scene)
    assert dyn.active_mask("++++", "")[dyn.hand_columns(0)].all()
    assert dyn.active_mask("0000", "+0+0+0+0")[dyn.hand_columns(0)].all()


@pytest.mark.parametrize(
    ("cs", "ss"),
    [("000", "00000000"), ("0000", "0000000"), ("00a0", "00000000"), ("0000", "0000000x")],
)
def test_malformed_modes_are_rejected(cs, ss):
    dyn = contact_dynamics(box_scene())
    with pytest.raises(DegenerateGeometryError, match="_mode"):
        dyn.active_mask(cs, ss)


def test_split_mode():
    assert split_mode("0+|+0") == ("0+", "+0")
    assert split_mode("++|") == ("++", "")
    with pytest.raises(DegenerateGeometryError, match="mode"):
        split_mode("0+")


def test_scene_dynamics_equals_contact_dynamics_of_each_hand_set_exactly():
    # hand sets inside the environment's radius (same L) and beyond it (larger L), with and
    # without force limits, and an extra wrench: every array must be bit-identical
    rng = np.random.default_rng(3)
    hand_sets = [[]]
    for radius in (0.3, 0.6, 2.5):
        for n in (1, 2):
            hands = []
            for _ in range(n):
                p = rng.normal(size=3)
                p *= radius / np.linalg.norm(p)
                limit = None if rng.random() < 0.5 else float(rng.uniform(1, 30))
                hands.append(
                    {
                        "point": p.tolist(),
                        "normal": (-p / radius).tolist(),
                        "mu": 0.7,
                        "max_normal_force": limit,
                    }
                )
            hand_sets.append(hands)
    extra = np.array([0.5, -1.0, 0.2, 0.03, 0.0, -0.1])
    shared = SceneDynamics(box_scene(), extra)
    prepared = SceneDynamics(box_scene(), extra)
    scenes = [box_scene(hands=hands) for hands in hand_sets]
    prepared.prepare([s.hand_contacts for s in scenes[::2]])  # some sets built in batch
    assert len(prepared._hand_rows) == sum(len(s.hand_contacts) for s in scenes[::2])
    for scene in scenes:
        ref = contact_dynamics(scene, extra)
        for dyn in (
            shared.with_hands(scene.hand_contacts),
            prepared.with_hands(scene.hand_contacts),
        ):
            assert dyn.length_scale == ref.length_scale == scene.length_scale
            for name in ("B", "w_ext", "hand_limits"):
                assert np.array_equal(getattr(dyn, name), getattr(ref, name)), name
            assert (dyn.n_contacts, dyn.n_hand, dyn.k, dyn.force_scale) == (
                ref.n_contacts,
                ref.n_hand,
                ref.k,
                ref.force_scale,
            )
    assert not shared.with_hands(()).B.flags.writeable
    with pytest.raises(DegenerateGeometryError, match="extra_wrench"):
        SceneDynamics(box_scene(), np.zeros(2))


def test_length_scales_are_the_largest_point_norm_bit_for_bit():
    # Scene.length_scale and SceneDynamics.length_scale take √(p·p) per point: equal, bit
    # for bit, to the largest np.linalg.norm over every contact (1 when all are at 0)
    rng = np.random.default_rng(3)
    for trial in range(200):
        dim = 2 if trial % 4 == 0 else 3
        n, n_hand = int(rng.integers(0, 4)), int(rng.integers(0, 3))
        scale = 10.0 ** rng.uniform(-4, 1)

        def contact(scale=scale, dim=dim):
            normal = rng.normal(size=dim)
            return {"point": (rng.normal(size=dim) * scale).tolist(), "normal": normal.tolist()}

        env = scene_from_dict({"dim": dim, "contacts": [contact() for _ in range(n)]})
        hands = scene_from_dict(
            {"dim": dim, "contacts": [], "hand_contacts": [contact() for _ in range(n_hand)]}
        ).hand_contacts
        scene = env.with_hand_contacts(hands)
        norms = [float(np.linalg.norm(c.point)) for c in (*scene.contacts, *hands)]
        expected = max(norms, default=0.0) or 1.0
        assert scene.length_scale == expected
        assert SceneDynamics(env).length_scale(hands) == expected
