"""The primitive library: Primitive values, generation, reuse of modes, ranking, errors."""

from __future__ import annotations

import numpy as np
import pytest

import amp_gym.amp.library as library_module
from amp_gym.amp import (
    SOLVER_CACHE,
    FeasiblePrimitives,
    Primitive,
    describe_mode,
    generate_libraries,
    generate_primitives,
    primitive_arrays,
    rank_by_sign_distance,
    rank_by_velocity,
    sign_distance,
    velocity_score,
)
from amp_gym.contact import scene_rows
from amp_gym.errors import InvalidOption
from amp_gym.modes import sign_vector
from amp_gym.scene import scene_from_dict
from tests.amp.helpers import box_scene, modes_of

TOP = {"point": [0.0, 0.0, 0.5], "normal": [0, 0, -1], "mu": 0.8}
SIDE = {"point": [-0.5, 0.0, 0.0], "normal": [1, 0, 0], "mu": 0.3}


def test_describe_mode():
    assert describe_mode("0+0", "00+-", 2, 1) == "c0 stick, c1 separate, c2 slide +x-y, h0 stick"
    assert describe_mode("00", "+00-", 2) == "c0 slide +x, c1 slide -y"
    assert describe_mode("0+", "-", 1) == "c0 slide -t, c1 separate"
    assert describe_mode("0", "+0-", 3, 2) == "c0 slide (+0-), h0 stick, h1 stick"
    assert describe_mode("++", "", 2) == "c0 separate, c1 separate"


def test_library_holds_sorted_feasible_primitives_with_certificates():
    scene = box_scene(hands=[TOP])
    modes = modes_of(scene)
    lib = generate_primitives(scene, modes=modes)
    assert lib.n_modes == modes.n_ss_total == 196
    assert lib.n_feasible == len(lib) == len(lib.feasible_modes()) > 1
    assert lib.feasible_modes() == sorted(lib.feasible_modes())
    assert lib.algorithm == "amp" and lib.cached
    rows = scene_rows(scene)
    L = scene.length_scale
    for p in lib:
        assert isinstance(p, Primitive) and p.feasible and p.forces is not None
        assert p.mode == f"{p.cs_mode}|{p.ss_mode}"
        assert p.hand_contacts == scene.hand_contacts
        assert p.description.endswith("h0 stick")
        # the certificate is a physical twist realizing the mode
        v = np.array(p.certificate)
        v[3:] *= L
        assert sign_vector(rows.N, v) == p.cs_mode
        contacting = [i for i, c in enumerate(p.cs_mode) if c == "0"]
        T_c = rows.T[[2 * i + j for i in contacting for j in range(2)]].reshape(-1, 6)
        assert sign_vector(T_c, v) == p.ss_mode
        lattice = modes.ss[p.cs_mode]
        assert p.rank == lattice.rank(lattice.index(p.ss_mode))
    infeasible = lib.primitive("++++|")
    assert not infeasible.feasible and infeasible.forces is None and infeasible.rank == 6
    with pytest.raises(KeyError):
        lib.primitive("0000|++")
    assert set(lib.to_dict()) == {"n_modes", "n_feasible", "feasible", "lp_solves", "timing_ms"}
    assert set(lib.timing_ms) == {"enumeration", "feasibility", "lp", "total"}


def test_press_pull_ranks_first_for_a_desired_plus_x_motion():
    scene = box_scene(hands=[TOP])
    lib = generate_primitives(scene, modes=modes_of(scene))
    desired = np.array([0.1, 0, 0, 0, 0, 0])  # 0.1 m/s along +x
    by_velocity = lib.rank_by_velocity(desired)
    assert by_velocity[0].mode == "0000|+0+0+0+0"
    assert velocity_score(by_velocity[0], desired, scene) == pytest.approx(0.1)
    scores = [velocity_score(p, desired, scene) for p in by_velocity]
    assert scores == sorted(scores, reverse=True)
    by_sign = rank_by_sign_distance(lib.primitives, desired, scene)
    assert by_sign[0].mode == "0000|+0+0+0+0"
    assert sign_distance(by_sign[0], desired, scene) == 0
    # all-sticking: every tangent row of the four corners is one sign away from +x's
    assert sign_distance(lib.primitive("0000|00000000"), desired, scene) == 4
    assert rank_by_velocity(lib.primitives, desired, scene) == by_velocity


def test_several_hand_sets_reuse_one_enumeration(monkeypatch):
    scene = box_scene()
    calls = []
    real = library_module.enumerate_modes

    def counting(*args, **kwargs):
        calls.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(library_module, "enumerate_modes", counting)
    libs = generate_libraries(
        scene, [[], [TOP], [SIDE], [TOP, SIDE]], cs_method="brute", ss_method="brute"
    )
    assert len(calls) == 1
    assert [len(lib.scene.hand_contacts) for lib in libs] == [0, 1, 1, 2]
    assert all(lib.modes is libs[0].modes for lib in libs)
    assert libs[0].feasible_modes() == ["0000|00000000"]
    assert libs[0].timing_ms["enumeration"] > 0 and libs[1].timing_ms["enumeration"] == 0
    # more fingertips, more primitives (never fewer: a superset of generators)
    assert set(libs[1].feasible_modes()) <= set(libs[3].feasible_modes())
    assert set(libs[2].feasible_modes()) <= set(libs[3].feasible_modes())


