"""The uncached solver's kept ``Highs``: the same bits as a new instance per model."""

from __future__ import annotations

import numpy as np

from amp_gym.amp import UncachedFeasibilitySolver, contact_dynamics
from amp_gym.amp import lp as lp_module
from tests.amp.helpers import box_scene, modes_of


def _scenes():
    hand = {"point": [0.1, 0, 0.5], "normal": [0, 0, -1], "mu": 0.8, "max_normal_force": 25.0}
    side = {"point": [0.5, 0.1, 0.2], "normal": [-1, 0, 0], "mu": 0.6, "max_normal_force": 4.0}
    return [
        box_scene(),
        box_scene(hands=[hand]),
        box_scene(hands=[hand, side], mu=0.3, half=(0.4, 0.2, 0.3)),
        box_scene(hands=[side], mass=2.5, mu=0.9),
    ]


def _answer(h):
    solution = h.getSolution()
    _, has_ray, ray = h.getDualRay()
    return (
        h.modelStatusToString(h.getModelStatus()),
        np.asarray(solution.col_value).tobytes(),
        np.asarray(solution.row_dual).tobytes(),
        bool(has_ray),
        np.asarray(ray).tobytes(),
    )


def _problems():
    """(solver, cs, ss) of every mode of every scene, interleaved across the scenes."""
    out = []
    for scene in _scenes():
        solver = UncachedFeasibilitySolver(contact_dynamics(scene))
        modes = modes_of(scene)
        out += [(solver, cs, ss) for cs in modes.cs.signs for ss in modes.ss[cs].signs]
    order = np.random.default_rng(1).permutation(len(out))
    return [out[i] for i in order]


def test_kept_instance_answers_bit_for_bit_as_a_new_one():
    n_infeasible = 0
    for solver, cs, ss in _problems():
        upper = solver.dynamics.mode_columns(cs, ss).upper
        answers = []
        for shared in (False, True):
            h = solver._fresh_model(upper, shared=shared)
            h.run()
            answers.append(_answer(h))
        assert answers[0] == answers[1], (cs, ss)
        n_infeasible += "Infeasible" in answers[0][0]
    assert 0 < n_infeasible < len(_problems())


def test_solve_through_the_kept_instance_matches_new_instances(monkeypatch):
    problems = _problems()
    kept = [solver.solve(cs, ss) for solver, cs, ss in problems]
    assert len(lp_module._SHARED_HIGHS) == 1
    fresh_model = lp_module.FeasibilitySolver._fresh_model

    def unshared(self, upper, options=None, shared=False):
        return fresh_model(self, upper, options)

    monkeypatch.setattr(lp_module.FeasibilitySolver, "_fresh_model", unshared)
    for (solver, cs, ss), a in zip(problems, kept, strict=True):
        b = solver.solve(cs, ss)
        assert (a.feasible, a.violation, a.cold_fallback) == (b.feasible, b.violation, b.cold_fallback)
        assert (a.forces is None) == (b.forces is None)
        if a.forces is not None:
            assert a.forces.tobytes() == b.forces.tobytes(), (cs, ss)
