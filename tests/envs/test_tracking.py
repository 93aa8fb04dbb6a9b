"""The executor's tracking targets: interpolated waypoints, checked step by step."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.envs.executor import tracking_targets


def _target_at(times, points, normals, offsets, t):
    """The target at time t, by locating the knot interval with a scan (independent)."""
    k = max(i for i in range(len(times) - 1) if times[i] <= t)
    a = (t - times[k]) / (times[k + 1] - times[k])
    p = (1 - a) * points[k] + a * points[k + 1]
    n = (1 - a) * normals[k] + a * normals[k + 1]
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    return p - offsets[:, None] * n


@pytest.mark.parametrize("every", [1, 2, 3])
def test_tracking_targets_interpolate_the_waypoints_at_each_update(every):
    rng = np.random.default_rng(every)
    n_knots, n_fingers, dt = 5, 2, 1.0 / 240.0
    times = np.linspace(0.0, 0.25, n_knots + 1)
    times[-1] = 0.2371  # a cut plan: the last knot is the cut point
    points = rng.normal(size=(n_knots + 1, n_fingers, 3))
    normals = rng.normal(size=(n_knots + 1, n_fingers, 3))
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    offsets = np.array([0.008, 0.006])
    n_sub = int(round(times[-1] / dt))
    targets = tracking_targets(times, points, normals, offsets, dt, n_sub, every)
    assert targets.shape == (-(-n_sub // every), n_fingers, 3)
    for j, target in enumerate(targets):
        t = min((j + 1) * every * dt, times[-1])
        assert target == pytest.approx(_target_at(times, points, normals, offsets, t), abs=1e-12)
    # the last target is the plan's end, offset along its normal
    end = points[-1] - offsets[:, None] * normals[-1]
    assert targets[-1] == pytest.approx(end, abs=1e-12)
    # at a knot the target is that knot's (the normals are unit there)
    assert tracking_targets(times, points, normals, offsets, times[1], 1, 1)[0] == pytest.approx(
        points[1] - offsets[:, None] * normals[1], abs=1e-12
    )
