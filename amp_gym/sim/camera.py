"""Images of a :class:`~amp_gym.sim.world.World` from PyBullet's TinyRenderer (no display).

A :class:`Camera` draws one PyBullet client: the bodies in render colours (light grey table,
pale blue fixed boxes, orange object, magenta fingertips) before a blue-grey gradient
background, lit by a key light with ambient fill, and optionally a goal marker: a
visual-only ghost of a pose (no collision shape, mass 0) that no contact read-out sees and
that leaves the physics bit-identical. The world owns one camera per load (``World.camera``)
and forwards ``render`` to it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from amp_gym.quiet import c_output_silenced

with c_output_silenced(1, 2):  # PyBullet prints its build time on C's stderr
    import pybullet as p

from amp_gym.errors import InvalidOption, SimulationError
from amp_gym.sim.geometry import CylinderGeometry, Geometry
from amp_gym.sim.validation import check_vector
from amp_gym.types import FloatArray

__all__ = ["CAMERA_TARGET", "GOAL_MARKER_RGB", "Camera"]

#: Default look-at point of :meth:`Camera.render`, world frame (m).
CAMERA_TARGET = (0.0, 0.0, 0.05)
# Rendering (TinyRenderer). Colours replace the URDFs' in rendered images only (RGBA).
_RENDER_COLOURS = {
    "table": (0.84, 0.84, 0.82, 1.0),  # light grey
    "box": (0.62, 0.68, 0.78, 1.0),  # walls and obstacles: pale slate blue
    "object": (0.93, 0.45, 0.10, 1.0),  # orange
    "fingertip": (0.85, 0.10, 0.75, 1.0),  # magenta
}
#: Colour (RGB, 0..1) of the goal marker, drawn translucent over the scene.
GOAL_MARKER_RGB = (0.10, 0.80, 0.25)
_GOAL_MARKER_ALPHA = 0.40  # opacity of the marker's faces ...
_GOAL_OVER_ALPHA = 0.20  # ... in front of the object or a fingertip (they stay legible)
_GOAL_OUTLINE_ALPHA = 0.90  # ... and of its one-pixel silhouette
_MARKER_PARK = (0.0, 0.0, -50.0)  # m: where an unused marker waits, beyond the far plane
_CAMERA_FOV = 50.0  # degrees, vertical
_BACKGROUND = ((0.86, 0.90, 0.95), (0.64, 0.70, 0.78))  # RGB at the image's top and bottom
_LIGHT = {  # getCameraImage lighting: a key light from -x, -y and above; ambient fill
    "lightDirection": (-0.5, -1.0, 2.0),
    "lightColor": (1.0, 1.0, 1.0),
    "lightDistance": 2.0,
    "lightAmbientCoeff": 0.55,
    "lightDiffuseCoeff": 0.45,
    "lightSpecularCoeff": 0.05,
}


class Camera:
    """The TinyRenderer view of one PyBullet client, with its goal marker.

    Args:
        client: The PyBullet client id.
        bodies: Body name → PyBullet body id (``"table"``, ``"object"``, ``"fingertipI"``,
            fixed boxes), for the render colours.
        object_geometry: The object's geometry (the shape of an object-copy marker).
        movers: Body ids of the object and the fingertips (the marker is fainter over them).
    """

    def __init__(
        self,
        client: int,
        bodies: Mapping[str, int],
        object_geometry: Geometry,
        movers: Sequence[int],
    ) -> None:
        self._client = client
        self._bodies = dict(bodies)
        self._geometry = object_geometry
        self._movers = list(movers)
        self._styled = False  # render colours applied (on the first render)
        self._markers: dict[tuple[Any, ...], int] = {}  # visual-only bodies, by shape
        self._goal_marker: tuple[int, FloatArray, FloatArray] | None = None

    def set_goal_marker(
        self,
        position: FloatArray,
        quaternion: FloatArray | None = None,
        size: FloatArray | None = None,
    ) -> None:
        """Show a goal marker in rendered images: a translucent green ghost of a pose.

        The marker is a visual-only body (no collision shape, mass 0): it never touches
        anything, is not one of the world's bodies, and no contact read-out sees it; the
        physics is bit-identical with or without it. Between renders it waits far below
        the table; :meth:`render` puts it at its pose only while drawing.

        Args:
            position: Origin of the marker, shape (3,), world frame (m).
            quaternion: Orientation, shape (4,), xyzw, world frame; None: identity.
            size: None: the marker is a copy of the object (e.g. the object at its goal
                pose); else full extents, shape (3,) (m), of a box marker (e.g. a flat
                ``(0.1, 0.1, 0.002)`` pad for a position goal).

        Raises:
            InvalidOption: Wrong shapes, non-finite values, a zero quaternion or a
                non-positive size.
        """
        position = check_vector(position, "position", 3, "m")
        if quaternion is None:
            quaternion = np.array([0.0, 0.0, 0.0, 1.0])
        quaternion = check_vector(quaternion, "quaternion", 4, "xyzw")
        norm = float(np.linalg.norm(quaternion))
        if norm == 0.0:
            raise InvalidOption("quaternion: expected a non-zero quaternion, got [0, 0, 0, 0]")
        if size is not None:
            size = check_vector(size, "size", 3, "m", positive=True)
        self._goal_marker = (self._marker_body(size), position, quaternion / norm)

    def clear_goal_marker(self) -> None:
        """Stop drawing the goal marker (a later :meth:`set_goal_marker` shows it again)."""
        self._goal_marker = None

    @property
    def goal_marker(self) -> tuple[FloatArray, FloatArray] | None:
        """The goal marker's ``(position, quaternion)`` (world frame), or None if unset."""
        if self._goal_marker is None:
            return None
        _, position, quaternion = self._goal_marker
        return position.copy(), quaternion.copy()

    def render(
        self,
        width: int = 320,
        height: int = 240,
        *,
        distance: float = 0.6,
        yaw: float = 45.0,
        pitch: float = -30.0,
        target: Sequence[float] = CAMERA_TARGET,
        shadows: bool = True,
    ) -> np.ndarray:
        """An RGB image from PyBullet's TinyRenderer (no display needed).

        Lit by a key light with ambient fill and (optionally) shadows; the bodies are
        drawn in render colours (light grey table, pale blue fixed boxes, orange object,
        magenta fingertips; the URDFs' colours are not used) before a blue-grey gradient
        background. The goal marker of :meth:`set_goal_marker`, if set, is blended in
        translucent green (the TinyRenderer has no transparency, so that takes a second
        image: with and without the marker).

        Args:
            width: Image width (pixels).
            height: Image height (pixels).
            distance: Camera distance from ``target`` (m).
            yaw: Camera yaw about world z (degrees, PyBullet's convention).
            pitch: Camera pitch (degrees; negative looks down).
            target: Look-at point, world frame (m).
            shadows: Whether the light casts shadows.

        Returns:
            Shape (height, width, 3), uint8.
        """
        cid = self._client
        if not self._styled:
            self._apply_render_colours()
        view = p.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=list(target),
            distance=distance,
            yaw=yaw,
            pitch=pitch,
            roll=0.0,
            upAxisIndex=2,
            physicsClientId=cid,
        )
        projection = p.computeProjectionMatrixFOV(
            fov=_CAMERA_FOV, aspect=width / height, nearVal=0.01, farVal=10.0, physicsClientId=cid
        )

        def image() -> tuple[np.ndarray, np.ndarray]:
            _, _, rgba, _, seg = p.getCameraImage(
                width,
                height,
                viewMatrix=view,
                projectionMatrix=projection,
                shadow=int(shadows),
                renderer=p.ER_TINY_RENDERER,
                physicsClientId=cid,
                **_LIGHT,
            )
            rgb = np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]
            return rgb, np.reshape(np.asarray(seg), (height, width))

        marker = self._goal_marker
        if marker is not None:
            body, position, quaternion = marker
            p.resetBasePositionAndOrientation(
                body, position.tolist(), quaternion.tolist(), physicsClientId=cid
            )
            try:
                with_marker, with_segmentation = image()
            finally:
                p.resetBasePositionAndOrientation(
                    body, list(_MARKER_PARK), [0.0, 0.0, 0.0, 1.0], physicsClientId=cid
                )
        rgb, segmentation = image()
        rgb = _paint_background(rgb, segmentation < 0)
        if marker is None:
            return rgb
        movers = np.isin(segmentation, self._movers)
        return _blend_marker(rgb, with_marker, with_segmentation == marker[0], movers)

    def _apply_render_colours(self) -> None:
        """Give every body its render colour (visual only; once per load)."""
        for name, body in self._bodies.items():
            if name.startswith("fingertip"):
                kind = "fingertip"
            elif name in ("table", "object"):
                kind = name
            else:
                kind = "box"
            p.changeVisualShape(
                body, -1, rgbaColor=list(_RENDER_COLOURS[kind]), physicsClientId=self._client
            )
        self._styled = True

    def _marker_body(self, size: FloatArray | None) -> int:
        """The visual-only marker body of a shape: made once per load, then reused.

        A marker is never removed: a saved state knows the bodies alive when it was
        saved, and removing one would make it unrestorable. It is a maximal-coordinates
        body, which restoring a state saved before it existed leaves alone.
        """
        key: tuple[Any, ...] = ("object",) if size is None else ("box", *size.tolist())
        if key in self._markers:
            return self._markers[key]
        cid = self._client
        rgba = [*GOAL_MARKER_RGB, 1.0]
        geometry = self._geometry
        if size is not None:
            shape = p.createVisualShape(
                p.GEOM_BOX, halfExtents=(size / 2.0).tolist(), rgbaColor=rgba, physicsClientId=cid
            )
        elif isinstance(geometry, CylinderGeometry):
            shape = p.createVisualShape(
                p.GEOM_CYLINDER,
                radius=geometry.radius,
                length=2.0 * geometry.half_height,
                rgbaColor=rgba,
                physicsClientId=cid,
            )
        else:
            vertices, indices, normals = _flat_mesh(geometry)
            shape = p.createVisualShape(
                p.GEOM_MESH,
                vertices=vertices,
                indices=indices,
                normals=normals,
                rgbaColor=rgba,
                physicsClientId=cid,
            )
        if shape < 0:
            raise SimulationError("pybullet: could not create the goal marker's visual shape")
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=shape,
            basePosition=list(_MARKER_PARK),
            useMaximalCoordinates=True,
            physicsClientId=cid,
        )
        self._markers[key] = body
        return body


