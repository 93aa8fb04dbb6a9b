"""Benchmark scenes of AMP §8, built from geometry, and generated scenes for a scaling study.

The paper benchmarks its enumerators and AMP on 32 single-object scenes, "open environments
like a cup on the table-top and constrained environments like a book sandwiched between two
other books" (§8), with hand contacts added for §8.2. This module builds such a suite from
shapes (boxes, books, cylinders, spheres, pegs, bowls) and the surfaces they rest against:
:data:`BENCHMARK_SCENES` names 32 scenes, :func:`write_benchmark_scenes` writes them to
``assets/scenes/`` (``python -m amp_gym.bench.scenes`` does it), and :func:`scaling_scene`
generates scenes of any size for runtime-versus-contacts curves.

Conventions (DESIGN.md): every scene is expressed in the *object* frame, with the origin at
the object's centre of mass (``com`` is zero), lengths in metres, masses in kg; normals point
from the environment (or the fingertip) into the object; gravity is the world's
``-9.81 m/s^2`` vertical expressed in the object frame; 3D scenes use ``k = 2``. Contacts lie
exactly on the object's surface: points are rounded to 1e-12 m and ring directions are
computed so that the ring's symmetries hold bit for bit, so degenerate structure (coplanar
contacts, parallel or opposite normals, contacts shared by two faces) is exact rather
than float noise.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeAlias

import numpy as np

from amp_gym.errors import InvalidOption, did_you_mean
from amp_gym.scene import STANDARD_GRAVITY, Scene, dump_scene, scene_from_dict, scene_to_dict

__all__ = [
    "BenchmarkScene",
    "BENCHMARK_SCENES",
    "SCALING_KINDS",
    "FacePoint",
    "benchmark_scene",
    "benchmark_readme",
    "write_benchmark_scenes",
    "scaling_scene",
    # builders
    "box_against_planes",
    "box_on_table",
    "box_in_corner",
    "box_tilted_on_edge",
    "cylinder_on_table",
    "cylinder_on_side",
    "sphere_on_table",
    "sphere_in_bowl",
    "bowl_in_bowl",
    "peg_in_hole",
    "peg_jammed",
    "parallelogram_against_wall",
]


#: A fingertip placed on a box face: ``(face, *fractions)``, e.g. ``("+z", 0.0, 0.5)``.
#: ``face`` is a sign and an axis letter; the fractions (one per other axis, in x, y, z
#: order, each in [-1, 1]) scale the face's half extents, so ``("+z", 0, 0)`` is the centre
#: of the top face and ``("-x", 0.0, 0.5)`` is on the -x face, half-way up.
FacePoint: TypeAlias = tuple[Any, ...]

_DECIMALS = 12  # coordinates are rounded to 1e-12 m so that e.g. 0.05 - 0.02 stays 0.03
_AXES = "xyz"
_FINGER_MU = 0.8  # rubber fingertip
_FINGER_MAX_FORCE = 30.0  # N, a firm fingertip press
_DEFAULT_SCENE_DIR = Path(__file__).resolve().parents[2] / "assets" / "scenes"

# Realistic objects (m, kg): a wooden cube, a hardcover book, a mug-sized cup, a ball,
# a steel peg, a bowl.
_CUBE = (0.1, 0.1, 0.1)
_CUBE_MASS = 0.5
_BOOK_FLAT = (0.2, 0.15, 0.03)  # lying on its cover: length x width x thickness
_BOOK_UPRIGHT = (0.03, 0.15, 0.2)  # standing on a shelf: thickness x width x height
_BOOK_MASS = 0.5
_BOOK_MU = 0.4  # paper on wood
_CUP_MASS = 0.3
_SPHERE_RADIUS = 0.03
_PEG_RADIUS = 0.01
_PEG_LENGTH = 0.08
_PEG_HEIGHTS = (-0.04, 0.0)  # bottom rim and hole mouth: the peg is inserted half-way

_ContactDict: TypeAlias = dict[str, Any]  # one entry of a scene file's contact list


# --------------------------------------------------------------------------- registry


@dataclass(frozen=True)
class BenchmarkScene:
    """One entry of the benchmark suite.

    Attributes:
        description: One line saying what the scene is (object, environment, hand).
        group: ``"open"`` (one supporting surface), ``"constrained"`` (several surfaces,
            holes, bowls) or ``"planar"`` (dim = 2).
        build: Builds the scene; the scene's name is the registry key.
    """

    description: str
    group: str
    build: Callable[[str], Scene]


def benchmark_scene(name: str) -> Scene:
    """Build one benchmark scene by name.

    Args:
        name: A key of :data:`BENCHMARK_SCENES`.

    Returns:
        The validated scene, named ``name``.

    Raises:
        InvalidOption: ``name`` is not a benchmark scene (the message suggests the closest).
    """
    if name not in BENCHMARK_SCENES:
        raise InvalidOption(
            f"benchmark scene {name!r} doesn't exist{did_you_mean(name, BENCHMARK_SCENES)}"
        )
    return BENCHMARK_SCENES[name].build(name)


def write_benchmark_scenes(directory: str | Path | None = None) -> list[Path]:
    """Write every benchmark scene as ``<name>.json``, and the ``README.md`` table.

    Args:
        directory: Destination folder (created if missing); default ``assets/scenes/`` of
            the source tree.

    Returns:
        The paths written, scene files in registry order, then the README.
    """
    directory = Path(directory) if directory is not None else _DEFAULT_SCENE_DIR
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in BENCHMARK_SCENES:
        path = directory / f"{name}.json"
        dump_scene(benchmark_scene(name), path)
        paths.append(path)
    readme = directory / "README.md"
    readme.write_text(benchmark_readme())
    paths.append(readme)
    return paths


def benchmark_readme() -> str:
    """Return the text of ``assets/scenes/README.md``: the table of benchmark scenes."""
    lines = [
        "# Benchmark scenes",
        "",
        f"{len(BENCHMARK_SCENES)} single-object scenes for the experiments of AMP §8.1–8.2",
        "(contact-mode enumeration and primitive generation), in the scene-file format of",
        "DESIGN.md. Each is expressed in the object frame (origin at the centre of mass,",
        "metres, kg), with gravity the world's -9.81 m/s² vertical in that frame, `k = 2`",
        "in 3D, and one or two fingertip contacts (`hand_contacts`, μ = 0.8) where a",
        "manipulation would start. `box_corner_3walls` is DESIGN.md's sanity case",
        "(n_cs = 136), as is `book_shelf_corner`, the paper's 136-mode outlier.",
        "",
        "The files are generated: do not edit them. Regenerate with",
        "",
        "```",
        "python -m amp_gym.bench.scenes            # writes assets/scenes/*.json and this file",
        "```",
        "",
        "(`amp_gym/bench/scenes.py` holds the geometry; `tests/bench/test_scenes.py` fails",
        "when a file differs from what the generator produces.)",
        "",
        "| name | group | dim | contacts | hands | description |",
        "|---|---|---|---|---|---|",
    ]
    for name, entry in BENCHMARK_SCENES.items():
        scene = entry.build(name)
        lines.append(
            f"| `{name}` | {entry.group} | {scene.dim} | {scene.n_contacts} "
            f"| {len(scene.hand_contacts)} | {entry.description} |"
        )
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- builders


def box_against_planes(
    size: Sequence[float],
    faces: Sequence[str],
    *,
    name: str = "box",
    n_grid: int = 2,
    mass: float = _CUBE_MASS,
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
        hands: Fingertips, see :data:`FacePoint`; each presses into its face.
        slope_deg: Incline of the supporting surface (degrees, 3D only): the object frame
            is the slope's, rising along +x, so gravity is ``[-g sin, 0, -g cos]``.

    Returns:
        The validated scene, ``n_contacts = len(faces) * n_grid ** (dim - 1)``.

    Raises:
        InvalidOption: A face or hand names an axis the box does not have, or
            ``n_grid < 2``.
    """
    half = [_num(s / 2.0) for s in size]
    if n_grid < 2:
        raise InvalidOption(f"n_grid: expected >= 2 (the face's corners), got {n_grid}")
    contacts = [c for face in faces for c in _box_face(half, face, n_grid, mu)]
    fingers = [_box_finger(half, hand) for hand in hands]
    return _scene(name, contacts, fingers, mass, _slope_gravity(slope_deg, len(half)))


