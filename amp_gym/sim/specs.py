"""Task layouts for the world: table, fixed boxes (walls, shelf, obstacle), object, fingertips.

A :class:`Layout` is a frozen, validated description; :class:`~amp_gym.sim.world.World`
builds it. World frame: z up, the table's top face is the plane z = 0, centred on the
origin. Every body frame has its origin at the body's centroid. Friction values are
PyBullet *lateral friction* coefficients of single bodies: Bullet combines two touching
bodies' values by their product, so with the object's default of 1.0 the table's,
a wall's or a fingertip's value is the friction coefficient of that contact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from amp_gym.errors import InvalidOption, did_you_mean
from amp_gym.sim.geometry import CylinderGeometry, Geometry, box_geometry, rhomboid_geometry
from amp_gym.sim.validation import check_friction, check_positive, check_vector
from amp_gym.types import FloatArray
from amp_gym.validation import describe, finite_number

__all__ = [
    "SHAPES",
    "ObjectSpec",
    "TableSpec",
    "BoxSpec",
    "FingertipSpec",
    "Layout",
    "shelf_boxes",
]

#: Shapes of the manipulated object, with their default size (m, full extents along the
#: object's x, y, z; a cylinder's x and y are its diameter; a rhomboid's x is the width
#: of its top and bottom faces) and default mass (kg).
SHAPES: dict[str, tuple[tuple[float, float, float], float]] = {
    "box": ((0.10, 0.10, 0.10), 0.5),
    "block": ((0.05, 0.08, 0.10), 0.3),  # tall block: height = 2 x width
    "book": ((0.20, 0.15, 0.03), 0.4),  # thin: too flat to grasp from the sides
    "cylinder": ((0.07, 0.07, 0.15), 0.3),  # the bottle
    "rhomboid": ((0.05, 0.08, 0.10), 0.3),  # the block with leaning sides (Fig. 19)
}
_DEFAULT_LEAN = 0.3  # rad (about 17 degrees): rhomboid side faces from vertical
_MAX_LEAN = 1.2  # rad: beyond this the parallelogram is too flat to simulate well


@dataclass(frozen=True)
class ObjectSpec:
    """The manipulated object.

    Attributes:
        shape: One of :data:`SHAPES` (``"box"``, ``"block"``, ``"book"``, ``"cylinder"``,
            ``"rhomboid"``).
        size: Full extents (m) along the object's x, y, z (see :data:`SHAPES`); ``None``
            takes the shape's default. A cylinder needs ``size[0] == size[1]``.
        mass: Mass (kg, > 0); ``None`` takes the shape's default.
        lateral_friction: PyBullet lateral friction of the object (>= 0).
        lean: Rhomboid only: lean of its side faces (rad, ``|lean| < 1.2``); the top face
            is shifted towards +x for a positive lean.
    """

    shape: str = "box"
    size: tuple[float, float, float] | None = None
    mass: float | None = None
    lateral_friction: float = 1.0
    lean: float = _DEFAULT_LEAN

    def __post_init__(self) -> None:
        if not isinstance(self.shape, str) or self.shape not in SHAPES:
            more = did_you_mean(self.shape, SHAPES)
            raise InvalidOption(
                f"shape: expected one of {', '.join(SHAPES)}, got {self.shape!r}{more}"
            )
        default_size, default_mass = SHAPES[self.shape]
        size: tuple[float, ...] = default_size if self.size is None else self.size
        size = _floats(check_vector(size, "size", 3, "m", positive=True))
        if self.shape == "cylinder" and not math.isclose(size[0], size[1], rel_tol=1e-9):
            raise InvalidOption(
                f"size: a cylinder's x and y extents are its diameter and must be equal, "
                f"got {size[0]!r} and {size[1]!r}"
            )
        object.__setattr__(self, "size", size)
        mass = default_mass if self.mass is None else self.mass
        object.__setattr__(self, "mass", check_positive(mass, "mass", "kg"))
        object.__setattr__(
            self, "lateral_friction", check_friction(self.lateral_friction, "lateral_friction")
        )
        lean = finite_number(self.lean, "lean")
        if abs(lean) >= _MAX_LEAN:
            raise InvalidOption(f"lean: expected |lean| < {_MAX_LEAN} rad, got {lean!r}")
        object.__setattr__(self, "lean", lean)

    def geometry(self) -> Geometry:
        """The object's convex geometry in the object frame (origin at the centroid)."""
        size = np.asarray(self.size, dtype=np.float64)
        if self.shape == "cylinder":
            return CylinderGeometry(radius=size[0] / 2.0, half_height=size[2] / 2.0)
        if self.shape == "rhomboid":
            return rhomboid_geometry(size, self.lean)
        return box_geometry(size)


