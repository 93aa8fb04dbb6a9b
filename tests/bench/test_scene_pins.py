"""The benchmark suite and the scaling generator, pinned bit for bit to their recorded arrays.

The hashes were recorded from the generator at c9c3a25 (before the scenes module was split
into builders, suite and registry). A scene's hash covers every float of the scene as its
IEEE-754 bytes, so a change in the last bit of any point, normal, tangent, friction
coefficient, force bound, mass, centre of mass or gravity changes it; the registry's names
and order are pinned with it.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from amp_gym.bench import BENCHMARK_SCENES, benchmark_scene, scaling_scene
from amp_gym.scene import Contact, HandContact, Scene

#: Scene name -> sha256 of :func:`scene_digest`, in registry order (recorded at c9c3a25).
PINNED = {
    "sphere_on_table": "d0d5e34f1c3ad46ca2358e8de73ed5364ee52301d68758ab244ce935006e4107",
    "cylinder_on_side": "a198a119c46b0c1604c8ef741caaa70264d6143b2a6f58bc69f839a491b83445",
    "box_tilted_on_edge": "c589c99529a3ef4f48ffc47e538142af7a260f578e4796bd9041a24644de0169",
    "box_on_table": "3e9eaefeeba1ee50af587033e5bf81b67355348b46ec1cb52344cb3a0ec6d3c4",
    "box_on_slope_30deg": "91aa06d320c6c5c1eac427729d84a4e59e2ccaa613b88e924695dc70ecd25776",
    "book_flat": "aee4442c48c510e14aa2a08c5ff4e157e497a5c450455531be7a339969ea3d9b",
    "book_flat_grid": "16a93e229736148f746bd83892524e52c369a6de3a6f86307006c13eef59567f",
    "cup_on_table_4": "e1672dea60daec140f6ff581d6f6cb12a626f1a442bda50d1c49eca8b7e94b7d",
    "cup_on_table_6": "8ffcac8c4d85304521d1c3b9f83b47e8ab4e980b012eeeec4c3db293fde815da",
    "cup_on_table_8": "82597bd24a0fbb0af45bd726a78e172c91f39c832d880c9b1aa140fec51856ca",
    "cup_on_table_16": "55f1e1e27c5a50697feafe38653f3db586fbd57fe0ac1fb2cbc98f7a266cc8c4",
    "cup_against_wall": "e19de225b9341783a5c6f84c93e5f6f431de2880470dbb524e88324e4b0171e2",
    "box_corner_2walls": "6366f92868511ae71fc346f28b0127e78eb4ee47f5290a1fc4526ba113e6ff6b",
    "box_corner_3walls": "46ebb01f3fdc24366b0845c2e79395b493a3415c4d47ee89aa12730fa4d2b27d",
    "box_in_bin": "cde6918815ff9bc61fc351b48e51dea7ed35f4c1dd1faf99d0977c9c226c6f48",
    "book_in_stack": "a6c1630801aa195652b514900eebd54a170a2fffc27ee03b9685a7c59f11b523",
    "book_sandwiched": "d563b925b243cc0d481081abc60f89714423cc860950e013a3348dd2be281dda",
    "book_shelf_corner": "4f64dc41400eeccc99f2e5641b22d5a2c97d49951f8eb276f95cf9ebb69235a1",
    "peg_in_hole_4": "ecb98d0e6c91ca804d155a061bbd2651d0331ed90dbe8e44bb86d89dbce36fd4",
    "peg_in_hole_8": "3e74a453eb75147cd6d1d1e169ac6de7e7a133d579d336a8757eabf3e938a192",
    "peg_in_hole_16": "39b0c8756350dfd3cfaf08b1bd1ef512791345d55c850f92d4d43359b2b87e13",
    "peg_in_hole_bottomed": "22d7806a12f5df4cde13ed7d1e740fb29df68f656fa6a2b321521390227e78a1",
    "peg_jammed": "9fb5ac9935639d7eb54fe9ab1e9950951f2de78c6373c164002e6c64238f801b",
    "sphere_in_bowl_3": "eaed795454aff65f3331458071dc8cf03a3dd674c88706f15fbaa5a5ceda6c3e",
    "sphere_in_bowl_6": "32532ad0b281995745ab5c0d7b8e7a55856a2dd15022cb9e34d24b1a300d2882",
    "bowl_in_bowl_4": "f080f9966916aea8bca772761e7fc72467a8ff09c35ce0a5eca92764cea744db",
    "bowl_in_bowl_8": "656526bd4bb12a85f17b4d28767ba4b662a511e6b4f526152f0e5d93d9c383d3",
    "bowl_in_bowl_16": "8d9ab8c704695fea1fb5a4e0a92dbd4b1478ff13e828171354a7ac1e3c726507",
    "bowl_on_foot_in_bowl": "7bcdb80b83b7c576f087ddf8db8649bb338e4369f3d18f9cbfba808d6076d04d",
    "block_on_ground_2d": "9339f085c6547b286377ff4cc5aa357e480bdb2822228b5e9ec361acc4a18b15",
    "block_corner_2d": "d54980f051da561b92dddf5b1d8e3e4bdb7c8176f029fe3608b5b007bd2fb55f",
    "parallelogram_wall_2d": "508de4850d4cfeb3a2b2d6ded4c7df567cad12c39e5e87e625192276e396b933",
}

#: (kind, n_contacts, seed) -> sha256 of the generated scaling scene (recorded at c9c3a25).
PINNED_SCALING = {
    ("ellipsoid", 1, 0): "3080ccf8b3b64619664874531dc5aeb2402ddd93f5b8d11a3f47f531e4598c7c",
    ("ellipsoid", 7, 1): "24fd1e911d2c278f1dcc428224274e249039bdad041316029b017fc6c5a7592f",
    ("ellipsoid", 24, 2): "df8d26f102598abd3dd0126c6e6e63ac2599b070e5b358d11e5a86dac8f880cf",
    ("corner", 1, 0): "48ef804e924c89d78843e8c2c8af23ced817055cb5ee20aa192b553305dbe8f7",
    ("corner", 7, 1): "7c8ce5e76f8a8a26073e76fb3b44bf5e636e65d528ac38afa6500d0b398a3a6c",
    ("corner", 24, 2): "43c1f4e7a28677b0f4435855740401cc58399df4e2c444c181137b7d30160956",
}


def _floats(*values: float | None) -> bytes:
    """IEEE-754 bytes of the values (None as NaN: no value of a valid scene is NaN)."""
    return np.array([np.nan if v is None else v for v in values], dtype="<f8").tobytes()


def _contact_bytes(c: Contact) -> bytes:
    force = c.max_normal_force if isinstance(c, HandContact) else None
    arrays = (c.point, c.normal, c.tangent)
    return b"".join(np.asarray(a, dtype="<f8").tobytes() for a in arrays) + _floats(c.mu, force)


def scene_digest(scene: Scene) -> str:
    """sha256 of a scene's name, sizes and every float, as bytes, in scene order."""
    h = hashlib.sha256()
    h.update(f"{scene.name}|{scene.dim}|{scene.k}|{scene.n_contacts}|".encode())
    h.update(f"{len(scene.hand_contacts)}|".encode())
    for c in scene.contacts:
        h.update(b"c" + _contact_bytes(c))
    for c in scene.hand_contacts:
        h.update(b"h" + _contact_bytes(c))
    h.update(_floats(scene.mass, *scene.com, *scene.gravity))
    return h.hexdigest()