def box_on_table(
    size: Sequence[float] = _CUBE,
    *,
    name: str = "box_on_table",
    n_grid: int = 2,
    mass: float = _CUBE_MASS,
    mu: float = 0.5,
    hands: Sequence[FacePoint] = (("+z", 0.0, 0.0),),
    slope_deg: float = 0.0,
) -> Scene:
    """A box resting on a table (or a slope) on its -z face; see :func:`box_against_planes`.

    Args:
        size: Box extents (x, y, z), object frame (m).
        name: Scene name.
        n_grid: Contacts per axis of the bottom face (2: its four corners).
        mass: Object mass (kg).
        mu: Friction coefficient of the table.
        hands: Fingertips (default: one pressing the centre of the top face).
        slope_deg: Incline of the table (degrees), rising along +x.

    Returns:
        The validated scene with ``n_grid ** 2`` coplanar contacts, normals ``+z``.
    """
    return box_against_planes(
        size, ("-z",), name=name, n_grid=n_grid, mass=mass, mu=mu, hands=hands, slope_deg=slope_deg
    )


def box_in_corner(
    size: Sequence[float] = _CUBE,
    n_walls: int = 3,
    *,
    name: str = "box_in_corner",
    n_grid: int = 2,
    mass: float = _CUBE_MASS,
    mu: float = 0.5,
    hands: Sequence[FacePoint] = (("+z", 0.0, 0.0),),
) -> Scene:
    """A box pushed into a corner formed by ``n_walls`` planes, the table counted.

    With ``n_walls = 3`` and ``n_grid = 2`` this is DESIGN.md's three-wall corner (12
    contacts, the corners of the -z, -x and -y faces; exactly 136 cs-modes).

    Args:
        size: Box extents (x, y, z), object frame (m).
        n_walls: 1 = table only, 2 = table and a back wall at -x (a dihedral corner),
            3 = table, back wall and a side wall at -y (a trihedral corner).
        name: Scene name.
        n_grid: Contacts per face axis (2: each flush face's corners).
        mass: Object mass (kg).
        mu: Friction coefficient of the table and walls.
        hands: Fingertips (default: one pressing the centre of the top face).

    Returns:
        The validated scene with ``n_walls * n_grid ** 2`` contacts.

    Raises:
        InvalidOption: ``n_walls`` is not 1, 2 or 3.
    """
    corner = ("-z", "-x", "-y")
    if n_walls not in (1, 2, 3):
        raise InvalidOption(f"n_walls: expected 1, 2 or 3 (table counted), got {n_walls}")
    return box_against_planes(
        size, corner[:n_walls], name=name, n_grid=n_grid, mass=mass, mu=mu, hands=hands
    )


