"""The closest twist in a mode and single shooting."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.contact import scene_rows
from amp_gym.control import closest_twist_in_mode, mode_cone, se3_exp, single_shoot
from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes import enumerate_modes, sign_vector
from amp_gym.scene import scene_from_dict

BOX = scene_from_dict(
    {
        "dim": 3,
        "contacts": [
            {"point": [x, y, -0.05], "normal": [0, 0, 1]}
            for x in (0.05, -0.05)
            for y in (0.05, -0.05)
        ],
    }
)


def test_mode_cone_rows_contain_the_certificate():
    rows = scene_rows(BOX)
    modes = enumerate_modes(BOX, "brute", "brute")
    for cs in modes.cs.signs:
        lat = modes.ss[cs]
        for ss, v in zip(lat.signs, lat.interior_points, strict=True):
            A_eq, A_ge = mode_cone(rows, cs, ss)
            v_s = v.copy()
            v_s[3:] *= rows.length_scale
            assert np.allclose(A_eq @ v_s, 0, atol=1e-9)
            assert np.all(A_ge @ v_s > 0)


def test_mode_cone_rejects_wrong_strings():
    with pytest.raises(DegenerateGeometryError, match="expected 4 cs characters"):
        mode_cone(scene_rows(BOX), "000", "")


def test_sliding_mode_twist_is_the_projection_of_the_desired_one():
    rows = scene_rows(BOX)
    modes = enumerate_modes(BOX, "brute", "brute")
    # all four contacts sliding in +x (sign + on u_0 = t_x rows, 0 on t_y rows)
    tx = BOX.contacts[0].tangent
    assert np.allclose(np.abs(tx), [1, 0, 0]) or np.allclose(np.abs(tx), [0, 1, 0])
    desired = np.array([0.1, 0.0, 0.05, 0.0, 0.0, 0.0])  # push forward and a bit up
    lat = modes.ss["0000"]
    target = sign_vector(rows.T[[0, 1, 2, 3, 4, 5, 6, 7]], desired)
    v = closest_twist_in_mode(rows, "0000", target, desired, lat.interior_points[lat.index(target)])
    assert sign_vector(rows.T, np.concatenate([v[:3], v[3:] * rows.length_scale])) == target
    assert v[2] == pytest.approx(0.0, abs=1e-9)  # contacting: no vertical motion
    assert v[0] == pytest.approx(0.1, rel=0.15)


def test_se3_exp_pure_rotation_about_an_axis_through_a_point_keeps_the_point():
    p = np.array([0.05, 0.0, -0.05])  # pivot edge point
    w = np.array([0.0, 1.0, 0.0])
    twist = np.concatenate([-np.cross(w, p), w])  # point p has zero velocity
    T = se3_exp(twist, 0.3)
    np.testing.assert_allclose(T[:3, :3] @ p + T[:3, 3], p, atol=1e-12)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)


def test_single_shoot_fingers_move_with_the_object_and_stop_at_infeasible_knot():
    twist = np.array([0.1, 0, 0, 0, 0, 0])
    plan = single_shoot(np.eye(4), twist, 1.0, 10, np.array([[-0.05, 0, 0]]))
    assert plan.feasible and plan.poses.shape == (11, 4, 4)
    np.testing.assert_allclose(plan.finger_points[-1, 0], [0.05, 0, 0], atol=1e-12)
    calls = []
    plan2 = single_shoot(
        np.eye(4),
        twist,
        1.0,
        10,
        np.zeros((1, 3)),
        feasible_at=lambda G: calls.append(G) or len(calls) <= 3,
    )
    # knots 1-3 pass, knot 4 fails: the start and 3 knots are kept
    assert plan2.n_feasible == 4 and not plan2.feasible and plan2.truncated().times.shape == (4,)
    np.testing.assert_allclose(calls[0], se3_exp(twist, 0.1), atol=1e-12)  # motion since start


@pytest.mark.parametrize(
    "bad", [dict(horizon=0.0), dict(n_knots=0), dict(twist=np.full(6, np.nan))]
)
def test_single_shoot_rejects_bad_input(bad):
    args = dict(
        pose=np.eye(4), twist=np.zeros(6), horizon=1.0, n_knots=2, hand_points=np.zeros((1, 3))
    )
    args.update(bad)
    with pytest.raises(DegenerateGeometryError):
        single_shoot(**args)


@pytest.mark.parametrize("scale", [0.0, 1e-9, 1e-4, 0.3, 2.5])
def test_se3_exp_matches_the_matrix_exponential(scale):
    from scipy.linalg import expm

    rng = np.random.default_rng(3)
    twist = rng.normal(size=6)
    twist[3:] *= scale
    xi = np.zeros((4, 4))
    w = twist[3:]
    xi[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
    xi[:3, 3] = twist[:3]
    np.testing.assert_allclose(se3_exp(twist, 0.7), expm(0.7 * xi), atol=1e-12)


def test_a_mode_without_strict_rows_holds_the_projection_onto_its_subspace():
    from amp_gym.amp import ranking_twists, velocity_subspace

    # two contacts on an edge of a tilted block: V is the rotation about the edge
    up = np.array([np.sin(0.3), 0.0, np.cos(0.3)])
    scene = scene_from_dict(
        {
            "dim": 3,
            "contacts": [
                {"point": [-0.025, y, -0.05], "normal": up.tolist()} for y in (0.04, -0.04)
            ],
        }
    )
    rows = scene_rows(scene)
    L = rows.length_scale
    B = velocity_subspace(rows, "00", "0000")
    rng = np.random.default_rng(5)
    for _ in range(10):
        desired = rng.normal(size=6)
        v = closest_twist_in_mode(rows, "00", "0000", desired, np.zeros(6))  # zero certificate
        v_s, d_s = v.copy(), desired.copy()
        v_s[3:] *= L
        d_s[3:] *= L
        np.testing.assert_allclose(v_s, B @ (B.T @ d_s), atol=1e-12)  # exactly P_V d
        np.testing.assert_allclose(np.vstack([rows.N, rows.T]) @ v_s, 0.0, atol=1e-12)
        # the executor holds the twist the mode was ranked by
        unit = ranking_twists(np.zeros((1, 6)), [B], d_s)[0, 0]
        np.testing.assert_allclose(v_s / np.linalg.norm(v_s), unit, atol=1e-12)
    # a desired twist orthogonal to V (a slide along the edge) gives no motion
    slide = np.array([0.0, 0.1, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(
        closest_twist_in_mode(rows, "00", "0000", slide, np.zeros(6)), 0.0
    )
