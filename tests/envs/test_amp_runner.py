"""AmpRunner without a simulator: the oracle fallback and the exact memo cache (fakes)."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.envs.amp_runner import AmpRunner, snap_gravity
from amp_gym.sim import Placement


def test_a_crash_of_the_fast_method_warns_counts_and_falls_back_to_the_oracle(monkeypatch):
    import amp_gym.envs.amp_runner as amp_runner
    from amp_gym.scene import scene_from_dict

    scene = scene_from_dict(
        {"dim": 3, "contacts": [{"point": [0.05, 0.05, -0.03], "normal": [0, 0, 1]}]}
    )
    real = amp_runner.enumerate_modes

    def flaky(scene, cs_method="hull", ss_method="arrangement"):
        if cs_method == "hull":
            raise IndexError("a bug in the hull")
        return real(scene, cs_method=cs_method, ss_method=ss_method)

    monkeypatch.setattr(amp_runner, "enumerate_modes", flaky)
    runner = AmpRunner()
    with pytest.warns(RuntimeWarning, match="IndexError: a bug in the hull.*brute-force"):
        modes = runner._enumerate(scene)
    assert runner.n_fallbacks == 1
    assert modes.n_cs == 2 and modes.n_ss_total == 10  # the single-contact counts


def test_amp_runner_with_and_without_memo_gives_the_same_libraries():
    from amp_gym.scene import HandContact, scene_from_dict

    corners = [(x, y) for x in (0.05, -0.05) for y in (0.05, -0.05)]
    env = scene_from_dict(
        {
            "dim": 3,
            "contacts": [
                {"point": [x, y, -0.03], "normal": [0, 0, 1], "mu": 0.4} for x, y in corners
            ],
            "mass": 0.5,
        }
    )
    fingertips = {  # point, normal (into the object), tangent
        "face-x": ([-0.05, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        "face+x": ([0.05, 0.0, 0.01], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        "face+z": ([0.0, 0.0, 0.03], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
    }

    class World:  # the two read-outs AmpRunner.run uses
        def scene(self, hand_contacts=()):
            return env

        def placement_hand_contacts(self, placement):
            point, normal, tangent = (np.array(v) for v in fingertips[placement.name])
            return (HandContact(point, normal, tangent, 0.8, 20.0),)

    placements = [
        Placement(name, np.zeros((1, 3)), np.array([[1.0, 0, 0]]), "face-centre", "-x")
        for name in fingertips
    ]
    plain, memo = AmpRunner(cache=False), AmpRunner(cache=True)
    world = World()
    for _ in range(2):
        _, _, fresh = plain.run(world, placements)
        _, _, cached = memo.run(world, placements)
        assert list(fresh) == list(cached) == list(fingertips)
        for name in fingertips:
            assert fresh[name].feasible_modes() == cached[name].feasible_modes()
    assert plain.n_cache_hits == 0 and memo.n_cache_hits == len(placements)
    assert any(len(lib) for lib in fresh.values())


def test_snap_gravity_keeps_the_magnitude_and_drops_read_out_noise():
    g = np.array([1e-6, -2e-6, -9.81])
    np.testing.assert_allclose(snap_gravity(g), [0.0, 0.0, -9.81], rtol=1e-12, atol=0.0)
    tilted = np.array([-6.14, -9.81e-4, -7.65])
    snapped = snap_gravity(tilted)
    assert np.linalg.norm(snapped) == pytest.approx(np.linalg.norm(tilted), rel=1e-4)
    np.testing.assert_array_equal(snap_gravity(np.zeros(3)), np.zeros(3))


def test_stands_alone_keeps_exact_answers_per_snapped_scene():
    from amp_gym.amp import contact_dynamics, solve_feasibility
    from amp_gym.scene import scene_from_dict

    corners = [(x, y) for x in (0.05, -0.05) for y in (0.05, -0.05)]

    def box(mu, gravity, points=corners):
        return scene_from_dict(
            {
                "dim": 3,
                "contacts": [
                    {"point": [x, y, -0.03], "normal": [0, 0, 1], "mu": mu} for x, y in points
                ],
                "mass": 0.5,
                "gravity": gravity,
            }
        )

    tilted = [-9.81 / np.sqrt(2.0), 0.0, -9.81 / np.sqrt(2.0)]  # needs mu >= 1 to stick
    scenes = {
        "flat": (box(0.1, [0, 0, -9.81]), True),
        "tilted, slippery": (box(0.1, tilted), False),  # same contacts, other mu: not mixed up
        "tilted, rough": (box(1.5, tilted), True),
        "one corner": (box(0.5, [0, 0, -9.81], corners[:1]), False),  # gravity's moment
        "in the air": (scene_from_dict({"dim": 3, "contacts": [], "mass": 0.5}), False),
    }

    class World:  # the read-out AmpRunner.read_scene uses
        now = "flat"

        def scene(self, hand_contacts=()):
            return scenes[self.now][0]

    world, runner = World(), AmpRunner()
    for round_ in range(2):  # the second round answers from the memo
        for name, (_, expected) in scenes.items():
            world.now = name
            assert runner.stands_alone(world) is expected, name
            snapped = runner.read_scene(world)
            if snapped.n_contacts:
                fresh = solve_feasibility(
                    contact_dynamics(snapped), "0" * snapped.n_contacts, "00" * snapped.n_contacts
                )
                assert fresh.feasible is expected, name
        assert runner.n_stands_alone_hits == (0 if round_ == 0 else len(scenes) - 1)
