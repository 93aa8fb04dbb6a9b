"""Scaling study: enumeration runtime vs number of contacts on generated scenes.

Each method runs on scenes of growing size until one scene takes longer than its time
budget; past that it "gives up" (reported as None), which is where its cost explodes.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from amp_gym.bench.builders import scaling_scene
from amp_gym.contact import scene_rows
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
        repeats: Timed runs per point (median).
        budget_s: A method whose single run exceeds this stops for larger sizes.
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
        for label, stage, method in SCALING_METHODS:
            if label in gave_up:
                out[label].append((n, None))
                continue

            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                if stage == "cs":
                    enumerate_cs_modes(rows.N, method)
                else:
                    for m in cs_modes:
                        enumerate_ss_modes(rows.N, rows.T, m, rows.k, method)
                times.append(time.perf_counter() - t0)
                if times[-1] > budget_s:
                    gave_up.add(label)
                    break
            out[label].append((n, 1e3 * float(np.median(times))))
    return out
