"""Benchmark of cs-mode enumeration: polar convex hull (AMP Alg. 1) against brute force.

Prints, per scene, the median wall time of ``enumerate_cs_hull`` and of the brute-force
oracle ``enumerate_cs_brute`` on the scene's length-scaled normal rows, their ratio, and
whether both found the same modes. Scenes: every reference scene of ``../shared/cases``
(beside the repo) and a few larger ones built here (a box in a three-wall corner with
2–4 contacts per wall, the same corner rotated, a box between two walls on a floor, a box
on a table with its corners and edge midpoints). Then checks the targets of issue 2:
median hull time under 1 ms over the reference scenes, and hull at least 10x faster than
brute force on every scene with 8 or more contacts.

Usage::

    python bench/bench_cs.py [--repeats 100] [--brute-repeats 10]
"""

from __future__ import annotations

import argparse
import gc
import itertools
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from amp_gym.contact import scene_rows
from amp_gym.modes.brute import enumerate_cs_brute
from amp_gym.modes.cs_hull import enumerate_cs_hull
from amp_gym.scene import Scene, load_scene, scene_from_dict

REPO = Path(__file__).resolve().parents[1]
SHARED_CASES = REPO.parent / "shared" / "cases"

#: Targets of issue 2.
TARGET_MEDIAN_MS = 1.0
TARGET_SPEEDUP = 10.0
LARGE_SCENE = 8  # contacts


def interleaved_medians_ms(
    hull: Callable[[], Any], brute: Callable[[], Any], repeats: int, brute_repeats: int
) -> tuple[float, float]:
    """Median wall times (ms) of two calls, timed in alternation so both see the same load.

    Each of ``brute_repeats`` rounds times ``brute`` once and ``hull`` about
    ``repeats / brute_repeats`` times; garbage collection is off while timing (as timeit
    does), and both run once untimed first.
    """
    hull()
    brute()
    per_round = max(1, repeats // brute_repeats)
    t_hull: list[float] = []
    t_brute: list[float] = []
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(brute_repeats):
            for _ in range(per_round):
                t0 = time.perf_counter()
                hull()
                t_hull.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            brute()
            t_brute.append(time.perf_counter() - t0)
    finally:
        if enabled:
            gc.enable()
    return 1e3 * statistics.median(t_hull), 1e3 * statistics.median(t_brute)


# --------------------------------------------------------------------------- scenes


def box_in_corner(per_wall: int, rotation: np.ndarray | None = None) -> dict[str, Any]:
    """A unit cube against the floor and two walls, ``per_wall`` face corners on each."""
    R = np.eye(3) if rotation is None else rotation
    contacts = []
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        for s1, s2 in list(itertools.product((-0.5, 0.5), repeat=2))[:per_wall]:
            p = np.zeros(3)
            p[axis], p[others[0]], p[others[1]] = -0.5, s1, s2
            n = np.zeros(3)
            n[axis] = 1.0
            contacts.append({"point": (R @ p).tolist(), "normal": (R @ n).tolist()})
    name = f"box_corner_{per_wall}x3" + ("_rotated" if rotation is not None else "")
    return {"name": name, "dim": 3, "contacts": contacts}


def box_faces(
    name: str, faces: Sequence[tuple[int, int]], midpoints: bool = False
) -> dict[str, Any]:
    """A unit cube with contacts at the corners (and edge midpoints) of the given faces."""
    grid = (-0.5, 0.0, 0.5) if midpoints else (-0.5, 0.5)
    contacts = []
    for axis, side in faces:
        for u, w in itertools.product(grid, repeat=2):
            if midpoints and u == 0.0 and w == 0.0:
                continue  # corners and edge midpoints only
            p = [u, w]
            p.insert(axis, 0.5 * side)
            n = [0.0, 0.0, 0.0]
            n[axis] = -float(side)
            contacts.append({"point": p, "normal": n})
    return {"name": name, "dim": 3, "contacts": contacts}


def rotation(axis: Sequence[float], angle: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def scenes() -> list[tuple[str, Scene]]:
    """The reference scenes, then the larger ones built here."""
    out = [(p.stem, load_scene(p)) for p in sorted(SHARED_CASES.glob("*.json"))]
    built = [
        box_in_corner(2),
        box_in_corner(3),
        box_in_corner(4),
        box_in_corner(4, rotation([1.0, 2.0, 3.0], 0.7)),
        box_faces("box_between_walls_on_floor", [(0, -1), (0, 1), (2, -1)]),
        box_faces("box_on_table_8", [(2, -1)], midpoints=True),
    ]
    out += [(d["name"], scene_from_dict(d)) for d in built]
    return out


# --------------------------------------------------------------------------- main


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print the table; exit status 1 when a target is missed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=100, help="timed hull calls per scene")
    parser.add_argument("--brute-repeats", type=int, default=10, help="timed brute calls per scene")
    args = parser.parse_args(argv)

    header = (
        f"{'scene':<30} {'n':>3} {'n_cs':>5} {'hull ms':>9} {'brute ms':>10} {'ratio':>7}  same"
    )
    print(header)
    print("-" * len(header))
    shared_ms, large_ratios = [], []
    all_same = True
    for name, scene in scenes():
        N = scene_rows(scene).N
        hull, brute = enumerate_cs_hull(N), enumerate_cs_brute(N)
        same = dict(zip(hull.signs, hull.ranks.tolist(), strict=True)) == dict(
            zip(brute.signs, brute.ranks.tolist(), strict=True)
        )
        all_same &= same
        t_hull, t_brute = interleaved_medians_ms(
            lambda N=N: enumerate_cs_hull(N),
            lambda N=N: enumerate_cs_brute(N),
            args.repeats,
            args.brute_repeats,
        )
        ratio = t_brute / t_hull
        if (SHARED_CASES / f"{name}.json").exists():
            shared_ms.append(t_hull)
        if scene.n_contacts >= LARGE_SCENE:
            large_ratios.append(ratio)
        print(
            f"{name:<30} {scene.n_contacts:>3} {len(hull):>5} {t_hull:>9.3f} {t_brute:>10.3f} "
            f"{ratio:>6.1f}x  {'yes' if same else 'NO'}"
        )
    print()
    ok = all_same
    if shared_ms:
        med = statistics.median(shared_ms)
        hit = med < TARGET_MEDIAN_MS
        ok &= hit
        print(
            f"median hull time over {len(shared_ms)} reference scenes: {med:.3f} ms "
            f"(target < {TARGET_MEDIAN_MS} ms): {'met' if hit else 'MISSED'}"
        )
    else:
        print(f"no reference scenes in {SHARED_CASES}")
    if large_ratios:
        worst = min(large_ratios)
        hit = worst >= TARGET_SPEEDUP
        ok &= hit
        print(
            f"smallest speed-up on {len(large_ratios)} scenes with >= {LARGE_SCENE} contacts: "
            f"{worst:.1f}x (target >= {TARGET_SPEEDUP:.0f}x): {'met' if hit else 'MISSED'}"
        )
    if not all_same:
        print("hull and brute force disagree on some scene")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