def box_tilted_on_edge(
    size: Sequence[float] = _CUBE,
    tilt_deg: float = 30.0,
    *,
    name: str = "box_tilted_on_edge",
    mass: float = _CUBE_MASS,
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
    hx, hy, hz = (_num(s / 2.0) for s in size)
    c, s = _unit(tilt_deg)
    normal = (-s, 0.0, c)  # the world's up in the tilted object frame
    contacts = [_contact((hx, y, -hz), normal, mu=mu) for y in (-hy, hy)]
    fingers = [_box_finger([hx, hy, hz], ("-x", 0.0, 0.5))]
    return _scene(name, contacts, fingers, mass, _tilted_gravity(tilt_deg))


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
    base_z = _num(-com_height)
    contacts = _ring(radius, base_z, n_rim, (0.0, 1.0), mu=mu)
    if against_wall:
        wall_point, wall_normal, _ = _on_circle(radius, (-1.0, 0.0), (1.0, 0.0))
        for z in (base_z, base_z + height):
            contacts.append(_contact(_lift(wall_point, z), wall_normal, mu=mu))
    mid_z = base_z + height / 2.0
    fingers = []
    for azimuth in finger_azimuths_deg:
        point, normal, _ = _on_circle(radius, _unit(azimuth), (1.0, 0.0))
        fingers.append(_finger(_lift(point, mid_z), normal))
    return _scene(name, contacts, fingers, mass, _slope_gravity(slope_deg, 3))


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
    contacts = [_contact((x, 0.0, -radius), (0.0, 0.0, 1.0), mu=mu) for x in xs]
    fingers = [_finger((0.0, 0.0, radius), (0.0, 0.0, -1.0))]
    return _scene(name, contacts, fingers, mass, _tilted_gravity(0.0))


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
    c, s = _unit(contact_polar_deg)
    contacts = _ring(_num(radius * s), _num(-radius * c), n, (s, c), mu=mu)
    fingers = [_finger((0.0, 0.0, radius), (0.0, 0.0, -1.0))]
    return _scene(name, contacts, fingers, mass, _tilted_gravity(0.0))


def sphere_on_table(
    radius: float = _SPHERE_RADIUS, *, name: str = "sphere_on_table", mass: float = 0.2
) -> Scene:
    """A ball on a table: one contact under its centre (``sphere_in_bowl`` with n = 1)."""
    return sphere_in_bowl(radius, 1, contact_polar_deg=0.0, name=name, mass=mass)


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
        contacts += _ring(radius * s, centre_z - radius * c, n, normal_dir, mu=mu)
    fingers = [_finger((radius, 0.0, centre_z), (0.0, 0.0, -1.0))]
    return _scene(name, contacts, fingers, mass, _tilted_gravity(0.0))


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
    contacts = [c for z in heights for c in _ring(radius, z, n_per_ring, (1.0, 0.0), mu=mu)]
    if bottomed:
        contacts += _ring(radius, -length / 2.0, n_per_ring, (0.0, 1.0), mu=mu)
    grip_z = length / 2.0 - radius
    fingers = []
    for azimuth in (90.0, 270.0):
        point, normal, _ = _on_circle(radius, _unit(azimuth), (1.0, 0.0))
        fingers.append(_finger(_lift(point, grip_z), normal))
    return _scene(name, contacts, fingers, mass, _tilted_gravity(0.0))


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
    c, s = _unit(tilt_deg)
    contacts = [
        _contact((-radius, 0.0, -length / 2.0), (c, 0.0, s), mu=mu),
        _contact((radius, 0.0, edge_height), (-1.0, 0.0, 0.0), tangent=(0.0, 0.0, 1.0), mu=mu),
    ]
    fingers = [_finger((0.0, 0.0, length / 2.0), (0.0, 0.0, -1.0))]
    return _scene(name, contacts, fingers, mass, _tilted_gravity(tilt_deg))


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
        _contact((-w + shear, -h), (0.0, 1.0), mu=mu),
        _contact((w + shear, -h), (0.0, 1.0), mu=mu),
        _contact((-w - shear, h), (1.0, 0.0), mu=mu),
    ]
    fingers = [_finger((0.0, h), (0.0, -1.0))]
    return _scene(name, contacts, fingers, mass, [0.0, -STANDARD_GRAVITY])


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
        contacts = [_contact(p, n, mu=0.5) for p, n in zip(points, normals, strict=True)]
        fingers = [_finger((0.0, 0.0, axes[2]), (0.0, 0.0, -1.0))]
        return _scene(name, contacts, fingers, _CUBE_MASS, _tilted_gravity(0.0))
    if kind == "corner":
        half = [_num(s / 2.0) for s in _CUBE]
        corner = ("-z", "-x", "-y")
        contacts = []
        for i in range(n_contacts):
            sign, axis = _parse_face(corner[i % 3], 3)
            point = rng.uniform(-1.0, 1.0, size=3) * half
            point[axis] = sign * half[axis]
            contacts.append(_contact(point, _axis_vector(axis, -sign, 3), mu=0.5))
        fingers = [_box_finger(half, ("+z", 0.0, 0.0))]
        return _scene(name, contacts, fingers, _CUBE_MASS, _tilted_gravity(0.0))
    raise InvalidOption(f"kind: expected one of {', '.join(SCALING_KINDS)}, got {kind!r}")


