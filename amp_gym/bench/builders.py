"""Builders of benchmark scenes, one per family of shapes, and the scaling-study generator.

Each builder makes one single-object scene of AMP §8 from a shape and the surfaces it rests
against, with one or two fingertips where a manipulation would start, in the object frame
(origin at the centre of mass, m, kg, normals into the object, DESIGN.md);
:func:`scaling_scene` generates scenes of any size; which scenes make the benchmark is
:mod:`amp_gym.bench.suite` (docs/tooling.md#bench-builders).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from amp_gym.bench.geometry import (
    FacePoint,
    assemble_scene,
    axis_vector,
    box_face,
    box_finger,
    contact,
    finger,
    lift,
    on_circle,
    parse_face,
    ring,
    rounded,
    slope_gravity,
    tilted_gravity,
    unit_angle,
)
from amp_gym.errors import InvalidOption
from amp_gym.scene import STANDARD_GRAVITY, Scene

__all__ = [
    "SCALING_KINDS",
    "box_against_planes",
    "box_tilted_on_edge",
    "cylinder_on_table",
    "cylinder_on_side",
    "sphere_in_bowl",
    "bowl_in_bowl",
    "peg_in_hole",
    "peg_jammed",
    "parallelogram_against_wall",
    "scaling_scene",
    "CUBE",
    "CUBE_MASS",
    "CORNER_FACES",
    "BOOK_FLAT",
    "BOOK_UPRIGHT",
    "BOOK_MASS",
    "BOOK_MU",
]

# Realistic objects (m, kg): a wooden cube, a hardcover book, a mug-sized cup, a ball,
# a steel peg, a bowl.
#: Extents (m) of the wooden cube, the default box.
CUBE = (0.1, 0.1, 0.1)
#: Mass (kg) of the wooden cube.
CUBE_MASS = 0.5
#: The faces of a box in a trihedral corner: on the table, against a back wall at -x and a
#: side wall at -y (DESIGN.md's three-wall corner with the faces' corners: 136 cs-modes).
CORNER_FACES = ("-z", "-x", "-y")
#: Extents (m) of a hardcover book lying on its cover: length x width x thickness.
BOOK_FLAT = (0.2, 0.15, 0.03)
#: Extents (m) of the same book standing on a shelf: thickness x width x height.
BOOK_UPRIGHT = (0.03, 0.15, 0.2)
#: Mass (kg) of the book.
BOOK_MASS = 0.5
#: Friction coefficient of the book against what it touches (paper on wood).
BOOK_MU = 0.4
_CUP_MASS = 0.3
_SPHERE_RADIUS = 0.03
_PEG_RADIUS = 0.01
_PEG_LENGTH = 0.08
_PEG_HEIGHTS = (-0.04, 0.0)  # bottom rim and hole mouth: the peg is inserted half-way


def box_against_planes(
    size: Sequence[float],
    faces: Sequence[str],
    *,
    name: str = "box",
    n_grid: int = 2,
    mass: float = CUBE_MASS,
    mu: float = 0.5,
    hands: Sequence[FacePoint] = (("+z", 0.0, 0.0),),
    slope_deg: float = 0.0,
) -> Scene:
    """A box (or, with two extents, a rectangle) lying flush against planes.

    Each listed face of the box touches a plane (table, wall, shelf, neighbouring book)
    along its whole area, sampled on an ``n_grid`` per axis grid that includes the face's
    corners; two flush faces share the contacts on their common edge (same point, each
    face's normal), as a box in a corner does.

    Args:
        size: Box extents, shape (dim,), object frame (m); 3 values for a box, 2 for a
            planar rectangle (then the scene has dim = 2).
        faces: The flush faces, e.g. ``("-z", "-x")`` for a box on a table against a wall;
            each is a sign and an axis letter. Contacts follow this order.
        name: Scene name.
        n_grid: Contacts per face axis (2: the face's corners).
        mass: Object mass (kg).
        mu: Friction coefficient of the environment contacts.
        hands: Fingertips, see :data:`~amp_gym.bench.geometry.FacePoint`; each presses into its face.
        slope_deg: Incline of the supporting surface (degrees, 3D only): the object frame
            is the slope's, rising along +x, so gravity is ``[-g sin, 0, -g cos]``.

    Returns:
        The validated scene, ``n_contacts = len(faces) * n_grid ** (dim - 1)``.

    Raises:
        InvalidOption: A face or hand names an axis the box does not have, or
            ``n_grid < 2``.
    """
    half = [rounded(s / 2.0) for s in size]
    if n_grid < 2:
        raise InvalidOption(f"n_grid: expected >= 2 (the face's corners), got {n_grid}")
    contacts = [c for face in faces for c in box_face(half, face, n_grid, mu)]
    fingers = [box_finger(half, hand) for hand in hands]
    return assemble_scene(name, contacts, fingers, mass, slope_gravity(slope_deg, len(half)))


def box_tilted_on_edge(
    size: Sequence[float] = CUBE,
    tilt_deg: float = 30.0,
    *,
    name: str = "box_tilted_on_edge",
    mass: float = CUBE_MASS,
    mu: float = 0.5,
) -> Scene:
    """A box pivoted onto its bottom +x edge, held there by a finger (a pivoting start).

    The box is rotated by ``tilt_deg`` about the world y axis, so the table normal in the
    object frame is ``[-sin, 0, cos]`` and the two contacts are the ends of the edge
    ``x = +sx/2, z = -sz/2``. The fingertip pushes the raised -x face, half-way up, along
    +x, which balances gravity's tipping moment about the edge.

    Args:
        size: Box extents (x, y, z), object frame (m).
        tilt_deg: Rotation of the box about the world y axis (degrees, 0 < tilt < 90).
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient of the table.

    Returns:
        The validated scene with 2 contacts and 1 hand contact.
    """
    hx, hy, hz = (rounded(s / 2.0) for s in size)
    c, s = unit_angle(tilt_deg)
    normal = (-s, 0.0, c)  # the world's up in the tilted object frame
    contacts = [contact((hx, y, -hz), normal, mu=mu) for y in (-hy, hy)]
    fingers = [box_finger([hx, hy, hz], ("-x", 0.0, 0.5))]
    return assemble_scene(name, contacts, fingers, mass, tilted_gravity(tilt_deg))


def cylinder_on_table(
    radius: float = 0.04,
    n_rim: int = 6,
    *,
    height: float = 0.1,
    com_height: float = 0.04,
    name: str = "cylinder_on_table",
    mass: float = _CUP_MASS,
    mu: float = 0.5,
    against_wall: bool = False,
    finger_azimuths_deg: Sequence[float] = (0.0, 180.0),
    slope_deg: float = 0.0,
) -> Scene:
    """A cup (an upright cylinder) standing on a table, resting on points of its base rim.

    The rim contacts are evenly spaced (the first at azimuth 0, on +x) on the base circle,
    all coplanar with normal ``+z``; they share one tangent frame (DESIGN.md's default),
    as contacts on one flat surface do. With ``against_wall`` the cup also touches a wall at
    ``x = -radius`` along a vertical line, sampled at the bottom and the top of its side.

    Args:
        radius: Cup radius (m).
        n_rim: Number of rim contacts (>= 1).
        height: Cup height (m).
        com_height: Height of the centre of mass above the base (m); the base is at
            ``z = -com_height``.
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient of the table (and wall).
        against_wall: Add the two wall contacts (normal ``+x``).
        finger_azimuths_deg: Fingertips on the cup's side at mid height, pressing radially
            inward, one per azimuth (degrees from +x); the default is a pinch along x.
        slope_deg: Incline of the table (degrees), rising along +x.

    Returns:
        The validated scene with ``n_rim`` (+2 against a wall) contacts.
    """
    base_z = rounded(-com_height)
    contacts = ring(radius, base_z, n_rim, (0.0, 1.0), mu=mu)
    if against_wall:
        wall_point, wall_normal, _ = on_circle(radius, (-1.0, 0.0), (1.0, 0.0))
        for z in (base_z, base_z + height):
            contacts.append(contact(lift(wall_point, z), wall_normal, mu=mu))
    mid_z = base_z + height / 2.0
    fingers = []
    for azimuth in finger_azimuths_deg:
        point, normal, _ = on_circle(radius, unit_angle(azimuth), (1.0, 0.0))
        fingers.append(finger(lift(point, mid_z), normal))
    return assemble_scene(name, contacts, fingers, mass, slope_gravity(slope_deg, 3))


def cylinder_on_side(
    radius: float = 0.03,
    length: float = 0.12,
    n_line: int = 2,
    *,
    name: str = "cylinder_on_side",
    mass: float = 0.35,
    mu: float = 0.5,
) -> Scene:
    """A can lying on its side (axis along x): a line contact sampled at ``n_line`` points.

    Args:
        radius: Cylinder radius (m).
        length: Cylinder length along x (m).
        n_line: Contacts along the bottom line ``y = 0, z = -radius``, ends included.
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient of the table.

    Returns:
        The validated scene; one fingertip presses the top line at its middle (to roll it).
    """
    xs = np.linspace(-length / 2.0, length / 2.0, n_line)
    contacts = [contact((x, 0.0, -radius), (0.0, 0.0, 1.0), mu=mu) for x in xs]
    fingers = [finger((0.0, 0.0, radius), (0.0, 0.0, -1.0))]
    return assemble_scene(name, contacts, fingers, mass, tilted_gravity(0.0))


def sphere_in_bowl(
    radius: float = _SPHERE_RADIUS,
    n: int = 3,
    *,
    contact_polar_deg: float = 60.0,
    name: str = "sphere_in_bowl",
    mass: float = 0.2,
    mu: float = 0.4,
) -> Scene:
    """A ball resting in a bowl (or a funnel), touching it on a ring of ``n`` points.

    The contacts lie on the sphere at ``contact_polar_deg`` from its lowest point; every
    normal points at the centre (the centre of mass), so all moments ``p × n`` vanish and
    the ball can spin freely. ``n = 1`` with ``contact_polar_deg = 0`` is a ball on a table.

    Args:
        radius: Sphere radius (m).
        n: Number of contacts on the ring.
        contact_polar_deg: Angle of the ring from the sphere's lowest point (degrees).
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient of the bowl.

    Returns:
        The validated scene; one fingertip presses the top of the ball.
    """
    c, s = unit_angle(contact_polar_deg)
    contacts = ring(rounded(radius * s), rounded(-radius * c), n, (s, c), mu=mu)
    fingers = [finger((0.0, 0.0, radius), (0.0, 0.0, -1.0))]
    return assemble_scene(name, contacts, fingers, mass, tilted_gravity(0.0))


def bowl_in_bowl(
    n_wall: int = 4,
    n_lower: int = 0,
    *,
    foot: bool = False,
    radius: float = 0.08,
    name: str = "bowl_in_bowl",
    mass: float = 0.4,
    mu: float = 0.5,
) -> Scene:
    """A bowl nested in a like-shaped bowl: contacts on a wall ring and a lower ring.

    The inner bowl's outside is a sphere of ``radius`` whose centre is ``radius / 2`` above
    the centre of mass (a hemispherical shell). The outer bowl's inside is the same sphere,
    so every normal points at the sphere's centre (concurrent, but not at the centre of
    mass): the bowls can turn in each other while all contacts slide. The wall ring is at
    53.13° from the bottom (direction ``(0.8, 0.6)``), the lower ring at 36.87° (direction
    ``(0.6, 0.8)``); with ``foot`` the inner bowl is cut flat there and the lower ring is
    its foot rim standing on the outer bowl's flat bottom (normals ``+z``). With
    ``radius = 0.08`` the numbers are exact: wall ring radius 0.064 at z = -0.008, lower
    ring radius 0.048 at z = -0.024.

    Args:
        n_wall: Contacts on the wall ring (>= 1).
        n_lower: Contacts on the lower ring (0: none).
        foot: The lower ring is a flat foot (normals ``+z``) instead of the sphere.
        radius: Radius of the inner bowl's outer sphere (m).
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient between the bowls.

    Returns:
        The validated scene with ``n_wall + n_lower`` contacts; one fingertip presses the
        inner bowl's rim down at +x.
    """
    centre_z = radius / 2.0
    contacts = []
    for n, (s, c), axial in ((n_wall, (0.8, 0.6), False), (n_lower, (0.6, 0.8), foot)):
        normal_dir = (0.0, 1.0) if axial else (s, c)  # (s, c): sin, cos from the bottom
        contacts += ring(radius * s, centre_z - radius * c, n, normal_dir, mu=mu)
    fingers = [finger((radius, 0.0, centre_z), (0.0, 0.0, -1.0))]
    return assemble_scene(name, contacts, fingers, mass, tilted_gravity(0.0))


def peg_in_hole(
    n_per_ring: int = 4,
    heights: Sequence[float] = _PEG_HEIGHTS,
    *,
    radius: float = _PEG_RADIUS,
    length: float = _PEG_LENGTH,
    bottomed: bool = False,
    name: str = "peg_in_hole",
    mass: float = 0.2,
    mu: float = 0.3,
) -> Scene:
    """A round peg (axis z) inserted in a snug round hole: rings of wall contacts.

    Each ring has ``n_per_ring`` contacts on the peg's side with radial normals pointing at
    the axis (opposite contacts have exactly opposite normal rows when ``n_per_ring`` is
    even); tangents are azimuthal, so the dividing planes separate twisting from
    insertion. With ``bottomed`` the peg also rests on the hole's bottom, touching it at
    ``n_per_ring`` points of its bottom rim (normals ``+z``).

    Args:
        n_per_ring: Contacts per ring (>= 1).
        heights: Heights of the rings, object frame (m); the default samples the peg's
            bottom rim and the hole's mouth (the peg is inserted half-way).
        radius: Peg radius (m).
        length: Peg length (m); the peg spans ``z`` in ``[-length/2, length/2]``.
        bottomed: Add the bottom-rim contacts.
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient between peg and hole.

    Returns:
        The validated scene with ``n_per_ring * (len(heights) + bottomed)`` contacts; two
        fingertips squeeze the protruding end of the peg along y.
    """
    contacts = [c for z in heights for c in ring(radius, z, n_per_ring, (1.0, 0.0), mu=mu)]
    if bottomed:
        contacts += ring(radius, -length / 2.0, n_per_ring, (0.0, 1.0), mu=mu)
    grip_z = length / 2.0 - radius
    fingers = []
    for azimuth in (90.0, 270.0):
        point, normal, _ = on_circle(radius, unit_angle(azimuth), (1.0, 0.0))
        fingers.append(finger(lift(point, grip_z), normal))
    return assemble_scene(name, contacts, fingers, mass, tilted_gravity(0.0))


def peg_jammed(
    tilt_deg: float = 10.0,
    *,
    radius: float = _PEG_RADIUS,
    length: float = _PEG_LENGTH,
    edge_height: float = 0.0,
    name: str = "peg_jammed",
    mass: float = 0.2,
    mu: float = 0.3,
) -> Scene:
    """A tilted peg jammed in a hole: the classic two-point contact of peg insertion.

    The peg (object frame: axis z) is rotated by ``tilt_deg`` about the world y axis, its
    top leaning towards world +x. Its bottom rim touches the hole's -x wall at
    ``(-radius, 0, -length/2)`` (normal: world +x in the object frame,
    ``[cos, 0, sin]``), and the hole's top +x edge touches the peg's side at
    ``(radius, 0, edge_height)`` (normal: the peg's surface normal ``-x``, tangent the
    peg's axis).

    Args:
        tilt_deg: Tilt of the peg from the hole's axis (degrees).
        radius: Peg radius (m).
        length: Peg length (m).
        edge_height: Height of the edge contact on the peg, object frame (m).
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient between peg and hole.

    Returns:
        The validated scene; one fingertip pushes the peg's top face along its axis.
    """
    c, s = unit_angle(tilt_deg)
    contacts = [
        contact((-radius, 0.0, -length / 2.0), (c, 0.0, s), mu=mu),
        contact((radius, 0.0, edge_height), (-1.0, 0.0, 0.0), tangent=(0.0, 0.0, 1.0), mu=mu),
    ]
    fingers = [finger((0.0, 0.0, length / 2.0), (0.0, 0.0, -1.0))]
    return assemble_scene(name, contacts, fingers, mass, tilted_gravity(tilt_deg))


def parallelogram_against_wall(
    half_width: float = 0.05,
    half_height: float = 0.03,
    shear: float = 0.02,
    *,
    name: str = "parallelogram_against_wall",
    mass: float = 0.4,
    mu: float = 0.5,
) -> Scene:
    """AMP Fig. 1: a planar parallelogram on the ground, leaning against a wall on its left.

    The vertices are ``(±half_width + shear, -half_height)`` at the bottom and
    ``(±half_width - shear, half_height)`` at the top, so the centroid is the origin. The
    ground touches both bottom vertices (normal ``+y``) and a wall at
    ``x = -half_width - shear`` touches the top-left vertex (normal ``+x``).

    Args:
        half_width: Half the length of the horizontal edges (m).
        half_height: Half the height (m).
        shear: Horizontal shift of the bottom edge to the right, and of the top edge to
            the left (m), ``0 < shear < half_width``.
        name: Scene name.
        mass: Object mass (kg).
        mu: Friction coefficient of ground and wall.

    Returns:
        The validated planar scene (dim = 2, 3 contacts); one fingertip presses the top
        edge at its middle.
    """
    w, h = half_width, half_height
    contacts = [
        contact((-w + shear, -h), (0.0, 1.0), mu=mu),
        contact((w + shear, -h), (0.0, 1.0), mu=mu),
        contact((-w - shear, h), (1.0, 0.0), mu=mu),
    ]
    fingers = [finger((0.0, h), (0.0, -1.0))]
    return assemble_scene(name, contacts, fingers, mass, [0.0, -STANDARD_GRAVITY])


# --------------------------------------------------------------------------- scaling study

#: Kinds of generated scenes for the scaling study (see :func:`scaling_scene`).
SCALING_KINDS = ("ellipsoid", "corner")

_ELLIPSOID_AXES = (0.06, 0.05, 0.04)  # m, semi-axes of the generic convex object


def scaling_scene(n_contacts: int, rng: np.random.Generator, kind: str = "ellipsoid") -> Scene:
    """A generated 3D scene with ``n_contacts`` contacts, for runtime-versus-size curves.

    ``"ellipsoid"``: contacts at random points of the lower half of an ellipsoid with
    semi-axes 0.06 x 0.05 x 0.04 m, normals the inward surface normals: generic position
    (no two rows parallel), the worst case for the enumerators. ``"corner"``: a 0.1 m cube
    in a three-wall corner with contacts at random points of its -z, -x and -y faces
    (chosen in turn), the structured, degenerate case of real scenes. In both the object
    can always move away (lift, or leave the corner), so the all-separating cs-mode exists
    and the contacts never immobilize it. One fingertip presses the top.

    Args:
        n_contacts: Number of environment contacts (>= 1).
        rng: Source of all randomness (the same state gives the same scene).
        kind: One of :data:`SCALING_KINDS`.

    Returns:
        The validated scene, named ``scaling_<kind>_<n_contacts>``.

    Raises:
        InvalidOption: Unknown ``kind`` or ``n_contacts < 1``.
    """
    if n_contacts < 1:
        raise InvalidOption(f"n_contacts: expected >= 1, got {n_contacts}")
    name = f"scaling_{kind}_{n_contacts}"
    if kind == "ellipsoid":
        axes = np.array(_ELLIPSOID_AXES)
        # uniform directions on the lower hemisphere, mapped onto the ellipsoid
        u = rng.normal(size=(n_contacts, 3))
        u[:, 2] = -np.abs(u[:, 2])
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        points = u * axes
        normals = -points / axes**2  # inward: minus the gradient of sum((x / a)^2)
        contacts = [contact(p, n, mu=0.5) for p, n in zip(points, normals, strict=True)]
        fingers = [finger((0.0, 0.0, axes[2]), (0.0, 0.0, -1.0))]
        return assemble_scene(name, contacts, fingers, CUBE_MASS, tilted_gravity(0.0))
    if kind == "corner":
        half = [rounded(s / 2.0) for s in CUBE]
        contacts = []
        for i in range(n_contacts):
            sign, axis = parse_face(CORNER_FACES[i % 3], 3)
            point = rng.uniform(-1.0, 1.0, size=3) * half
            point[axis] = sign * half[axis]
            contacts.append(contact(point, axis_vector(axis, -sign, 3), mu=0.5))
        fingers = [box_finger(half, ("+z", 0.0, 0.0))]
        return assemble_scene(name, contacts, fingers, CUBE_MASS, tilted_gravity(0.0))
    raise InvalidOption(f"kind: expected one of {', '.join(SCALING_KINDS)}, got {kind!r}")
