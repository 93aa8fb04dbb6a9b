"""The benchmark suite of AMP §8.1–8.2: which 32 scenes, built by which builder, with what.

The paper benchmarks its enumerators and AMP on 32 single-object scenes, "open environments
like a cup on the table-top and constrained environments like a book sandwiched between two
other books" (§8), with hand contacts added for §8.2. :data:`SUITE` is that list, as data:
each entry names a builder of :mod:`amp_gym.bench.builders` and its keyword arguments; the
registry (:mod:`amp_gym.bench.scenes`) looks the scenes up by name and writes their files.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from amp_gym.bench.builders import (
    BOOK_FLAT,
    BOOK_MASS,
    BOOK_MU,
    BOOK_UPRIGHT,
    CORNER_FACES,
    CUBE,
    bowl_in_bowl,
    box_against_planes,
    box_tilted_on_edge,
    cylinder_on_side,
    cylinder_on_table,
    parallelogram_against_wall,
    peg_in_hole,
    peg_jammed,
    sphere_in_bowl,
)
from amp_gym.scene import Scene

__all__ = ["BenchmarkScene", "GROUPS", "SUITE"]

#: The suite's groups: one supporting surface; several surfaces, holes, bowls; dim = 2.
GROUPS = ("open", "constrained", "planar")

_BOOK = {"mass": BOOK_MASS, "mu": BOOK_MU}  # keyword arguments of every book scene


@dataclass(frozen=True)
class BenchmarkScene:
    """One entry of the benchmark suite.

    Attributes:
        name: The scene's name (``[a-z0-9_]+``), its key in the registry.
        group: One of :data:`GROUPS`: ``"open"`` (one supporting surface),
            ``"constrained"`` (several surfaces, holes, bowls) or ``"planar"`` (dim = 2).
        description: One line saying what the scene is (object, environment, hand).
        builder: A builder of :mod:`amp_gym.bench.builders`.
        params: Its keyword arguments other than ``name``.
    """

    name: str
    group: str
    description: str
    builder: Callable[..., Scene]
    params: Mapping[str, Any] = field(default_factory=dict)

    def build(self) -> Scene:
        """Build the scene: ``builder(**params, name=name)``, validated."""
        return self.builder(**self.params, name=self.name)


#: The 32 benchmark scenes, in table order.
SUITE: tuple[BenchmarkScene, ...] = (
    # ---- open: one supporting surface
    BenchmarkScene(
        "sphere_on_table",
        "open",
        "6 cm ball on a table, one contact; finger presses the top",
        sphere_in_bowl,
        {"n": 1, "contact_polar_deg": 0.0},
    ),
    BenchmarkScene(
        "cylinder_on_side",
        "open",
        "can (r 3 cm, 12 cm long) lying on its side, line contact at its two ends; "
        "finger presses the top",
        cylinder_on_side,
    ),
    BenchmarkScene(
        "box_tilted_on_edge",
        "open",
        "0.1 m cube pivoted 30° onto a bottom edge (2 contacts); finger holds the raised face",
        box_tilted_on_edge,
    ),
    BenchmarkScene(
        "box_on_table",
        "open",
        "0.1 m cube on a table, 4 bottom corners; finger presses the top face",
        box_against_planes,
        {"size": CUBE, "faces": ("-z",)},
    ),
    BenchmarkScene(
        "box_on_slope_30deg",
        "open",
        "0.1 m cube on a 30° slope (gravity [-4.905, 0, -8.496]), 4 corners; "
        "finger pushes it uphill",
        box_against_planes,
        {"size": CUBE, "faces": ("-z",), "slope_deg": 30.0, "hands": (("-x", 0.0, 0.0),)},
    ),
    BenchmarkScene(
        "book_flat",
        "open",
        "0.2 x 0.15 x 0.03 m book lying flat, 4 cover corners; finger presses the cover "
        "near one end",
        box_against_planes,
        {"size": BOOK_FLAT, "faces": ("-z",), **_BOOK, "hands": (("+z", 0.5, 0.0),)},
    ),
    BenchmarkScene(
        "book_flat_grid",
        "open",
        "book lying flat, 4 x 4 grid of coplanar contacts on its cover; two fingers "
        "squeeze its short edges",
        box_against_planes,
        {
            "size": BOOK_FLAT,
            "faces": ("-z",),
            "n_grid": 4,
            **_BOOK,
            "hands": (("-x", 0.0, 0.0), ("+x", 0.0, 0.0)),
        },
    ),
    BenchmarkScene(
        "cup_on_table_4",
        "open",
        "cup (r 4 cm, 10 cm tall) on a table, 4 rim contacts; finger pushes its side",
        cylinder_on_table,
        {"n_rim": 4, "finger_azimuths_deg": (180.0,)},
    ),
    BenchmarkScene(
        "cup_on_table_6",
        "open",
        "cup on a table, 6 rim contacts; two fingers pinch its sides",
        cylinder_on_table,
        {"n_rim": 6},
    ),
    BenchmarkScene(
        "cup_on_table_8",
        "open",
        "cup on a table, 8 rim contacts; two fingers pinch its sides",
        cylinder_on_table,
        {"n_rim": 8},
    ),
    BenchmarkScene(
        "cup_on_table_16",
        "open",
        "cup on a table, 16 rim contacts; finger pushes its side",
        cylinder_on_table,
        {"n_rim": 16, "finger_azimuths_deg": (180.0,)},
    ),
    # ---- constrained: several surfaces, holes, bowls
    BenchmarkScene(
        "cup_against_wall",
        "constrained",
        "cup on a table touching a wall: 6 rim contacts + 2 on the wall line; "
        "finger pushes it into the wall",
        cylinder_on_table,
        {"n_rim": 6, "against_wall": True, "finger_azimuths_deg": (0.0,)},
    ),
    BenchmarkScene(
        "box_corner_2walls",
        "constrained",
        "0.1 m cube on a table against a wall (dihedral corner), 4 corners per face; "
        "finger presses the top",
        box_against_planes,
        {"size": CUBE, "faces": CORNER_FACES[:2]},
    ),
    BenchmarkScene(
        "box_corner_3walls",
        "constrained",
        "0.1 m cube in a table + two walls corner, 4 corners per face (DESIGN.md: "
        "n_cs = 136); finger presses the top",
        box_against_planes,
        {"size": CUBE, "faces": CORNER_FACES},
    ),
    BenchmarkScene(
        "box_in_bin",
        "constrained",
        "0.1 m cube in a tight bin: bottom and 4 walls, 4 corners each; finger presses the top",
        box_against_planes,
        {"size": CUBE, "faces": ("-z", "-x", "+x", "-y", "+y")},
    ),
    BenchmarkScene(
        "book_in_stack",
        "constrained",
        "book lying flat between the books under and over it (4 corners each cover); "
        "finger pushes its spine",
        box_against_planes,
        {"size": BOOK_FLAT, "faces": ("-z", "+z"), **_BOOK, "hands": (("-x", 0.0, 0.0),)},
    ),
    BenchmarkScene(
        "book_sandwiched",
        "constrained",
        "upright book on a shelf sandwiched between two books: 4 corners on each cover "
        "+ 4 on the shelf; finger presses its top near the front",
        box_against_planes,
        {"size": BOOK_UPRIGHT, "faces": ("-x", "+x", "-z"), **_BOOK, "hands": (("+z", 0.0, 0.8),)},
    ),
    BenchmarkScene(
        "book_shelf_corner",
        "constrained",
        "upright book flush in a bookshelf corner: shelf, side wall and back wall, "
        "4 corners each (AMP's 136-mode case); finger pushes its free cover",
        box_against_planes,
        {"size": BOOK_UPRIGHT, "faces": CORNER_FACES, **_BOOK, "hands": (("+x", 0.5, 0.5),)},
    ),
    BenchmarkScene(
        "peg_in_hole_4",
        "constrained",
        "steel peg (r 1 cm) half inserted in a snug hole, 2 contacts at each of 2 heights; "
        "two fingers squeeze its top",
        peg_in_hole,
        {"n_per_ring": 2},
    ),
    BenchmarkScene(
        "peg_in_hole_8",
        "constrained",
        "peg in a hole, 4 contacts at each of 2 heights; two fingers squeeze its top",
        peg_in_hole,
        {"n_per_ring": 4},
    ),
    BenchmarkScene(
        "peg_in_hole_16",
        "constrained",
        "peg in a hole, 8 contacts at each of 2 heights; two fingers squeeze its top",
        peg_in_hole,
        {"n_per_ring": 8},
    ),
    BenchmarkScene(
        "peg_in_hole_bottomed",
        "constrained",
        "peg at the bottom of a hole: 4 wall contacts at each of 2 heights + 4 on the "
        "bottom rim; two fingers squeeze its top",
        peg_in_hole,
        {"n_per_ring": 4, "bottomed": True},
    ),
    BenchmarkScene(
        "peg_jammed",
        "constrained",
        "peg tilted 10° and jammed: bottom rim on one wall, hole edge on its side; "
        "finger pushes it along its axis",
        peg_jammed,
    ),
    BenchmarkScene(
        "sphere_in_bowl_3",
        "constrained",
        "6 cm ball in a bowl, 3 contacts 60° up its side, normals at its centre; "
        "finger presses the top",
        sphere_in_bowl,
        {"n": 3},
    ),
    BenchmarkScene(
        "sphere_in_bowl_6",
        "constrained",
        "6 cm ball in a bowl, 6 contacts 60° up its side; finger presses the top",
        sphere_in_bowl,
        {"n": 6},
    ),
    BenchmarkScene(
        "bowl_in_bowl_4",
        "constrained",
        "bowl (r 8 cm) nested in a like bowl, 4 contacts on its wall, normals at the "
        "common centre; finger presses its rim",
        bowl_in_bowl,
        {"n_wall": 4},
    ),
    BenchmarkScene(
        "bowl_in_bowl_8",
        "constrained",
        "nested bowls, 4 contacts on the wall + 4 lower down; finger presses the rim",
        bowl_in_bowl,
        {"n_wall": 4, "n_lower": 4},
    ),
    BenchmarkScene(
        "bowl_in_bowl_16",
        "constrained",
        "nested bowls, 8 contacts on the wall + 8 lower down; finger presses the rim",
        bowl_in_bowl,
        {"n_wall": 8, "n_lower": 8},
    ),
    BenchmarkScene(
        "bowl_on_foot_in_bowl",
        "constrained",
        "bowl nested in a flat-bottomed bowl: 3 wall contacts + 3 on its flat foot (normals "
        "+z); finger presses the rim",
        bowl_in_bowl,
        {"n_wall": 3, "n_lower": 3, "foot": True},
    ),
    # ---- planar (dim = 2)
    BenchmarkScene(
        "block_on_ground_2d",
        "planar",
        "planar 0.1 m square on the ground, 2 corners; finger pushes its left side",
        box_against_planes,
        {"size": (0.1, 0.1), "faces": ("-y",), "hands": (("-x", 0.0),)},
    ),
    BenchmarkScene(
        "block_corner_2d",
        "planar",
        "planar 0.1 m square in a ground-wall corner, 2 corners per side; finger presses the top",
        box_against_planes,
        {"size": (0.1, 0.1), "faces": ("-y", "-x"), "hands": (("+y", 0.0),)},
    ),
    BenchmarkScene(
        "parallelogram_wall_2d",
        "planar",
        "AMP Fig. 1: planar parallelogram on the ground leaning on a wall (3 contacts); "
        "finger presses the top",
        parallelogram_against_wall,
    ),
)