@dataclass(frozen=True)
class TableSpec:
    """The table: a fixed box whose top face is the world plane z = 0, centred on the origin.

    Attributes:
        size: Top face extents ``(x, y)`` (m).
        thickness: Thickness (m).
        lateral_friction: PyBullet lateral friction (>= 0).
    """

    size: tuple[float, float] = (0.8, 0.8)
    thickness: float = 0.05
    lateral_friction: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "size", _floats(check_vector(self.size, "table.size", 2, "m", True))
        )
        object.__setattr__(
            self, "thickness", check_positive(self.thickness, "table.thickness", "m")
        )
        object.__setattr__(
            self,
            "lateral_friction",
            check_friction(self.lateral_friction, "table.lateral_friction"),
        )


@dataclass(frozen=True)
class BoxSpec:
    """A fixed box in the environment (a wall, a shelf board, an obstacle).

    Attributes:
        name: Unique name (used in contact reports).
        size: Full extents ``(x, y, z)`` in the box frame (m).
        position: Centre, world frame (m).
        yaw: Rotation about the world z axis (rad).
        lateral_friction: PyBullet lateral friction (>= 0).
    """

    name: str
    size: tuple[float, float, float]
    position: tuple[float, float, float]
    yaw: float = 0.0
    lateral_friction: float = 0.5

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidOption(f"name: expected a non-empty string, got {self.name!r}")
        where = f"boxes[{self.name!r}]"
        object.__setattr__(
            self, "size", _floats(check_vector(self.size, f"{where}.size", 3, "m", True))
        )
        object.__setattr__(
            self, "position", _floats(check_vector(self.position, f"{where}.position", 3, "m"))
        )
        object.__setattr__(self, "yaw", finite_number(self.yaw, f"{where}.yaw"))
        object.__setattr__(
            self,
            "lateral_friction",
            check_friction(self.lateral_friction, f"{where}.lateral_friction"),
        )


@dataclass(frozen=True)
class FingertipSpec:
    """A floating spherical fingertip, driven kinematically by a force-limited constraint.

    Attributes:
        radius: Sphere radius (m).
        mass: Sphere mass (kg); small, the constraint carries its weight.
        lateral_friction: PyBullet lateral friction (>= 0).
        max_force: Largest force (N) the driving constraint applies; it is also the
            ``max_normal_force`` of the fingertip's hand contacts.
        spinning_friction: PyBullet spinning friction (m, >= 0): Bullet limits the torque
            about a contact normal to ``(s_tip · μ_obj + s_obj · μ_tip) · f_n``, the
            ``torsional_friction`` of the fingertip's hand contacts
            (:func:`~amp_gym.sim.combined_spinning_friction`).
    """

    radius: float = 0.01
    mass: float = 0.05
    lateral_friction: float = 0.8
    max_force: float = 20.0
    spinning_friction: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_positive(self.radius, "fingertip.radius", "m"))
        object.__setattr__(self, "mass", check_positive(self.mass, "fingertip.mass", "kg"))
        object.__setattr__(
            self,
            "lateral_friction",
            check_friction(self.lateral_friction, "fingertip.lateral_friction"),
        )
        object.__setattr__(
            self, "max_force", check_positive(self.max_force, "fingertip.max_force", "N")
        )
        object.__setattr__(
            self,
            "spinning_friction",
            check_friction(self.spinning_friction, "fingertip.spinning_friction"),
        )


