"""Scaling study: enumeration runtime vs number of contacts on generated scenes.

Each method runs on scenes of growing size until one scene takes longer than its time
budget; past that it "gives up" (reported as None), which is where its cost explodes.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import numpy as np

from amp_gym.bench.builders import scaling_scene
from amp_gym.bench.timing import interleaved_samples, median_of
from amp_gym.contact import ContactRows, scene_rows
from amp_gym.modes import enumerate_cs_modes, enumerate_ss_modes

__all__ = ["run_scaling", "SCALING_METHODS"]

#: (label, stage, method) of every curve.
SCALING_METHODS: tuple[tuple[str, str, str], ...] = (
    ("cs hull (Alg. 1)", "cs", "hull"),
    ("cs brute", "cs", "brute"),
    ("ss arrangement (Alg. 3)", "ss", "arrangement"),
    ("ss zonotope (Alg. 2)", "ss", "zonotope"),
    ("ss brute", "ss", "brute"),
)


def run_scaling(
    sizes: Sequence[int],
    kind: str = "corner",
    repeats: int = 3,
    budget_s: float = 5.0,
    seed: int = 0,
    progress: bool = True,
) -> dict[str, list[tuple[int, float | None]]]:
    """Median runtime per method and scene size.

    Args:
        sizes: Numbers of contacts, increasing.
        kind: Generator kind of :func:`~amp_gym.bench.builders.scaling_scene`.
        repeats: Timed rounds per point (median), after one warm-up round; the methods
            are interleaved (:func:`~amp_gym.bench.timing.interleaved_samples`).
        budget_s: A method whose single run exceeds this (wall s) stops for larger sizes.
        seed: Seed of the scene generator (one scene per size).
        progress: Show a tqdm bar.

    Returns:
        Label -> list of (n_contacts, median ms or None once given up).
    """
    from tqdm.auto import tqdm

    out: dict[str, list[tuple[int, float | None]]] = {label: [] for label, _, _ in SCALING_METHODS}
    gave_up: set[str] = set()
    for n in tqdm(sizes, desc=f"scaling ({kind})", disable=not progress):
        rows = scene_rows(scaling_scene(n, np.random.default_rng(seed + n), kind))
        cs_modes = enumerate_cs_modes(rows.N, "hull").signs
        fns = {
            label: partial(_enumerate, rows, cs_modes, stage, method)
            for label, stage, method in SCALING_METHODS
            if label not in gave_up
        }
        samples = interleaved_samples(fns, repeats, budget_ms=1e3 * budget_s)
        for label, _, _ in SCALING_METHODS:
            if label not in samples:
                out[label].append((n, None))
                continue
            out[label].append((n, median_of(samples[label])))
            if max(s.wall_ms for s in samples[label]) > 1e3 * budget_s:
                gave_up.add(label)
    return out


def _enumerate(rows: ContactRows, cs_modes: Sequence[str], stage: str, method: str) -> None:
    """One timed run: the cs-modes, or the ss-modes of every cs-mode, by ``method``."""
    if stage == "cs":
        enumerate_cs_modes(rows.N, method)
    else:
        for m in cs_modes:
            enumerate_ss_modes(rows.N, rows.T, m, rows.k, method)
