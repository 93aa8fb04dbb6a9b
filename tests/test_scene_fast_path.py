"""make_contacts / make_scene build the scenes scene_from_dict builds, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.errors import SceneError
from amp_gym.scene import HandContact, make_contacts, make_scene, scene_from_dict


def _random_rows(rng: np.random.Generator, n: int, dim: int) -> np.ndarray:
    rows = rng.normal(size=(n, dim)) * 10.0 ** rng.integers(-6, 3, size=(n, 1))
    # axis-aligned and tied normals, as the simulator's face normals are
    special = rng.random(n) < 0.3
    rows[special] = np.round(rows[special])
    rows[np.all(rows == 0.0, axis=1)] = 1.0
    return rows


def _same(a, b) -> None:
    assert type(a) is type(b)
    for name in ("point", "normal", "tangent"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype
        assert x.tobytes() == y.tobytes(), name  # bit for bit, signs of zeros included
    assert a.mu == b.mu
    if isinstance(a, HandContact):
        assert a.max_normal_force == b.max_normal_force
        assert a.torsional_friction == b.torsional_friction


@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize("dim", [2, 3])
def test_make_contacts_equals_scene_from_dict(seed, dim):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 12))
    points, normals = _random_rows(rng, n, dim), _random_rows(rng, n, dim)
    tangents = _random_rows(rng, n, dim)
    mus = rng.random(n) * 2.0
    forces = [None if rng.random() < 0.5 else float(rng.random() * 10 + 0.1) for _ in range(n)]
    gammas = [0.0 if dim == 2 or rng.random() < 0.5 else float(rng.random() * 0.01) for _ in range(n)]
    entries = [
        {"point": p.tolist(), "normal": q.tolist(), "mu": float(m)}
        for p, q, m in zip(points, normals, mus, strict=True)
    ]
    hand_entries = [dict(e, tangent=t.tolist()) for e, t in zip(entries, tangents, strict=True)]
    for e, f, g in zip(hand_entries, forces, gammas, strict=True):
        if f is not None:
            e["max_normal_force"] = f
        if g != 0.0:
            e["torsional_friction"] = g
    k = 2 if dim == 3 else 1
    env = make_contacts(points, normals, mus)
    try:  # a random tangent may be parallel to its normal: then both must reject it
        ref = scene_from_dict(
            {"dim": dim, "k": k, "contacts": entries, "hand_contacts": hand_entries}
        )
    except SceneError as error:
        with pytest.raises(SceneError) as caught:
            make_contacts(points, normals, mus, tangents, forces, gammas, hand=True)
        assert str(caught.value) == str(error)
        return
    hands = make_contacts(points, normals, mus, tangents, forces, gammas, hand=True)
    for a, b in zip(env, ref.contacts, strict=True):
        _same(a, b)
    for a, b in zip(hands, ref.hand_contacts, strict=True):
        _same(a, b)
    if dim == 3:
        scene = make_scene(env, hands, k=k, mass=1.0)
        assert scene.length_scale == ref.length_scale
        assert scene.gravity.tobytes() == ref.gravity.tobytes()
        assert scene.com.tobytes() == ref.com.tobytes()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p, n, m, t: p.__setitem__((1, 0), np.nan), r"contacts\[1\]\.point\[0\]"),
        (lambda p, n, m, t: n.__setitem__(2, 0.0), r"contacts\[2\]\.normal"),
        (lambda p, n, m, t: n.__setitem__((0, 2), np.inf), r"contacts\[0\]\.normal\[2\]"),
        (lambda p, n, m, t: m.__setitem__(1, -0.1), r"contacts\[1\]\.mu"),
        (lambda p, n, m, t: t.__setitem__(2, n[2] * 3.0), r"contacts\[2\]\.tangent"),
    ],
)
def test_make_contacts_raises_scene_from_dicts_error(change, message):
    rng = np.random.default_rng(0)
    points, normals = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    tangents, mus = rng.normal(size=(3, 3)), np.full(3, 0.5)
    change(points, normals, mus, tangents)
    with pytest.raises(SceneError, match=message):
        make_contacts(points, normals, mus, tangents)


@pytest.mark.parametrize(
    ("gamma", "hand", "dim", "message"),
    [
        (-0.01, True, 3, r"hand_contacts\[1\]\.torsional_friction: expected a length >= 0"),
        (float("nan"), True, 3, r"hand_contacts\[1\]\.torsional_friction: expected a finite"),
        ("x", True, 3, r"hand_contacts\[1\]\.torsional_friction: expected a number"),
        (0.01, True, 2, r"hand_contacts\[1\]\.torsional_friction: a planar contact"),
        (0.01, False, 3, "torsional_friction is for hand contacts only"),
    ],
)
def test_make_contacts_rejects_bad_torsional_friction(gamma, hand, dim, message):
    p = np.zeros((2, dim))
    n = np.tile(np.eye(dim)[-1], (2, 1))
    with pytest.raises(SceneError, match=message):
        make_contacts(p, n, [0.5, 0.5], torsional_friction=[0.0, gamma], hand=hand)


def test_make_contacts_rejects_bad_force_limits_and_shapes():
    p, n = np.zeros((2, 3)), np.tile([0.0, 0.0, 1.0], (2, 1))
    with pytest.raises(SceneError, match=r"hand_contacts\[1\]\.max_normal_force"):
        make_contacts(p, n, [0.5, 0.5], max_normal_force=[1.0, -2.0], hand=True)
    with pytest.raises(SceneError, match="max_normal_force is for hand contacts"):
        make_contacts(p, n, [0.5, 0.5], max_normal_force=[1.0, 2.0])
    with pytest.raises(SceneError, match="one mu"):
        make_contacts(p, n, [0.5])
    with pytest.raises(SceneError, match="one mu"):
        make_contacts(p, n, [0.5, 0.5], torsional_friction=[0.01], hand=True)
    with pytest.raises(SceneError, match="normals of shape"):
        make_contacts(p, n[:1], [0.5, 0.5])
    assert make_contacts(np.zeros((0, 3)), np.zeros((0, 3)), []) == ()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mass": 0.0}, "mass"),
        ({"mass": float("nan")}, "mass"),
        ({"com": [0.0, np.nan, 0.0]}, r"com\[1\]"),
        ({"gravity": [0.0, 0.0]}, "gravity"),
        ({"k": 0}, "k"),
    ],
)
def test_make_scene_checks_as_scene_from_dict(kwargs, message):
    with pytest.raises(SceneError, match=message):
        make_scene((), **kwargs)