# --------------------------------------------------------------------------- the 32 scenes


def _entry(description: str, group: str, build: Callable[[str], Scene]) -> BenchmarkScene:
    return BenchmarkScene(description=description, group=group, build=build)


def _book_against(
    size: tuple[float, float, float], faces: tuple[str, ...], hand: FacePoint
) -> Callable[[str], Scene]:
    """Builder of a book (its mass, paper-on-wood μ) flush against planes, one finger."""
    return lambda name: box_against_planes(
        size, faces, name=name, mass=_BOOK_MASS, mu=_BOOK_MU, hands=(hand,)
    )


#: The benchmark suite: scene name -> description, group and builder, in table order.
BENCHMARK_SCENES: dict[str, BenchmarkScene] = {
    # ---- open: one supporting surface
    "sphere_on_table": _entry(
        "6 cm ball on a table, one contact; finger presses the top",
        "open",
        lambda name: sphere_on_table(name=name),
    ),
    "cylinder_on_side": _entry(
        "can (r 3 cm, 12 cm long) lying on its side, line contact at its two ends; "
        "finger presses the top",
        "open",
        lambda name: cylinder_on_side(name=name),
    ),
    "box_tilted_on_edge": _entry(
        "0.1 m cube pivoted 30° onto a bottom edge (2 contacts); finger holds the raised face",
        "open",
        lambda name: box_tilted_on_edge(name=name),
    ),
    "box_on_table": _entry(
        "0.1 m cube on a table, 4 bottom corners; finger presses the top face",
        "open",
        lambda name: box_on_table(name=name),
    ),
    "box_on_slope_30deg": _entry(
        "0.1 m cube on a 30° slope (gravity [-4.905, 0, -8.496]), 4 corners; "
        "finger pushes it uphill",
        "open",
        lambda name: box_on_table(name=name, slope_deg=30.0, hands=(("-x", 0.0, 0.0),)),
    ),
    "book_flat": _entry(
        "0.2 x 0.15 x 0.03 m book lying flat, 4 cover corners; finger presses the cover "
        "near one end",
        "open",
        lambda name: box_on_table(
            _BOOK_FLAT, name=name, mass=_BOOK_MASS, mu=_BOOK_MU, hands=(("+z", 0.5, 0.0),)
        ),
    ),
    "book_flat_grid": _entry(
        "book lying flat, 4 x 4 grid of coplanar contacts on its cover; two fingers "
        "squeeze its short edges",
        "open",
        lambda name: box_on_table(
            _BOOK_FLAT,
            name=name,
            n_grid=4,
            mass=_BOOK_MASS,
            mu=_BOOK_MU,
            hands=(("-x", 0.0, 0.0), ("+x", 0.0, 0.0)),
        ),
    ),
    "cup_on_table_4": _entry(
        "cup (r 4 cm, 10 cm tall) on a table, 4 rim contacts; finger pushes its side",
        "open",
        lambda name: cylinder_on_table(n_rim=4, name=name, finger_azimuths_deg=(180.0,)),
    ),
    "cup_on_table_6": _entry(
        "cup on a table, 6 rim contacts; two fingers pinch its sides",
        "open",
        lambda name: cylinder_on_table(n_rim=6, name=name),
    ),
    "cup_on_table_8": _entry(
        "cup on a table, 8 rim contacts; two fingers pinch its sides",
        "open",
        lambda name: cylinder_on_table(n_rim=8, name=name),
    ),
    "cup_on_table_16": _entry(
        "cup on a table, 16 rim contacts; finger pushes its side",
        "open",
        lambda name: cylinder_on_table(n_rim=16, name=name, finger_azimuths_deg=(180.0,)),
    ),
    # ---- constrained: several surfaces, holes, bowls
    "cup_against_wall": _entry(
        "cup on a table touching a wall: 6 rim contacts + 2 on the wall line; "
        "finger pushes it into the wall",
        "constrained",
        lambda name: cylinder_on_table(
            n_rim=6, name=name, against_wall=True, finger_azimuths_deg=(0.0,)
        ),
    ),
    "box_corner_2walls": _entry(
        "0.1 m cube on a table against a wall (dihedral corner), 4 corners per face; "
        "finger presses the top",
        "constrained",
        lambda name: box_in_corner(n_walls=2, name=name),
    ),
    "box_corner_3walls": _entry(
        "0.1 m cube in a table + two walls corner, 4 corners per face (DESIGN.md: "
        "n_cs = 136); finger presses the top",
        "constrained",
        lambda name: box_in_corner(n_walls=3, name=name),
    ),
    "box_in_bin": _entry(
        "0.1 m cube in a tight bin: bottom and 4 walls, 4 corners each; finger presses the top",
        "constrained",
        lambda name: box_against_planes(_CUBE, ("-z", "-x", "+x", "-y", "+y"), name=name),
    ),
    "book_in_stack": _entry(
        "book lying flat between the books under and over it (4 corners each cover); "
        "finger pushes its spine",
        "constrained",
        _book_against(_BOOK_FLAT, ("-z", "+z"), ("-x", 0.0, 0.0)),
    ),
    "book_sandwiched": _entry(
        "upright book on a shelf sandwiched between two books: 4 corners on each cover "
        "+ 4 on the shelf; finger presses its top near the front",
        "constrained",
        _book_against(_BOOK_UPRIGHT, ("-x", "+x", "-z"), ("+z", 0.0, 0.8)),
    ),
    "book_shelf_corner": _entry(
        "upright book flush in a bookshelf corner: shelf, side wall and back wall, "
        "4 corners each (AMP's 136-mode case); finger pushes its free cover",
        "constrained",
        _book_against(_BOOK_UPRIGHT, ("-z", "-x", "-y"), ("+x", 0.5, 0.5)),
    ),
    "peg_in_hole_4": _entry(
        "steel peg (r 1 cm) half inserted in a snug hole, 2 contacts at each of 2 heights; "
        "two fingers squeeze its top",
        "constrained",
        lambda name: peg_in_hole(2, name=name),
    ),
    "peg_in_hole_8": _entry(
        "peg in a hole, 4 contacts at each of 2 heights; two fingers squeeze its top",
        "constrained",
        lambda name: peg_in_hole(4, name=name),
    ),
    "peg_in_hole_16": _entry(
        "peg in a hole, 8 contacts at each of 2 heights; two fingers squeeze its top",
        "constrained",
        lambda name: peg_in_hole(8, name=name),
    ),
    "peg_in_hole_bottomed": _entry(
        "peg at the bottom of a hole: 4 wall contacts at each of 2 heights + 4 on the "
        "bottom rim; two fingers squeeze its top",
        "constrained",
        lambda name: peg_in_hole(4, name=name, bottomed=True),
    ),
    "peg_jammed": _entry(
        "peg tilted 10° and jammed: bottom rim on one wall, hole edge on its side; "
        "finger pushes it along its axis",
        "constrained",
        lambda name: peg_jammed(name=name),
    ),
    "sphere_in_bowl_3": _entry(
        "6 cm ball in a bowl, 3 contacts 60° up its side, normals at its centre; "
        "finger presses the top",
        "constrained",
        lambda name: sphere_in_bowl(n=3, name=name),
    ),
    "sphere_in_bowl_6": _entry(
        "6 cm ball in a bowl, 6 contacts 60° up its side; finger presses the top",
        "constrained",
        lambda name: sphere_in_bowl(n=6, name=name),
    ),
    "bowl_in_bowl_4": _entry(
        "bowl (r 8 cm) nested in a like bowl, 4 contacts on its wall, normals at the "
        "common centre; finger presses its rim",
        "constrained",
        lambda name: bowl_in_bowl(4, name=name),
    ),
    "bowl_in_bowl_8": _entry(
        "nested bowls, 4 contacts on the wall + 4 lower down; finger presses the rim",
        "constrained",
        lambda name: bowl_in_bowl(4, 4, name=name),
    ),
    "bowl_in_bowl_16": _entry(
        "nested bowls, 8 contacts on the wall + 8 lower down; finger presses the rim",
        "constrained",
        lambda name: bowl_in_bowl(8, 8, name=name),
    ),
    "bowl_on_foot_in_bowl": _entry(
        "bowl nested in a flat-bottomed bowl: 3 wall contacts + 3 on its flat foot (normals "
        "+z); finger presses the rim",
        "constrained",
        lambda name: bowl_in_bowl(3, 3, foot=True, name=name),
    ),
    # ---- planar (dim = 2)
    "block_on_ground_2d": _entry(
        "planar 0.1 m square on the ground, 2 corners; finger pushes its left side",
        "planar",
        lambda name: box_against_planes((0.1, 0.1), ("-y",), name=name, hands=(("-x", 0.0),)),
    ),
    "block_corner_2d": _entry(
        "planar 0.1 m square in a ground-wall corner, 2 corners per side; finger presses the top",
        "planar",
        lambda name: box_against_planes((0.1, 0.1), ("-y", "-x"), name=name, hands=(("+y", 0.0),)),
    ),
    "parallelogram_wall_2d": _entry(
        "AMP Fig. 1: planar parallelogram on the ground leaning on a wall (3 contacts); "
        "finger presses the top",
        "planar",
        lambda name: parallelogram_against_wall(name=name),
    ),
}


