"""Names for the fields of PyBullet's tuple results (the one home of their indices).

PyBullet answers ``getContactPoints`` with rows of 14 values and ``getDynamicsInfo``
with 12, read by position. The contact-point indices are plain ints (the rows are read
on every scene, per manifold point); the rarely read dynamics info comes as a
:class:`DynamicsInfo` named tuple.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from amp_gym.quiet import c_output_silenced

with c_output_silenced(1, 2):  # PyBullet prints its build time on C's stderr
    import pybullet as p

__all__ = [
    "CONTACT_POSITION_ON_A",
    "CONTACT_NORMAL_ON_B",
    "CONTACT_DISTANCE",
    "CONTACT_NORMAL_FORCE",
    "CONTACT_FRICTION_1",
    "CONTACT_FRICTION_DIR_1",
    "CONTACT_FRICTION_2",
    "CONTACT_FRICTION_DIR_2",
    "DynamicsInfo",
    "dynamics_info",
]

# One row of getContactPoints(bodyA, bodyB): (contactFlag, bodyUniqueIdA, bodyUniqueIdB,
# linkIndexA, linkIndexB, positionOnA, positionOnB, contactNormalOnB, contactDistance,
# normalForce, lateralFriction1, lateralFrictionDir1, lateralFriction2, lateralFrictionDir2).
#: ``positionOnA``: the contact point on body A, world frame (m), a 3-tuple.
CONTACT_POSITION_ON_A = 5
#: ``contactNormalOnB``: unit normal on B pointing from B towards A, world frame, a 3-tuple.
CONTACT_NORMAL_ON_B = 7
#: ``contactDistance``: signed distance (m), negative when penetrating.
CONTACT_DISTANCE = 8
#: ``normalForce``: normal force (N) applied during the last step.
CONTACT_NORMAL_FORCE = 9
#: ``lateralFriction1``: friction force (N) along ``lateralFrictionDir1``.
CONTACT_FRICTION_1 = 10
#: ``lateralFrictionDir1``: first friction direction, world frame, a 3-tuple.
CONTACT_FRICTION_DIR_1 = 11
#: ``lateralFriction2``: friction force (N) along ``lateralFrictionDir2``.
CONTACT_FRICTION_2 = 12
#: ``lateralFrictionDir2``: second friction direction, world frame, a 3-tuple.
CONTACT_FRICTION_DIR_2 = 13


class DynamicsInfo(NamedTuple):
    """``getDynamicsInfo(body, link)`` by name (PyBullet's order)."""

    mass: float  # kg
    lateral_friction: float
    local_inertia_diagonal: tuple[float, float, float]  # kg m^2, inertial frame
    local_inertial_position: tuple[float, float, float]  # m, in the link frame
    local_inertial_orientation: tuple[float, float, float, float]  # xyzw, in the link frame
    restitution: float
    rolling_friction: float
    spinning_friction: float
    contact_damping: float
    contact_stiffness: float
    body_type: int
    collision_margin: float


def dynamics_info(body: int, client: int, link: int = -1) -> DynamicsInfo:
    """PyBullet's dynamics info of a body's link (default: the base) on a client."""
    info: Any = p.getDynamicsInfo(body, link, physicsClientId=client)
    return DynamicsInfo(*info)