def test_digest_sees_the_last_bit():
    scene = benchmark_scene("box_on_table")
    c = scene.contacts[2]
    point = c.point.copy()
    point[0] = np.nextafter(point[0], np.inf)
    moved = Contact(point=point, normal=c.normal, tangent=c.tangent, mu=c.mu)
    other = Scene(
        name=scene.name,
        dim=scene.dim,
        k=scene.k,
        contacts=(*scene.contacts[:2], moved, *scene.contacts[3:]),
        hand_contacts=scene.hand_contacts,
        mass=scene.mass,
        com=scene.com,
        gravity=scene.gravity,
    )
    assert scene_digest(other) != scene_digest(scene)
    assert scene_digest(scene.with_hand_contacts(())) != scene_digest(scene)


def test_registry_names_and_order_are_pinned():
    assert list(BENCHMARK_SCENES) == list(PINNED)


@pytest.mark.parametrize("name", list(PINNED))
def test_benchmark_scene_is_bit_for_bit_the_recorded_one(name):
    assert scene_digest(benchmark_scene(name)) == PINNED[name]


@pytest.mark.parametrize(("kind", "n", "seed"), list(PINNED_SCALING))
def test_scaling_scene_is_bit_for_bit_the_recorded_one(kind, n, seed):
    scene = scaling_scene(n, np.random.default_rng(seed), kind)
    assert scene_digest(scene) == PINNED_SCALING[kind, n, seed]