# --------------------------------------------------------------------------- private helpers


def _num(x: float) -> float:
    """Round a length to ``_DECIMALS`` places (``+ 0.0`` turns ``-0.0`` into ``0.0``)."""
    return round(float(x), _DECIMALS) + 0.0


def _point(p: Sequence[float] | np.ndarray) -> list[float]:
    return [_num(x) for x in p]


def _direction(u: Sequence[float] | np.ndarray) -> list[float]:
    """A direction, kept at full precision (the loader normalizes it), without ``-0.0``."""
    return [float(x) + 0.0 for x in u]


def _contact(
    point: Sequence[float] | np.ndarray,
    normal: Sequence[float] | np.ndarray,
    *,
    mu: float,
    tangent: Sequence[float] | None = None,
) -> _ContactDict:
    """A scene-file contact; without ``tangent`` the loader derives DESIGN.md's default."""
    out: _ContactDict = {"point": _point(point), "normal": _direction(normal), "mu": mu}
    if tangent is not None:
        out["tangent"] = _direction(tangent)
    return out


def _finger(
    point: Sequence[float] | np.ndarray, normal: Sequence[float] | np.ndarray
) -> _ContactDict:
    """A fingertip contact; ``normal`` points from the fingertip into the object."""
    out = _contact(point, normal, mu=_FINGER_MU)
    out["max_normal_force"] = _FINGER_MAX_FORCE
    return out


