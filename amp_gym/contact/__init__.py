"""Contact frames, velocity-constraint rows ``N`` and ``T``, and friction generators.

Conventions (DESIGN.md): normals point into the object, ``N v >= 0`` is non-penetration,
``t_y = n × t_x``, ``u_j = cos(jπ/k) t_x + sin(jπ/k) t_y``, generators on sector bisectors.
"""

from __future__ import annotations

from amp_gym.contact.frames import dividing_directions, generator_directions
from amp_gym.contact.generators import (
    active_generators,
    friction_generators,
    generator_sign_table,
    hand_generator_count,
    stacked_friction_generators,
    stacked_hand_generators,
)
from amp_gym.contact.rows import (
    ContactRows,
    jacobian_rows,
    normal_rows,
    scene_rows,
    tangent_rows,
    wrench_rows,
)

__all__ = [
    # frames
    "dividing_directions",
    "generator_directions",
    # rows
    "ContactRows",
    "normal_rows",
    "tangent_rows",
    "wrench_rows",
    "jacobian_rows",
    "scene_rows",
    # generators
    "friction_generators",
    "stacked_friction_generators",
    "hand_generator_count",
    "stacked_hand_generators",
    "active_generators",
    "generator_sign_table",
]