def _flat_mesh(geometry: Geometry) -> tuple[list[list[float]], list[int], list[list[float]]]:
    """A convex body's faces as triangles with per-face normals (flat shading)."""
    vertices: list[list[float]] = []
    normals: list[list[float]] = []
    indices: list[int] = []
    for face in geometry.faces:
        first = len(vertices)
        vertices.extend(face.vertices.tolist())
        normals.extend([face.normal.tolist()] * len(face.vertices))
        for k in range(1, len(face.vertices) - 1):  # a fan: the faces are convex
            indices.extend([first, first + k, first + k + 1])
    return vertices, indices, normals


def _paint_background(rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Fill the background pixels (``mask``) with a vertical gradient of :data:`_BACKGROUND`."""
    if not mask.any():
        return rgb
    top, bottom = np.array(_BACKGROUND[0]), np.array(_BACKGROUND[1])
    t = np.linspace(0.0, 1.0, rgb.shape[0])[:, None]
    rows = np.round(255.0 * ((1.0 - t) * top + t * bottom)).astype(np.uint8)  # (h, 3)
    out = rgb.copy()
    out[mask] = np.broadcast_to(rows[:, None, :], rgb.shape)[mask]
    return out


def _blend_marker(
    rgb: np.ndarray, marked: np.ndarray, mask: np.ndarray, movers: np.ndarray
) -> np.ndarray:
    """Blend the marker's pixels (``mask``) of ``marked`` over ``rgb``.

    The silhouette is nearly opaque; the faces are fainter where the object or a
    fingertip (``movers``, pixels of ``rgb``) is behind them.
    """
    if not mask.any():
        return rgb
    inner = mask.copy()  # a pixel is inside when its 4 neighbours are marker pixels too
    inner[1:, :] &= mask[:-1, :]
    inner[:-1, :] &= mask[1:, :]
    inner[:, 1:] &= mask[:, :-1]
    inner[:, :-1] &= mask[:, 1:]
    face = np.where(movers, _GOAL_OVER_ALPHA, _GOAL_MARKER_ALPHA)
    alpha = np.where(inner, face, _GOAL_OUTLINE_ALPHA)[mask][:, None]
    out = rgb.copy()
    out[mask] = np.round((1.0 - alpha) * rgb[mask] + alpha * marked[mask]).astype(np.uint8)
    return out
