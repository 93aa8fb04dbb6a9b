"""AMP (Alg. 5) against the full-mode baseline (Alg. 4): same answers, fewer LPs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from amp_gym.amp import amp, contact_dynamics, full_mode, generate_primitives, make_solver
from amp_gym.modes import enumerate_modes
from amp_gym.scene import scene_from_dict, scene_to_dict
from tests.amp.helpers import box_dict, check_certificates, check_monotone, modes_of
from tests.conftest import CASES, case_names

# Fingertips placed on the reference scenes' objects (unit cube / prism around the origin).
REFERENCE_HANDS = {
    "block_ground_wall_2d": [
        [{"point": [0.5, 0.0], "normal": [-1, 0], "mu": 0.8}],
        [
            {"point": [0.0, 0.5], "normal": [0, -1], "mu": 0.6, "max_normal_force": 20.0},
            {"point": [0.5, 0.2], "normal": [-1, 0], "mu": 0.3},
        ],
    ],
    "single_contact_tilted": [
        [{"point": [-0.1, 0.2, -0.3], "normal": [-0.3, -0.2, -1.0], "mu": 0.7}],
    ],
}
DEFAULT_HANDS = [
    [{"point": [0.0, 0.0, 0.5], "normal": [0, 0, -1], "mu": 0.8}],
    [
        {"point": [0.5, 0.0, 0.0], "normal": [-1, 0, 0], "mu": 0.5, "max_normal_force": 30.0},
        {"point": [-0.5, 0.0, 0.0], "normal": [1, 0, 0], "mu": 0.5, "max_normal_force": 30.0},
    ],
]


def reference_scenes_with_hands():
    import json

    out = []
    for name in case_names():
        data = json.loads((CASES / f"{name}.json").read_text())
        for hands in REFERENCE_HANDS.get(name, DEFAULT_HANDS):
            out.append(pytest.param(dict(data, hand_contacts=hands), id=f"{name}-{len(hands)}h"))
    return out


@pytest.mark.parametrize("data", reference_scenes_with_hands())
def test_amp_equals_full_mode_on_the_reference_scenes(data):
    scene = scene_from_dict(data)
    modes = modes_of(scene)
    results = {
        (alg, cache): generate_primitives(scene, algorithm=alg, cache=cache, modes=modes)
        for alg in ("amp", "full")
        for cache in (True, False)
    }
    reference = results[("full", False)].feasible_modes()
    for key, lib in results.items():
        assert lib.feasible_modes() == reference, key
        check_certificates(lib)
        check_monotone(lib)
    assert results[("full", True)].lp_solves == modes.n_ss_total
    assert results[("amp", True)].lp_solves <= modes.n_ss_total
    # both algorithms flag every mode, identically
    assert results[("amp", True)].feasibility.ss == results[("full", True)].feasibility.ss


def test_amp_needs_fewer_lps_than_full_mode_on_a_typical_scene():
    scene = scene_from_dict(
        box_dict(hands=[{"point": [0, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8}])
    )
    modes = modes_of(scene)
    a = generate_primitives(scene, "amp", modes=modes)
    f = generate_primitives(scene, "full", modes=modes)
    assert f.lp_solves == modes.n_ss_total == 196
    assert 3 * a.lp_solves <= f.lp_solves
    assert a.feasible_modes() == f.feasible_modes()


# --------------------------------------------------------------------------- Prop. 7.2


def ground_wall_counterexample():
    """A planar block on the ground against a wall, pressed from above by one fingertip.

    cs-mode ``+00`` (left ground corner lifting, right ground corner and wall touching)
    has no all-sticking ss-mode: the two touching contacts pin the block, so every twist
    of ``+00`` slides; it is infeasible. ``+0+`` (pivoting on the right corner, the wall
    released) is feasible. The paper's literal cs-level propagation ("0 is always a valid
    contact mode") would mark ``+0+`` infeasible from ``+00``.
    """
    return scene_from_dict(
        {
            "name": "ground-wall-counterexample",
            "dim": 2,
            "contacts": [
                {"point": [-0.5, -0.5], "normal": [0, 1], "mu": 0.6331599460365578},
                {"point": [0.5, -0.5], "normal": [0, 1], "mu": 0.38042426988653233},
                {"point": [-0.5, 0.5], "normal": [1, 0], "mu": 0.7252939380762389},
            ],
            "hand_contacts": [
                {"point": [-0.06877325122259381, 0.5], "normal": [0, -1], "mu": 1.040784606770639}
            ],
            "com": [0.31027435210629906, -0.158205276059887],
        }
    )


def test_cs_propagation_is_guarded_by_the_all_sticking_mode():
    scene = ground_wall_counterexample()
    modes = modes_of(scene)
    assert "00" not in modes.ss["+00"]  # no all-sticking mode at +00
    full = full_mode(modes, make_solver(contact_dynamics(scene)))
    assert not full.cs["+00"] and full.cs["+0+"] and full.ss["+0+"]["0"]
    ours = amp(modes, make_solver(contact_dynamics(scene)))
    assert ours.feasible_modes() == full.feasible_modes()
    literal = amp(modes, make_solver(contact_dynamics(scene)), paper_cs_propagation=True)
    assert "+0+|0" not in literal.feasible_modes()  # what the listing would lose


def test_prop_7_2_monotonicity_and_lambda_inheritance():
    """Modes AMP flags feasible without an LP inherit a higher mode's λ, which solves them."""
    scene = scene_from_dict(
        box_dict(hands=[{"point": [-0.5, 0, 0.3], "normal": [1, 0, 0], "mu": 0.4}])
    )
    lib = generate_primitives(scene, "amp", modes=modes_of(scene))
    solved = set(lib.feasibility.solved)
    inherited = [p for p in lib.primitives if p.mode not in solved]
    assert inherited, "expected some modes decided by propagation"
    check_certificates(lib)  # includes the inherited λ
    check_monotone(lib)