def _scene(
    name: str,
    contacts: list[_ContactDict],
    hands: list[_ContactDict],
    mass: float,
    gravity: Sequence[float],
) -> Scene:
    """Assemble and validate a scene in the object frame (``com`` at the origin).

    The result is canonical: validated once, written out with its normalized normals and
    explicit tangents, cleared of ``-0.0`` (which the loader's cross products produce),
    and validated again, so its file reads ``0.0`` where a coordinate is zero.
    """
    dim = len(gravity)
    data: dict[str, Any] = {"name": name, "dim": dim}
    if dim == 3:
        data["k"] = 2
    data.update(
        contacts=contacts,
        hand_contacts=hands,
        mass=mass,
        com=[0.0] * dim,
        gravity=_direction(gravity),
    )
    return scene_from_dict(_no_negative_zero(scene_to_dict(scene_from_dict(data))))


def _no_negative_zero(value: Any) -> Any:
    if isinstance(value, float):
        return value + 0.0
    if isinstance(value, list):
        return [_no_negative_zero(v) for v in value]
    if isinstance(value, dict):
        return {key: _no_negative_zero(v) for key, v in value.items()}
    return value


def _unit(angle_deg: float) -> tuple[float, float]:
    """``(cos, sin)`` of an angle in degrees, exact under the symmetries of the square.

    The angle is reduced to ``[0°, 45°]`` and the result reflected and rotated back, so
    ``_unit(a + 90)`` is exactly ``_unit(a)`` turned by 90° (opposite ring contacts have
    exactly opposite normals); cos 90° is 0, sin 30° is 0.5 and cos 45° = sin 45°.
    """
    quadrant, rest = divmod(float(angle_deg) % 360.0, 90.0)
    if rest == 45.0:
        c = s = math.sqrt(0.5)
    elif rest < 45.0:
        c, s = math.cos(math.radians(rest)), math.sin(math.radians(rest))
    else:  # cos(rest) = sin(90° - rest): evaluate at the reflected angle, below 45°
        s, c = math.cos(math.radians(90.0 - rest)), math.sin(math.radians(90.0 - rest))
    c, s = _snap_half(c), _snap_half(s)
    for _ in range(int(quadrant)):
        c, s = -s + 0.0, c  # turn by 90° (+ 0.0: no -0.0)
    return c, s


