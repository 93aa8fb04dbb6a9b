"""Batched ss enumeration: the set-up shared across a scene's cs-modes changes no result.

``enumerate_ss_all`` (and ``enumerate_modes``) take the null spaces, Alg. 6's column spaces
and the existence rule's cheap check for all cs-modes at once, stacked by shape. Checked
here against the unbatched building blocks (per-matrix SVD, per-problem
``certify_faces``), against the brute force, and on 100 scenes the envs produced
(``data/env_scenes.jsonl``: sampled from greedy and random rollouts of the four tasks at
the default variation, with the counts of the code before the batching, 9f5e831).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

from amp_gym.contact import scene_rows
from amp_gym.errors import DegenerateGeometryError
from amp_gym.modes import (
    enumerate_cs_modes,
    enumerate_modes,
    enumerate_ss_all,
    enumerate_ss_modes,
    null_space,
    preprocess_rows,
    row_space,
)
from amp_gym.modes.interior import certify_faces, certify_faces_many
from amp_gym.modes.preprocess import (
    null_spaces,
    preprocess_rows_all,
    project_rows,
    project_rows_all,
    row_spaces,
    split_rows,
)
from amp_gym.scene import scene_from_dict
from amp_gym.tolerances import RANK_TOL
from tests.modes.conftest import random_scene_dicts

ENV_SCENES = Path(__file__).parent / "data" / "env_scenes.jsonl"


def _stack_of_matrices(seed: int) -> list[np.ndarray]:
    """Matrices of a few shapes, some rank-deficient, some zero, some empty."""
    rng = np.random.default_rng(seed)
    mats = []
    for _ in range(30):
        m, d = int(rng.integers(0, 5)), int(rng.integers(1, 7))
        A = rng.normal(size=(m, d))
        if m >= 2 and rng.random() < 0.4:
            A[-1] = A[0] * rng.normal() + 1e-13 * rng.normal(size=d)  # numerically dependent
        if rng.random() < 0.1:
            A[:] = 0.0
        mats.append(A)
    return mats


@pytest.mark.parametrize("seed", range(3))
def test_batched_null_and_row_spaces_are_bitwise_the_per_matrix_svd(seed: int) -> None:
    mats = _stack_of_matrices(seed)
    for A, N, R in zip(mats, null_spaces(mats), row_spaces(mats), strict=True):
        d = A.shape[1]
        if A.shape[0] == 0 or not np.any(A):
            assert np.array_equal(N, np.eye(d)) and R.shape == (d, 0)
            continue
        _, s, vt = np.linalg.svd(A, full_matrices=True)
        r = int(np.sum(s > RANK_TOL * s[0]))
        assert np.array_equal(N, vt[r:].T)
        assert np.array_equal(R, np.linalg.svd(A, full_matrices=False)[2][:r].T)
        assert np.array_equal(N, null_space(A)) and np.array_equal(R, row_space(A))
        # the properties: A N = 0 (numerically), [R N] orthonormal
        assert np.allclose(A @ N, 0.0, atol=1e-9 * max(1.0, np.abs(A).max()))
        Q = np.hstack([R, N])
        assert np.allclose(Q.T @ Q, np.eye(d), atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_preprocess_rows_all_equals_one_at_a_time_and_merges_only_parallel_rows(
    seed: int,
) -> None:
    rng = np.random.default_rng(seed)
    mats, sided = [], []
    for _ in range(20):
        base = rng.normal(size=(4, 3))
        picks = rng.integers(0, 4, size=7)
        A = base[picks] * rng.choice([-2.0, -1.0, 0.5, 1.0], size=(7, 1))  # parallel rows
        mats.append(A)
        sided.append(rng.random(7) < 0.4)
    batch = preprocess_rows_all(mats, sided)
    for A, s, R in zip(mats, sided, batch, strict=True):
        one = preprocess_rows(A, s)
        for field in ("rows", "one_sided", "basis", "row_map", "row_sign"):
            assert np.array_equal(getattr(R, field), getattr(one, field)), field
        # every input row is its reduced row times a positive multiple and its sign
        P = A @ R.basis
        for i, (j, sgn) in enumerate(zip(R.row_map, R.row_sign, strict=True)):
            unit = P[i] / np.linalg.norm(P[i])
            assert np.allclose(unit, sgn * R.rows[j], atol=1e-9)
        # kept rows are pairwise not parallel (else they would have merged), except two
        # anti-parallel halfspaces (different constraints)
        G = R.rows @ R.rows.T
        np.fill_diagonal(G, 0.0)
        both = R.one_sided[:, None] & R.one_sided[None, :]
        assert np.all(G < 1.0 - 1e-12)
        assert np.all((G > -1.0 + 1e-12) | both)


def test_projected_rows_of_every_cs_mode_equal_the_single_projection() -> None:
    rows = scene_rows(scene_from_dict(json.loads(ENV_SCENES.read_text().splitlines()[0])["scene"]))
    modes = list(enumerate_cs_modes(rows.N).signs)
    for mode, (N_c, n_s, proj) in zip(
        modes, project_rows_all(rows.N, rows.T, modes, rows.k), strict=True
    ):
        one = project_rows(*split_rows(rows.N, rows.T, mode, rows.k))
        assert n_s == mode.count("+") and N_c.shape[0] == mode.count("0")
        for field in ("A", "B", "H", "norm_A"):
            assert np.array_equal(getattr(proj, field), getattr(one, field)), field


@settings(max_examples=25, deadline=None)
@given(random_scene_dicts())
def test_batched_ss_equals_one_cs_mode_at_a_time_and_the_brute_force(data: dict) -> None:
    rows = scene_rows(scene_from_dict(data))
    modes = list(enumerate_cs_modes(rows.N).signs)
    batch = enumerate_ss_all(rows.N, rows.T, modes, rows.k)
    assert list(batch) == modes
    for mode in modes:
        one = enumerate_ss_modes(rows.N, rows.T, mode, rows.k)  # a batch of one
        assert batch[mode].signs == one.signs
        assert np.array_equal(batch[mode].ranks, one.ranks)
        assert batch[mode].up == one.up
        np.testing.assert_allclose(batch[mode].interior_points, one.interior_points, atol=1e-12)
        if rows.N.shape[0] <= 5:
            brute = enumerate_ss_modes(rows.N, rows.T, mode, rows.k, "brute")
            assert batch[mode].signs == brute.signs


@settings(max_examples=20, deadline=None)
@given(random_scene_dicts())
def test_certify_faces_many_equals_certify_faces_per_problem(data: dict) -> None:
    rows = scene_rows(scene_from_dict(data))
    problems = []
    rng = np.random.default_rng(0)
    for mode in enumerate_cs_modes(rows.N).signs:
        N_c, N_s, T_c = split_rows(rows.N, rows.T, mode, rows.k)
        proj = project_rows(N_c, N_s, T_c)
        points = rng.normal(size=(3, proj.B.shape[1])) @ proj.B.T  # in Null(N_c)
        signs = np.sign(np.round(points @ proj.A.T, 1)).astype(np.int8)  # some wrong on purpose
        space = proj.B if N_c.shape[0] else None
        problems.append((proj.A, signs, points, N_c, space))
    for (A, signs, points, N_c, space), (ok, pts) in zip(
        problems, certify_faces_many(problems), strict=True
    ):
        ok1, pts1 = certify_faces(A, signs, points, A_zero=N_c, space=space)
        assert np.array_equal(ok, ok1)
        np.testing.assert_allclose(pts, pts1, atol=1e-12)


def test_enumerate_ss_all_rejects_a_malformed_cs_mode() -> None:
    rows = scene_rows(scene_from_dict(json.loads(ENV_SCENES.read_text().splitlines()[0])["scene"]))
    n = rows.N.shape[0]
    with pytest.raises(DegenerateGeometryError, match="cs_modes"):
        enumerate_ss_all(rows.N, rows.T, ["0" * n, "x" * n], rows.k)
    with pytest.raises(DegenerateGeometryError, match="cs_modes"):
        enumerate_ss_all(rows.N, rows.T, ["0" * (n + 1)], rows.k)


def _env_scenes() -> list[dict]:
    return [json.loads(line) for line in ENV_SCENES.read_text().splitlines()]


def test_env_scene_counts_unchanged_on_a_few() -> None:
    for record in _env_scenes()[:8]:
        modes = enumerate_modes(scene_from_dict(record["scene"]))
        assert modes.n_cs == record["n_cs"]
        assert {c: len(modes.ss[c]) for c in modes.cs.signs} == record["ss_counts"]


@pytest.mark.slow
def test_env_scenes_hull_equals_brute_force_and_counts_unchanged() -> None:
    """The 100 sampled env scenes: Alg. 1 = brute force; every mode count as at 9f5e831."""
    records = _env_scenes()
    assert len(records) == 100
    assert {r["task"] for r in records} == {"PushBox", "PivotBlock", "PickUpBook", "RetrieveBottle"}
    for record in records:
        scene = scene_from_dict(record["scene"])
        rows = scene_rows(scene)
        hull = enumerate_cs_modes(rows.N, "hull")
        assert hull.signs == enumerate_cs_modes(rows.N, "brute").signs, record["step"]
        modes = enumerate_modes(scene)
        assert modes.n_cs == record["n_cs"]
        assert {c: len(modes.ss[c]) for c in modes.cs.signs} == record["ss_counts"]
