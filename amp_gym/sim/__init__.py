"""PyBullet world: layouts, stepping, object-frame contacts and scenes, fingertips, placements.

The only package of amp_gym that imports pybullet (STYLE.md §4). Importing
``amp_gym.sim`` imports pybullet; the geometry helpers it re-exports are pure numpy.
"""

from __future__ import annotations

from amp_gym.sim.assets import ASSETS_DIR, asset_path
from amp_gym.sim.camera import Camera
from amp_gym.sim.contacts import (
    MERGE_DISTANCE,
    SUPPORT_TOL,
    TOUCH_DISTANCE,
    EnvironmentContact,
    build_scene,
    combined_friction,
    combined_spinning_friction,
    contact_patch,
)
from amp_gym.sim.geometry import (
    CylinderGeometry,
    EnvironmentBox,
    Face,
    Feature,
    Geometry,
    PrismGeometry,
)
from amp_gym.sim.placements import (
    Placement,
    PlacementGroup,
    candidate_placements,
    free_placements,
)
from amp_gym.sim.specs import (
    SHAPES,
    BoxSpec,
    FingertipSpec,
    Layout,
    ObjectSpec,
    TableSpec,
    shelf_boxes,
)
from amp_gym.sim.urdf import default_assets, write_default_assets
from amp_gym.sim.world import DEFAULT_TIMESTEP, STANDARD_GRAVITY, World

__all__ = [
    # world
    "World",
    "DEFAULT_TIMESTEP",
    "STANDARD_GRAVITY",
    "Camera",
    # layouts
    "Layout",
    "ObjectSpec",
    "TableSpec",
    "BoxSpec",
    "FingertipSpec",
    "SHAPES",
    "shelf_boxes",
    # contacts and scenes
    "EnvironmentContact",
    "contact_patch",
    "combined_friction",
    "combined_spinning_friction",
    "build_scene",
    "TOUCH_DISTANCE",
    "SUPPORT_TOL",
    "MERGE_DISTANCE",
    # placements
    "Placement",
    "PlacementGroup",
    "candidate_placements",
    "free_placements",
    # geometry
    "Geometry",
    "PrismGeometry",
    "CylinderGeometry",
    "Face",
    "Feature",
    "EnvironmentBox",
    # assets
    "ASSETS_DIR",
    "asset_path",
    "default_assets",
    "write_default_assets",
]