@dataclass(frozen=True)
class Layout:
    """Everything the world builds.

    Attributes:
        object: The manipulated object.
        object_xy: Initial position of the object's centre over the table, world (x, y) (m);
            the object starts resting on its bottom face on the table.
        object_yaw: Initial rotation of the object about the world z axis (rad).
        table: The table.
        boxes: Fixed boxes (walls, shelf boards, obstacles); names must be unique and not
            ``"table"`` or ``"object"``.
        fingertips: One spec per fingertip (two by default), each with its own friction.
    """

    object: ObjectSpec = field(default_factory=ObjectSpec)
    object_xy: tuple[float, float] = (0.0, 0.0)
    object_yaw: float = 0.0
    table: TableSpec = field(default_factory=TableSpec)
    boxes: tuple[BoxSpec, ...] = ()
    fingertips: tuple[FingertipSpec, ...] = (FingertipSpec(), FingertipSpec())

    def __post_init__(self) -> None:
        for name, value, kind in (
            ("object", self.object, ObjectSpec),
            ("table", self.table, TableSpec),
        ):
            if not isinstance(value, kind):
                raise InvalidOption(f"{name}: expected a {kind.__name__}, got {describe(value)}")
        object.__setattr__(
            self, "object_xy", _floats(check_vector(self.object_xy, "object_xy", 2, "m"))
        )
        object.__setattr__(self, "object_yaw", finite_number(self.object_yaw, "object_yaw"))
        boxes = tuple(self.boxes)
        seen = {"table", "object"}
        for i, box in enumerate(boxes):
            if not isinstance(box, BoxSpec):
                raise InvalidOption(f"boxes[{i}]: expected a BoxSpec, got {describe(box)}")
            if box.name in seen or box.name.startswith("fingertip"):
                raise InvalidOption(
                    f"boxes[{i}].name: expected a unique name other than table, object and "
                    f"fingertip*, got {box.name!r}"
                )
            seen.add(box.name)
        object.__setattr__(self, "boxes", boxes)
        tips = tuple(self.fingertips)
        if not tips:
            raise InvalidOption("fingertips: expected at least one FingertipSpec, got none")
        for i, tip in enumerate(tips):
            if not isinstance(tip, FingertipSpec):
                raise InvalidOption(
                    f"fingertips[{i}]: expected a FingertipSpec, got {describe(tip)}"
                )
        object.__setattr__(self, "fingertips", tips)


def shelf_boxes(
    position: Sequence[float] = (0.0, 0.25),
    inner_size: Sequence[float] = (0.30, 0.20, 0.25),
    thickness: float = 0.02,
    yaw: float = 0.0,
    lateral_friction: float = 0.5,
) -> tuple[BoxSpec, ...]:
    """Boards of an open shelf standing on the table: back, left, right and top.

    The shelf's opening faces the shelf frame's -y direction; the table is its floor.

    Args:
        position: Centre of the shelf's floor area, world (x, y) (m).
        inner_size: Inside width (x), depth (y) and height (z) of the shelf frame (m).
        thickness: Board thickness (m).
        yaw: Rotation of the shelf about the world z axis (rad).
        lateral_friction: PyBullet lateral friction of every board.

    Returns:
        Four :class:`BoxSpec` named ``shelf_back``, ``shelf_left``, ``shelf_right``,
        ``shelf_top``.
    """
    x0, y0 = check_vector(position, "position", 2, "m")
    w, d, h = check_vector(inner_size, "inner_size", 3, "m", positive=True)
    t = check_positive(thickness, "thickness", "m")
    c, s = math.cos(yaw), math.sin(yaw)

    def board(name: str, size: tuple[float, float, float], centre: tuple[float, float, float]):
        x, y, z = centre
        return BoxSpec(
            name=name,
            size=size,
            position=(x0 + c * x - s * y, y0 + s * x + c * y, z),
            yaw=yaw,
            lateral_friction=lateral_friction,
        )

    return (
        board("shelf_back", (w + 2 * t, t, h), (0.0, d / 2 + t / 2, h / 2)),
        board("shelf_left", (t, d, h), (-w / 2 - t / 2, 0.0, h / 2)),
        board("shelf_right", (t, d, h), (w / 2 + t / 2, 0.0, h / 2)),
        board("shelf_top", (w + 2 * t, d + t, t), (0.0, t / 2, h + t / 2)),
    )


def _floats(values: FloatArray) -> tuple[float, ...]:
    return tuple(float(x) for x in values)