def _snap_half(x: float) -> float:
    """``sin 30°`` is 0.49999999999999994 in floating point; make it 0.5."""
    return 0.5 if abs(x - 0.5) <= 4 * sys.float_info.epsilon else x


def _tilted_gravity(angle_deg: float) -> list[float]:
    """Gravity, shape (3,), in the frame of an object rotated by ``angle_deg`` about world y.

    The world's down ``[0, 0, -g]`` seen from a frame ``R = Ry(angle)`` is
    ``R^T [0, 0, -g] = [g sin, 0, -g cos]``.
    """
    c, s = _unit(angle_deg)
    return [STANDARD_GRAVITY * s, 0.0, -STANDARD_GRAVITY * c]


def _slope_gravity(slope_deg: float, dim: int) -> list[float]:
    """Gravity in the frame of an object on a slope rising along +x (downhill is -x)."""
    if dim == 2:
        if slope_deg:
            raise InvalidOption(f"slope_deg: planar scenes have no slope, got {slope_deg}")
        return [0.0, -STANDARD_GRAVITY]
    return _tilted_gravity(-slope_deg)


def _parse_face(face: str, dim: int) -> tuple[int, int]:
    """``"-z"`` -> ``(sign, axis)`` = ``(-1, 2)``."""
    axes = _AXES[:dim]
    if len(face) != 2 or face[0] not in "+-" or face[1] not in axes:
        raise InvalidOption(
            f'face: expected a sign and an axis letter of "{axes}", e.g. "-{axes[-1]}", '
            f"got {face!r}"
        )
    return (1 if face[0] == "+" else -1), axes.index(face[1])


def _axis_vector(axis: int, sign: int, dim: int) -> list[float]:
    v = [0.0] * dim
    v[axis] = float(sign)
    return v