def test_amp_and_full_libraries_agree_and_amp_solves_fewer_lps():
    scene = box_scene(hands=[TOP, SIDE])
    modes = modes_of(scene)
    a = generate_primitives(scene, "amp", modes=modes)
    f = generate_primitives(scene, "full", cache=False, modes=modes)
    assert a.feasible_modes() == f.feasible_modes()
    assert f.lp_solves == 196 and a.lp_solves < f.lp_solves
    assert [p.description for p in a] == [p.description for p in f]


def test_bad_options_are_reported():
    scene = box_scene()
    with pytest.raises(InvalidOption, match='unknown algorithm .ampp.*did you mean "amp"'):
        generate_primitives(scene, "ampp", modes=modes_of(scene))
    other = modes_of(box_scene(half=(0.5, 0.5, 1.0)))
    one = scene_from_dict({"dim": 3, "contacts": [{"point": [0, 0, 0], "normal": [0, 0, 1]}]})
    with pytest.raises(InvalidOption, match="modes: enumerated for 4 contacts"):
        generate_primitives(one, modes=other)
    with pytest.raises(InvalidOption, match="cs_method"):
        generate_primitives(scene, cs_method="nope")


def test_libraries_of_several_hand_sets_equal_one_library_each_exactly():
    # generate_libraries shares the environment's rows, generators and subspaces across
    # the hand sets; each library must be exactly what generate_primitives builds alone
    far = {"point": [0.0, 0.0, 1.5], "normal": [0, 0, -1], "mu": 0.6, "max_normal_force": 30.0}
    scene = box_scene(mu=0.3)
    hand_sets = [[], [TOP], [SIDE], [TOP, SIDE], [far], [SIDE, far]]
    modes = modes_of(scene)
    for cache in (False, True):
        SOLVER_CACHE.clear()
        libs = generate_libraries(scene, hand_sets, cache=cache, modes=modes)
        SOLVER_CACHE.clear()
        for hands, lib in zip(hand_sets, libs, strict=True):
            alone = generate_primitives(
                library_module._with_hands(scene, hands), cache=cache, modes=modes
            )
            assert lib.feasible_modes() == alone.feasible_modes()
            assert lib.feasibility.solved == alone.feasibility.solved
            for p, q in zip(lib.primitives, alone.primitives, strict=True):
                assert np.array_equal(p.forces, q.forces)
                assert np.array_equal(p.certificate, q.certificate)
                assert (p.subspace is None) == (q.subspace is None)
                if p.subspace is not None:
                    assert np.array_equal(p.subspace, q.subspace)
    assert any(p.subspace is not None for lib in libs for p in lib.primitives)


def test_library_primitives_equal_primitives_built_field_by_field():
    # the library builds its primitives without the frozen __init__: same type, every
    # field set (in declaration order), still frozen, and equal to the public path
    import dataclasses

    scene = box_scene(hands=[TOP])
    lib = generate_primitives(scene, modes=modes_of(box_scene()))
    assert lib.primitives
    names = [f.name for f in dataclasses.fields(Primitive)]
    for p in lib.primitives:
        assert type(p) is Primitive and list(vars(p)) == names
        built = Primitive(**{name: getattr(p, name) for name in names})
        assert list(vars(built)) == names and all(
            getattr(built, name) is getattr(p, name) for name in names
        )
        assert repr(built) == repr(p)
        q = lib.primitive(p.mode)  # looked up again, one mode at a time
        for name in names:
            a, b = getattr(p, name), getattr(q, name)
            assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, name
        with pytest.raises(dataclasses.FrozenInstanceError):
            p.rank = 0  # type: ignore[misc]


def test_feasible_primitives_are_built_once_on_access_like_a_tuple():
    scene = box_scene(mu=0.3)
    libs = generate_libraries(scene, [[], [TOP], [SIDE]], modes=modes_of(scene))
    for lib in libs:
        prims = lib.primitives
        assert isinstance(prims, FeasiblePrimitives) and len(prims) == lib.n_feasible > 0
        assert all(x is None for x in prims._built)  # nothing built by generation
        arrays = primitive_arrays(prims)  # read without building any primitive
        assert all(x is None for x in prims._built)
        last = prims[-1]
        assert last is prims[len(prims) - 1] is prims[-1]  # one object per index
        eager = tuple(prims)
        assert eager[::2] == prims[::2] and eager[1:3] == prims[1:3]
        with pytest.raises(IndexError):
            prims[len(prims)]
        # the arrays are those of the primitives, and of the same primitives as a tuple
        from_tuple = primitive_arrays(eager)
        assert arrays.modes == from_tuple.modes == [p.mode for p in eager]
        assert lib.feasible_modes() == arrays.modes and lib.feasible_modes() is not arrays.modes
        assert np.array_equal(arrays.certificates, from_tuple.certificates)
        assert arrays.certificates.shape == (len(eager), scene.d)
        for a, b in zip(arrays.subspaces, from_tuple.subspaces, strict=True):
            assert a is b
        for p in eager:
            q = lib.primitive(p.mode)
            assert np.array_equal(p.certificate, q.certificate) and p.rank == q.rank
            assert p.hand_contacts == tuple(lib.scene.hand_contacts) and p.feasible
    assert primitive_arrays(()).modes == []
