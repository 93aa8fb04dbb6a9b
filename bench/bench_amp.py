"""Benchmark of the primitive library: AMP (Alg. 5) against full mode (Alg. 4), cached or not.

Scenes: every reference scene of ``../shared/cases`` (beside the repo), each with one and
with two fingertips placed here (sticking, some with ``max_normal_force``). For each, the
environment modes are enumerated once, then, timed in alternation round by round so all
variants see the same machine load (garbage collection off while timing):

- the lattice walk (Problem 7.1 built and solved for every mode the walk visits) of AMP
  and of full mode, each with the cached solver (hot start + certificate reuse), the
  cached solver with hot start only (``reuse_certificates=False``), and the uncached
  solver (a fresh HiGHS model per LP);
- the whole library, ``generate_primitives`` from the scene file's contents: enumeration
  with the chosen methods + AMP, cached.

Every variant must give the same feasible set (checked). Printed: one row per scene with
LP solves and median times, then the medians over scenes of the ratios, against the
targets of issue 4: AMP >= 3x fewer LP solves than full mode, cached >= 3x faster than
uncached, whole library <= 20 ms.

Usage::

    python bench/bench_amp.py [--repeats 7] [--cs-method hull] [--ss-method arrangement]
    python bench/bench_amp.py --cs-method brute --ss-method brute
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from amp_gym.amp import amp, contact_dynamics, full_mode, generate_primitives, make_solver
from amp_gym.modes import enumerate_modes
from amp_gym.scene import Scene, scene_from_dict

REPO = Path(__file__).resolve().parents[1]
SHARED_CASES = REPO.parent / "shared" / "cases"

#: Targets of issue 4.
TARGET_LP_RATIO = 3.0
TARGET_CACHE_SPEEDUP = 3.0
TARGET_LIBRARY_MS = 20.0

# Fingertips on the objects of the shared scenes (unit cube / prism / square around the
# origin unless said otherwise): one set of one fingertip and one of two per scene.
_TOP = {"point": [0.0, 0.0, 0.5], "normal": [0, 0, -1], "mu": 0.8}
_SQUEEZE = [
    {"point": [0.5, 0.0, 0.0], "normal": [-1, 0, 0], "mu": 0.5, "max_normal_force": 30.0},
    {"point": [-0.5, 0.0, 0.0], "normal": [1, 0, 0], "mu": 0.5, "max_normal_force": 30.0},
]
HANDS: dict[str, list[list[dict[str, Any]]]] = {
    "block_ground_wall_2d": [
        [{"point": [0.5, 0.0], "normal": [-1, 0], "mu": 0.8}],
        [
            {"point": [0.0, 0.5], "normal": [0, -1], "mu": 0.6, "max_normal_force": 20.0},
            {"point": [0.5, 0.2], "normal": [-1, 0], "mu": 0.3},
        ],
    ],
    "single_contact_tilted": [
        [{"point": [-0.1, 0.2, -0.3], "normal": [-0.3, -0.2, -1.0], "mu": 0.7}],
        [
            {"point": [-0.1, 0.2, -0.3], "normal": [-0.3, -0.2, -1.0], "mu": 0.7},
            {"point": [0.6, -0.2, 0.3], "normal": [-1.0, 0.0, 0.0], "mu": 0.5},
        ],
    ],
    # the box is against a wall at x = -0.5 (no floor): press it against the wall, or
    # squeeze it from +x and from above
    "box_against_wall": [
        [{"point": [0.5, 0.0, 0.0], "normal": [-1, 0, 0], "mu": 0.8}],
        [
            {"point": [0.5, 0.0, 0.2], "normal": [-1, 0, 0], "mu": 0.8},
            {"point": [0.0, 0.0, 0.5], "normal": [0, 0, -1], "mu": 0.5, "max_normal_force": 20.0},
        ],
    ],
    # a thin box (z in [-0.05, 0.05]) rotated 30° about z around (0.3, -0.1)
    "box_on_table_rotated": [
        [{"point": [0.3, -0.1, 0.05], "normal": [0, 0, -1], "mu": 0.8}],
        [
            {"point": [0.3, -0.1, 0.05], "normal": [0, 0, -1], "mu": 0.8},
            {"point": [0.05, -0.24, 0.0], "normal": [0.866, 0.5, 0.0], "mu": 0.4},
        ],
    ],
    "triangle_on_table": [
        [{"point": [0.0, 0.0, 0.25], "normal": [0, 0, -1], "mu": 0.8}],
        [
            {"point": [0.0, 0.0, 0.25], "normal": [0, 0, -1], "mu": 0.8},
            {"point": [-0.25, 0.0, 0.0], "normal": [1, 0, 0], "mu": 0.4},
        ],
    ],
}
DEFAULT_HANDS = [[_TOP], _SQUEEZE]
# centre of mass where the scene file's default (the origin) is not over the object
COM = {"box_on_table_rotated": [0.3, -0.1, 0.0]}


def bench_scenes() -> list[tuple[str, dict[str, Any]]]:
    """(label, scene mapping) for every shared scene with each of its fingertip sets."""
    out = []
    for path in sorted(SHARED_CASES.glob("*.json")):
        data = json.loads(path.read_text())
        name = path.stem
        for hands in HANDS.get(name, DEFAULT_HANDS):
            scene = dict(data, hand_contacts=hands)
            if name in COM:
                scene["com"] = COM[name]
            out.append((f"{name} ({len(hands)}h)", scene))
    return out


def walk_variants(scene: Scene, modes: Any) -> dict[str, Callable[[], Any]]:
    """The lattice walks to time: (algorithm, solver set-up) -> a call returning flags.

    ``cold``: a new cached solver per walk (Problem 7.1 and the HiGHS model built, first
    LP solved cold, then hot starts and certificate reuse); ``warm``: one cached solver
    kept across walks (what ``generate_primitives`` does through ``SOLVER_CACHE``);
    ``hot``: a new cached solver per walk, hot starts only (no certificate reuse);
    ``uncached``: a fresh HiGHS model per LP (the paper's "no cache").
    """

    def fresh(walk: Callable[..., Any], cache: bool, reuse: bool) -> Callable[[], Any]:
        return lambda: walk(modes, make_solver(contact_dynamics(scene), cache, reuse))

    def kept(walk: Callable[..., Any]) -> Callable[[], Any]:
        solver = make_solver(contact_dynamics(scene), True, True)
        return lambda: walk(modes, solver)

    out: dict[str, Callable[[], Any]] = {}
    for name, walk in (("amp", amp), ("full", full_mode)):
        out[f"{name}_warm"] = kept(walk)
        out[f"{name}_cold"] = fresh(walk, True, True)
        out[f"{name}_hot"] = fresh(walk, True, False)
        out[f"{name}_uncached"] = fresh(walk, False, False)
    return out


def interleaved_medians_ms(calls: dict[str, Callable[[], Any]], repeats: int) -> dict[str, float]:
    """Median wall time (ms) of each call, one call of each per round (same load for all)."""
    for call in calls.values():
        call()
    times: dict[str, list[float]] = {name: [] for name in calls}
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for name, call in calls.items():
                t0 = time.perf_counter()
                call()
                times[name].append(1e3 * (time.perf_counter() - t0))
    finally:
        if enabled:
            gc.enable()
    return {name: statistics.median(ts) for name, ts in times.items()}


def bench_one(label: str, data: dict[str, Any], args: argparse.Namespace) -> dict[str, Any]:
    """One table row: LP counts, median times and their ratios for one scene."""
    scene = scene_from_dict(data)
    modes = enumerate_modes(scene, cs_method=args.cs_method, ss_method=args.ss_method)
    variants = walk_variants(scene, modes)
    results = {name: call() for name, call in variants.items()}
    feasible = results["full_uncached"].feasible_modes()
    for name, r in results.items():
        if r.feasible_modes() != feasible:
            raise SystemExit(f"{label}: {name} disagrees with full mode uncached")

    def library() -> Any:
        return generate_primitives(
            scene, "amp", True, cs_method=args.cs_method, ss_method=args.ss_method
        )

    if library().feasible_modes() != feasible:
        raise SystemExit(f"{label}: the whole library disagrees with full mode uncached")

    def enumeration() -> Any:
        return enumerate_modes(scene, cs_method=args.cs_method, ss_method=args.ss_method)

    t = interleaved_medians_ms(
        {**variants, "library": library, "enumeration": enumeration}, args.repeats
    )
    row: dict[str, Any] = {
        "scene": label,
        "n_modes": modes.n_ss_total,
        "n_feasible": len(feasible),
        "lp_amp": results["amp_cold"].lp_solves,
        "lp_full": results["full_cold"].lp_solves,
        "lp_ratio": results["full_cold"].lp_solves / results["amp_cold"].lp_solves,
        **{f"ms_{k}": v for k, v in t.items()},
    }
    for name in ("amp", "full"):
        for kind in ("warm", "cold", "hot"):
            row[f"x_{name}_{kind}"] = t[f"{name}_uncached"] / t[f"{name}_{kind}"]
    row["x_amp_vs_full"] = t["full_warm"] / t["amp_warm"]
    return row


COLUMNS = [
    ("scene", "scene", "{}"),
    ("modes", "n_modes", "{}"),
    ("feas", "n_feasible", "{}"),
    ("LP amp", "lp_amp", "{}"),
    ("LP full", "lp_full", "{}"),
    ("LP x", "lp_ratio", "{:.1f}"),
    ("amp warm", "ms_amp_warm", "{:.2f}"),
    ("cold", "ms_amp_cold", "{:.2f}"),
    ("hot", "ms_amp_hot", "{:.2f}"),
    ("unc", "ms_amp_uncached", "{:.2f}"),
    ("x warm", "x_amp_warm", "{:.1f}"),
    ("x cold", "x_amp_cold", "{:.1f}"),
    ("x hot", "x_amp_hot", "{:.1f}"),
    ("full warm", "ms_full_warm", "{:.2f}"),
    ("cold", "ms_full_cold", "{:.2f}"),
    ("hot", "ms_full_hot", "{:.2f}"),
    ("unc", "ms_full_uncached", "{:.2f}"),
    ("x warm", "x_full_warm", "{:.1f}"),
    ("x cold", "x_full_cold", "{:.1f}"),
    ("x hot", "x_full_hot", "{:.1f}"),
    ("enum", "ms_enumeration", "{:.1f}"),
    ("library", "ms_library", "{:.1f}"),
]


def format_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a plain-text table (first column left-aligned)."""
    cells = [[h for h, _, _ in COLUMNS]]
    cells += [[fmt.format(row[key]) for _, key, fmt in COLUMNS] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(COLUMNS))]
    lines = [
        " | ".join(
            c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths, strict=True))
        )
        for r in cells
    ]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table and the summary against the targets."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed rounds (medians)")
    parser.add_argument("--cs-method", default="hull")
    parser.add_argument("--ss-method", default="arrangement")
    parser.add_argument("--json", help="also write the rows to this file")
    args = parser.parse_args(argv)
    scenes = bench_scenes()
    if not scenes:
        print(f"no scenes in {SHARED_CASES}", file=sys.stderr)
        return 2
    rows = [bench_one(label, data, args) for label, data in scenes]
    methods = f"cs {args.cs_method}, ss {args.ss_method}"
    print(f"enumeration: {methods}; {args.repeats} rounds, medians (ms)")
    print(
        "walk ms: warm = cached solver kept across calls, cold = new cached solver, hot = new"
        " solver with hot starts only, unc = uncached; x = uncached / that"
    )
    print(format_table(rows))

    def med(key: str) -> float:
        return float(np.median([r[key] for r in rows]))

    print()
    summary = [
        ("AMP vs full: LP solves, median ratio", med("lp_ratio"), TARGET_LP_RATIO, ">="),
        (
            "AMP uncached / cached, warm (solver kept)",
            med("x_amp_warm"),
            TARGET_CACHE_SPEEDUP,
            ">=",
        ),
        ("AMP uncached / cached, cold (new solver)", med("x_amp_cold"), TARGET_CACHE_SPEEDUP, ">="),
        (
            "AMP uncached / hot start only (new solver)",
            med("x_amp_hot"),
            TARGET_CACHE_SPEEDUP,
            ">=",
        ),
        ("full uncached / cached, warm", med("x_full_warm"), TARGET_CACHE_SPEEDUP, ">="),
        ("full uncached / cached, cold", med("x_full_cold"), TARGET_CACHE_SPEEDUP, ">="),
        ("full uncached / hot start only", med("x_full_hot"), TARGET_CACHE_SPEEDUP, ">="),
        ("full / AMP time, both cached warm", med("x_amp_vs_full"), None, ""),
        ("LP walk only, AMP cached warm: median ms", med("ms_amp_warm"), TARGET_LIBRARY_MS, "<="),
        ("LP walk only, AMP cached cold: median ms", med("ms_amp_cold"), TARGET_LIBRARY_MS, "<="),
        ("enumeration only: median ms", med("ms_enumeration"), None, ""),
        (
            "whole library (enumeration + AMP): median ms",
            med("ms_library"),
            TARGET_LIBRARY_MS,
            "<=",
        ),
    ]
    for text, value, target, op in summary:
        if target is None:
            print(f"{text:46s} {value:8.2f}")
            continue
        ok = value >= target if op == ">=" else value <= target
        print(f"{text:46s} {value:8.2f}   target {op} {target:g}: {'met' if ok else 'NOT met'}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
