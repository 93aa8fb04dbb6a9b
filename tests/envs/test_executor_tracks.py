"""The executor's contact tracks: what the world's geometry says of each scene contact."""

from __future__ import annotations

import numpy as np
import pytest

import amp_gym.envs.executor as executor
from amp_gym.envs.executor import contact_tracks
from amp_gym.sim import BoxSpec, Layout, ObjectSpec, World
from amp_gym.sim.transforms import yaw_quaternion


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is b
    return np.asarray(a).tobytes() == np.asarray(b).tobytes()


@pytest.mark.sim
def test_box_in_a_corner_tracks_its_corners_on_the_table_and_wall_faces():
    wall = BoxSpec("wall", (0.02, 0.4, 0.2), (0.06, 0.0, 0.1))
    layout = Layout(object=ObjectSpec("box"), boxes=(wall,))
    with World(layout) as world:
        world.step(120)
        scene = world.scene(hand_contacts=())
        tracks = contact_tracks(world, scene)
        assert len(tracks) == scene.n_contacts >= 4
        for c, track in zip(scene.contacts, tracks, strict=True):
            # every table contact is a corner of the box lying on the table's top face
            if c.normal[2] > 0.99:
                assert track.on_object_vertex
                corners = track.environment_face
                assert corners is not None and corners.shape == (4, 3)
                # the face's plane holds the point (object frame: along the normal)
                assert (corners - c.point) @ c.normal == pytest.approx(np.zeros(4), abs=1e-3)
            # the object face is the one whose outward normal opposes the contact normal
            assert track.object_face is not None
            face_normal = np.cross(*(track.object_face[1:3] - track.object_face[0]))
            assert abs(float(face_normal @ c.normal)) >= 0.999 * np.linalg.norm(face_normal)


@pytest.mark.sim
def test_tracks_kept_per_scene_and_box_equal_fresh_ones_at_every_pose():
    """The per-scene and per-box memos change no answer, whatever the pose now."""
    with World(Layout(object=ObjectSpec("rhomboid"))) as world:
        world.step(120)
        scene = world.scene(hand_contacts=())
        position, quaternion = world.object_pose()
        for yaw, shift in [(0.0, 0.0), (0.2, 0.01), (-0.4, -0.02), (0.0, 0.0)]:
            world.set_object_pose(position + [shift, 0.0, 0.0], yaw_quaternion(yaw))
            kept = contact_tracks(world, scene)
            executor._OBJECT_SIDES.clear()
            executor._BOX_FACES.clear()
            fresh = contact_tracks(world, scene)
            for a, b in zip(kept, fresh, strict=True):
                assert a.on_object_vertex == b.on_object_vertex
                assert _same(a.environment_face, b.environment_face)
                assert _same(a.object_face, b.object_face)