def _box_face(half: Sequence[float], face: str, n_grid: int, mu: float) -> list[_ContactDict]:
    """Contacts on a grid over one face of a box, normals into the box.

    Args:
        half: Half extents, shape (dim,), object frame (m).
        face: Sign and axis letter of the face's outward normal, e.g. ``"-z"``.
        n_grid: Points per in-face axis, corners included.
        mu: Friction coefficient.

    Returns:
        ``n_grid ** (dim - 1)`` contacts, the in-face axes varying in x, y, z order (the
        last fastest), each with normal ``-sign * e_axis`` (the plane pushes inward).
    """
    dim = len(half)
    sign, axis = _parse_face(face, dim)
    others = [a for a in range(dim) if a != axis]
    ticks = [np.linspace(-half[a], half[a], n_grid) for a in others]
    normal = _axis_vector(axis, -sign, dim)
    contacts = []
    for values in np.stack(np.meshgrid(*ticks, indexing="ij"), axis=-1).reshape(-1, dim - 1):
        point = [0.0] * dim
        point[axis] = sign * half[axis]
        for a, x in zip(others, values, strict=True):
            point[a] = float(x)
        contacts.append(_contact(point, normal, mu=mu))
    return contacts


def _box_finger(half: Sequence[float], hand: FacePoint) -> _ContactDict:
    """A fingertip on a box face (see :data:`FacePoint`), pressing into the box."""
    face, *fractions = hand
    dim = len(half)
    sign, axis = _parse_face(face, dim)
    others = [a for a in range(dim) if a != axis]
    if len(fractions) != len(others) or any(abs(f) > 1.0 for f in fractions):
        raise InvalidOption(
            f"hands: expected {face!r} and {len(others)} fractions in [-1, 1], got {hand!r}"
        )
    point = [0.0] * dim
    point[axis] = sign * half[axis]
    for a, f in zip(others, fractions, strict=True):
        point[a] = f * half[a]
    return _finger(point, _axis_vector(axis, -sign, dim))


def _on_circle(
    radius: float, azimuth: tuple[float, float], normal_dir: tuple[float, float]
) -> tuple[list[float], list[float], list[float]]:
    """Point, normal and azimuthal tangent at one azimuth of a horizontal circle at z = 0.

    Args:
        radius: Circle radius (m).
        azimuth: ``(cos φ, sin φ)`` of the azimuth from +x.
        normal_dir: ``(inward, up)`` components of the normal: ``(1, 0)`` points at the
            axis, ``(0, 1)`` is ``+z``, ``(sin β, cos β)`` is tilted by β from ``+z``.

    Returns:
        Point ``(r cos φ, r sin φ, 0)``, normal ``(-in cos φ, -in sin φ, up)`` and tangent
        ``(-sin φ, cos φ, 0)``, each shape (3,).
    """
    c, s = azimuth
    inward, up = normal_dir
    return [radius * c, radius * s, 0.0], [-inward * c, -inward * s, up], [-s, c, 0.0]


def _lift(point: list[float], z: float) -> list[float]:
    return [point[0], point[1], z]


def _ring(
    radius: float, z: float, n: int, normal_dir: tuple[float, float], *, mu: float
) -> list[_ContactDict]:
    """``n`` evenly spaced contacts on a horizontal circle (the first at azimuth 0).

    Normals follow ``normal_dir`` (see :func:`_on_circle`). Contacts whose normal is the
    axis ``+z`` share DESIGN.md's default tangent, as contacts on one flat surface do;
    the others get the azimuthal tangent, so the ring's friction pyramids are symmetric.
    """
    contacts = []
    for i in range(n):
        point, normal, tangent = _on_circle(radius, _unit(360.0 * i / n), normal_dir)
        axial = normal_dir[0] == 0.0
        contacts.append(
            _contact(_lift(point, z), normal, mu=mu, tangent=None if axial else tangent)
        )
    return contacts


def _main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m amp_gym.bench.scenes",
        description="Write the benchmark scene files and their README table.",
    )
    parser.add_argument(
        "directory",
        nargs="?",
        default=str(_DEFAULT_SCENE_DIR),
        help="destination folder (default: assets/scenes of the source tree)",
    )
    args = parser.parse_args(argv)
    paths = write_benchmark_scenes(args.directory)
    print(f"wrote {len(paths) - 1} scenes and README.md to {args.directory}")


if __name__ == "__main__":
    _main()
