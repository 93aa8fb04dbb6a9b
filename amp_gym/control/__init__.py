"""Execution inside a contact mode: the closest twist (QP) and single shooting."""

from __future__ import annotations

from amp_gym.control.consistency import (
    ContactTrack,
    ModeAlongPlan,
    inside_polygon,
    twist_in_frame,
)
from amp_gym.control.shooting import ShootingPlan, se3_exp, single_shoot
from amp_gym.control.twist import closest_twist_in_mode, mode_cone

__all__ = [
    "closest_twist_in_mode",
    "mode_cone",
    "ContactTrack",
    "ModeAlongPlan",
    "inside_polygon",
    "twist_in_frame",
    "ShootingPlan",
    "se3_exp",
    "single_shoot",
]
