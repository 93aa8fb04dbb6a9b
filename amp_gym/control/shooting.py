"""Direct single shooting inside one contact mode (AMP §7; Cheng et al. 2021).

A primitive is executed by holding one body twist for a horizon: the object pose is
integrated in closed form (``T(t) = T_0 exp(t ξ)``, the twist in the object frame), the
mode is checked at every knot after the start with the environment moved consistently
(:class:`~amp_gym.control.consistency.ModeAlongPlan`: contacts fixed in the world move in
the object frame, the contact set must not change, the twist must realize the mode and
Problem 7.1 must be feasible), and the plan stops at the first failing knot. Sticking
fingertips move with their contact points, which gives their waypoints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from amp_gym.errors import DegenerateGeometryError
from amp_gym.types import FloatArray, Twist
from amp_gym.vec import norm3

__all__ = ["ShootingPlan", "se3_exp", "single_shoot"]

#: Rotation angle (rad) below which se3_exp uses Taylor coefficients (no 0/0).
_SMALL_ANGLE = 1e-6


def se3_exp(twist: Twist, t: float) -> FloatArray:
    """The rigid motion of holding a body twist for t seconds (closed-form SE(3) exp).

    With ``θ = ‖w‖ t`` and ``W = [w t]×``: ``R = I + (sin θ/θ) W + ((1 - cos θ)/θ²) W²``
    (Rodrigues) and ``p = (I + ((1 - cos θ)/θ²) W + ((θ - sin θ)/θ³) W²) v t``; Taylor
    coefficients below ``_SMALL_ANGLE``.

    Args:
        twist: ``[v, w]``, shape (6,), object frame (m/s, rad/s): the velocity of the point
            at the object origin and the angular velocity.
        t: Duration (s).

    Returns:
        Homogeneous transform, shape (4, 4): the new object frame in the old one.
    """
    v = np.asarray(twist[:3], dtype=np.float64) * t
    w = np.asarray(twist[3:], dtype=np.float64) * t
    theta = norm3(w)
    W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    W2 = W @ W
    if theta < _SMALL_ANGLE:
        a, b, c = 1.0 - theta**2 / 6.0, 0.5 - theta**2 / 24.0, 1.0 / 6.0 - theta**2 / 120.0
    else:
        a = np.sin(theta) / theta
        b = (1.0 - np.cos(theta)) / theta**2
        c = (theta - np.sin(theta)) / theta**3
    out = np.eye(4)
    out[:3, :3] += a * W + b * W2
    out[:3, 3] = (np.eye(3) + b * W + c * W2) @ v
    return out


@dataclass(frozen=True, eq=False)
class ShootingPlan:
    """One single-shooting roll-out of a primitive.

    Attributes:
        twist: The held body twist, shape (6,), object frame (m/s, rad/s).
        times: Knot times, shape (n_knots + 1,), s, starting at 0.
        poses: World-from-object transforms at the knots, shape (n_knots + 1, 4, 4).
        finger_points: World positions of the hand contact points at the knots,
            shape (n_knots + 1, n_hand, 3) (m): the sticking fingertips' waypoints.
        n_feasible: Number of leading knots at which the mode holds (the start counts).
        cut: Whether a knot failed. With refinement the failing knot is replaced by the
            cut point (the latest time found at which the mode still holds), which then
            counts as feasible.
    """

    twist: Twist
    times: FloatArray
    poses: FloatArray
    finger_points: FloatArray
    n_feasible: int
    cut: bool

    @property
    def feasible(self) -> bool:
        """Whether the mode held at every knot of the full horizon."""
        return not self.cut and self.n_feasible == self.times.shape[0]

    def truncated(self) -> ShootingPlan:
        """The plan up to its last feasible knot (at least the start)."""
        n = max(self.n_feasible, 1)
        return ShootingPlan(
            self.twist, self.times[:n], self.poses[:n], self.finger_points[:n], n, self.cut
        )


def single_shoot(
    pose: FloatArray,
    twist: Twist,
    horizon: float,
    n_knots: int,
    hand_points: FloatArray,
    feasible_at: Callable[[FloatArray], bool] | None = None,
    refine: int = 0,
) -> ShootingPlan:
    """Integrate a held twist and check the mode at every knot.

    Args:
        pose: World-from-object transform at the start, shape (4, 4).
        twist: Body twist, shape (6,), object frame (m/s, rad/s).
        horizon: Duration (s), > 0.
        n_knots: Number of intervals, >= 1.
        hand_points: Hand contact points, shape (n_hand, 3), object frame (m).
        feasible_at: Called at each knot after the start, in order, with the object's
            motion since the start, shape (4, 4) (the knot's object frame in the start
            object frame, ``exp(t ξ)``); returns whether the mode holds there (e.g. a
            :class:`~amp_gym.control.consistency.ModeAlongPlan`). The start is the state
            the caller judged. None skips the check.
        refine: Bisection steps in the interval before the first failing knot: that knot
            is replaced by the latest time found at which ``feasible_at`` holds (the plan
            then ends where the mode stops holding, within ``interval / 2**refine``,
            rather than at the knot before). 0: cut at the knot.

    Returns:
        The :class:`ShootingPlan`.

    Raises:
        DegenerateGeometryError: Bad shapes, a non-positive horizon or NaN input.
    """
    pose = np.asarray(pose, dtype=np.float64)
    twist = np.asarray(twist, dtype=np.float64)
    hand_points = np.asarray(hand_points, dtype=np.float64).reshape(-1, 3)
    if pose.shape != (4, 4) or twist.shape != (6,):
        raise DegenerateGeometryError(
            f"pose, twist: expected shapes (4, 4) and (6,), got {pose.shape}, {twist.shape}"
        )
    if not (horizon > 0 and n_knots >= 1 and refine >= 0):
        raise DegenerateGeometryError(
            f"horizon, n_knots, refine: expected > 0, >= 1 and >= 0, got {horizon}, "
            f"{n_knots}, {refine}"
        )
    if not (
        np.all(np.isfinite(pose))
        and np.all(np.isfinite(twist))
        and np.all(np.isfinite(hand_points))
    ):
        raise DegenerateGeometryError("pose, twist, hand_points: contain NaN or inf")
    times = np.linspace(0.0, horizon, n_knots + 1)
    step = se3_exp(twist, horizon / n_knots)
    motions = np.empty((n_knots + 1, 4, 4))
    motions[0] = np.eye(4)
    for i in range(n_knots):
        motions[i + 1] = motions[i] @ step
    poses = pose @ motions
    n_feasible, cut = n_knots + 1, False
    if feasible_at is not None:
        for i in range(1, n_knots + 1):
            if feasible_at(motions[i]):
                continue
            n_feasible, cut = i, True
            lo, hi = float(times[i - 1]), float(times[i])
            for _ in range(refine):
                mid = 0.5 * (lo + hi)
                if feasible_at(se3_exp(twist, mid)):
                    lo = mid
                else:
                    hi = mid
            if lo > times[i - 1]:
                times[i], motions[i] = lo, se3_exp(twist, lo)
                poses[i] = pose @ motions[i]
                n_feasible = i + 1
            break
    homogeneous = np.hstack([hand_points, np.ones((hand_points.shape[0], 1))])
    fingers = np.einsum("kij,nj->kni", poses, homogeneous)[..., :3]
    return ShootingPlan(twist, times, poses, fingers, n_feasible, cut)