# --------------------------------------------------------------------------- random scenes

# Pool of contact geometries (enumerated once, brute force), with the box that bounds
# the object: hands go on its faces. μ, mass, com and hands are drawn per example.
POOL = {
    "block_ground_wall_2d": ([-0.5, -0.5], [0.5, 0.5]),
    "single_contact_tilted": ([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]),
    "triangle_on_table": ([-0.25, -0.433, -0.25], [0.5, 0.433, 0.25]),
    "box_against_wall": ([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]),
    "box_on_table_rotated": ([0.07, -0.29, -0.05], [0.53, 0.09, 0.05]),
    "box_table_wall": ([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]),
    "planar_box_on_ground": ([-0.5, -0.5], [0.5, 0.5]),
}


def pool_scene(name):
    import json

    if name == "box_table_wall":
        data = box_dict()
        data["contacts"].append({"point": [-0.5, 0.0, 0.0], "normal": [1, 0, 0]})
        return data
    if name == "planar_box_on_ground":
        return {
            "name": name,
            "dim": 2,
            "contacts": [
                {"point": [-0.5, -0.5], "normal": [0, 1]},
                {"point": [0.5, -0.5], "normal": [0, 1]},
            ],
        }
    return json.loads((CASES / f"{name}.json").read_text())


def grid(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats rounded to 3 decimals (tests/modes convention): degenerate configurations
    are exact, near-degenerate ones stay far from the tolerances."""
    return st.floats(lo, hi).map(lambda x: round(x, 3))


@st.composite
def random_scenes(draw):
    name = draw(st.sampled_from(sorted(POOL)))
    lo, hi = (np.array(x, dtype=float) for x in POOL[name])
    data = pool_scene(name)
    dim = data["dim"]
    unit = grid(0.0, 1.0)
    for c in data["contacts"]:
        c["mu"] = draw(grid(0.0, 1.2))
    data["mass"] = draw(grid(0.2, 3.0))
    data["com"] = [float(lo[i] + (hi[i] - lo[i]) * draw(unit)) for i in range(dim)]
    hands = []
    for _ in range(draw(st.integers(1, 2))):
        axis = draw(st.integers(0, dim - 1))
        side = draw(st.sampled_from([-1.0, 1.0]))
        p = [float(lo[i] + (hi[i] - lo[i]) * draw(unit)) for i in range(dim)]
        p[axis] = float(hi[axis] if side > 0 else lo[axis])
        n = [draw(grid(-0.6, 0.6)) for _ in range(dim)]
        n[axis] = -side  # into the object, tilted
        hand = {"point": p, "normal": n, "mu": draw(grid(0.0, 1.5))}
        if draw(st.booleans()):
            hand["max_normal_force"] = draw(grid(0.5, 60.0))
        hands.append(hand)
    data["hand_contacts"] = hands
    return scene_from_dict(data)


@settings(
    max_examples=220, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(random_scenes())
def test_amp_equals_full_mode_on_random_scenes(scene):
    """AMP (cached) == full mode (cached) == AMP (uncached: a fresh model per LP).

    Full mode uncached is compared on the reference scenes above; here the cheaper AMP
    uncached run carries the cached-vs-uncached check (HiGHS #3294)."""
    modes = modes_of(scene)
    a = generate_primitives(scene, "amp", cache=True, modes=modes)
    f = generate_primitives(scene, "full", cache=True, modes=modes)
    au = generate_primitives(scene, "amp", cache=False, modes=modes)
    assert a.feasible_modes() == f.feasible_modes() == au.feasible_modes()
    assert a.feasibility.ss == f.feasibility.ss
    assert a.lp_solves <= f.lp_solves == modes.n_ss_total
    check_certificates(a)
    check_monotone(f)


@st.composite
def random_planar_geometry(draw):
    """1-3 contacts on the faces of a unit square with tilted normals, 0-2 fingertips."""

    def contact(hand):
        axis = draw(st.integers(0, 1))
        side = draw(st.sampled_from([-0.5, 0.5]))
        p = [draw(grid(-0.5, 0.5)), draw(grid(-0.5, 0.5))]
        p[axis] = side
        n = [draw(grid(-0.7, 0.7)), draw(grid(-0.7, 0.7))]
        n[axis] = -1.0 if side > 0 else 1.0
        c = {"point": p, "normal": n, "mu": draw(grid(0.0, 1.2))}
        if hand and draw(st.booleans()):
            c["max_normal_force"] = draw(grid(0.5, 40.0))
        return c

    return scene_from_dict(
        {
            "dim": 2,
            "contacts": [contact(False) for _ in range(draw(st.integers(1, 3)))],
            "hand_contacts": [contact(True) for _ in range(draw(st.integers(0, 2)))],
            "com": [draw(grid(-0.4, 0.4)), draw(grid(-0.4, 0.4))],
        }
    )


@settings(
    max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(random_planar_geometry())
def test_amp_equals_full_mode_on_random_planar_geometry(scene):
    modes = enumerate_modes(scene, cs_method="brute", ss_method="brute")
    a = generate_primitives(scene, "amp", cache=True, modes=modes)
    f = generate_primitives(scene, "full", cache=False, modes=modes)
    assert a.feasible_modes() == f.feasible_modes()
    check_certificates(a)
    check_monotone(a)


def _answers_of_every_algorithm(scene):
    """AMP and full mode, cached and not: the same feasible modes (returned once)."""
    modes = modes_of(scene)
    answers = [
        generate_primitives(scene, alg, cache, modes).feasible_modes()
        for alg in ("amp", "full")
        for cache in (True, False)
    ]
    assert all(a == answers[0] for a in answers)
    return answers[0]


@pytest.mark.parametrize("mu", [0.0, 1e-12, 1e-9, 1e-7, 3e-7, 3.4e-8])
def test_nearly_frictionless_contacts_get_a_verified_answer(mu):
    """Near-parallel generators (μ -> 0) make the simplex basis nearly singular (HiGHS
    answers 'Unknown' or an unverifiable 'Infeasible'); the re-solves decide by the
    smallest achievable violation: sliding on the floor against gravity-free friction is
    feasible iff ``μ m g <= LP_FEAS_TOL · m g``."""
    scene = scene_from_dict(
        {
            "dim": 2,
            "contacts": [
                {"point": [0, -0.5], "normal": [0, 1], "mu": mu},
                {"point": [-0.5, 0], "normal": [1, 0], "mu": 1.0},
            ],
        }
    )
    answers = _answers_of_every_algorithm(scene)
    assert ("0+|+" in answers) is (mu <= 1e-7)  # slide along the floor, wall released
    hand = {"point": [-0.5, -0.5], "normal": [0.25, 1.0], "mu": mu}
    scene = scene_from_dict(
        {
            "dim": 2,
            "hand_contacts": [hand],
            "com": [0, -0.5],
            "contacts": [
                {"point": [-0.5, -0.5], "normal": [0, 1], "mu": 0.0},
                {"point": [0.5, -0.5], "normal": [0, 1], "mu": 0.75},
            ],
        }
    )
    _answers_of_every_algorithm(scene)


def test_random_scenes_are_not_trivial():
    """The random pool produces libraries with feasible and infeasible modes alike."""
    rng = np.random.default_rng(0)
    counts = []
    for name in sorted(POOL):
        data = pool_scene(name)
        data["hand_contacts"] = [
            {
                "point": [0.0] * (data["dim"] - 1) + [0.5],
                "normal": [0.0] * (data["dim"] - 1) + [-1.0],
                "mu": float(rng.uniform(0.6, 1.2)),
            }
        ]
        scene = scene_from_dict(data)
        lib = generate_primitives(scene, "amp", modes=modes_of(scene))
        counts.append((lib.n_feasible, lib.n_modes))
        assert scene_to_dict(scene)["hand_contacts"]
    assert any(0 < f < n for f, n in counts)


@pytest.mark.parametrize("lp_backend", ["highs", "daqp"])
def test_walks_sharing_one_scenes_lattices_answer_as_walks_on_their_own(lp_backend):
    """Walk plans are built once per lattice and shared by every solver that walks it.

    Solvers with one and with two hand contacts walk the same enumerated lattices,
    interleaved; each must give the flags, the ``λ`` (bit for bit) and the solve order
    of the same solver walking lattices enumerated for it alone.
    """
    scenes = [scene_from_dict(box_dict(hands=hands)) for hands in DEFAULT_HANDS]
    shared = enumerate_modes(scenes[0])
    runs = []
    for _ in range(2):  # the second pass walks plans the first one built
        for scene in scenes:
            solver = make_solver(contact_dynamics(scene), lp_backend=lp_backend)
            runs.append(amp(shared, solver))
    for i, scene in enumerate(scenes * 2):
        alone = amp(
            enumerate_modes(scene), make_solver(contact_dynamics(scene), lp_backend=lp_backend)
        )
        walked = runs[i]
        assert walked.ss == alone.ss and walked.cs == alone.cs
        assert walked.solved == alone.solved and walked.lp_solves == alone.lp_solves
        assert walked.forces.keys() == alone.forces.keys()
        for mode, lam in alone.forces.items():
            assert walked.forces[mode].tobytes() == lam.tobytes(), mode
    assert any(runs[0].ss[cs] != runs[1].ss[cs] for cs in runs[0].ss)  # the hands matter


def test_solve_with_given_columns_answers_as_solve_without():
    scene = scene_from_dict(box_dict(hands=DEFAULT_HANDS[1]))
    modes = enumerate_modes(scene)
    dynamics = contact_dynamics(scene)
    given_columns, looked_up = make_solver(dynamics), make_solver(dynamics)
    for cs in modes.cs.signs:
        for ss in modes.ss[cs].signs:
            a = given_columns.solve(cs, ss, dynamics.mode_columns(cs, ss))
            b = looked_up.solve(cs, ss)
            assert a.feasible == b.feasible
            assert (a.forces is None) == (b.forces is None)
            if a.forces is not None:
                assert a.forces.tobytes() == b.forces.tobytes()
    assert given_columns.n_solves == looked_up.n_solves == modes.n_ss_total
