"""Benchmark of ss-mode enumeration: partial hyperplane arrangement (AMP Alg. 3) vs the others.

For each scene, the time to enumerate the ss-modes of *all* its cs-modes (the cs-modes are
computed once beforehand and not timed), median over repeated rounds, per method side by
side, with each method's ratio to the arrangement and whether its modes (signs and ranks)
agree with the arrangement's at every cs-mode. Methods run interleaved, round by round,
so they share the machine's load; garbage collection is off while timing (as ``timeit``).
Scenes: every reference scene of ``../shared/cases`` (beside the repo); ``--extra`` adds
larger ones (a box in a three-wall corner with 2–4 contacts per wall), where the brute
force runs only up to ``--brute-max-contacts`` contacts.

Then it checks the targets of issue 3 on the reference scenes: arrangement median at most
10 ms per scene and every scene at most 63 ms (the paper's range, AMP §8.1).

Methods are the entries of :data:`METHODS` (name -> ss enumerator with the signature of
``enumerate_ss_modes``); the first is the reference column: the arrangement, the zonotope
(Alg. 2, the paper's baseline) and the brute force. To add one, add an entry.

Usage::

    python bench/bench_ss.py [--repeats 50] [--brute-repeats 3] [--extra] [--clock process]
"""

from __future__ import annotations

import argparse
import gc
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from amp_gym.contact import scene_rows
from amp_gym.modes.brute import enumerate_cs_brute, enumerate_ss_brute
from amp_gym.modes.lattice import Lattice
from amp_gym.modes.ss_arrangement import enumerate_ss_arrangement
from amp_gym.modes.ss_zonotope import enumerate_ss_zonotope
from amp_gym.scene import Scene, load_scene, scene_from_dict

REPO = Path(__file__).resolve().parents[1]
SHARED_CASES = REPO.parent / "shared" / "cases"

#: Targets of issue 3 (reference scenes, arrangement).
TARGET_MEDIAN_MS = 10.0
TARGET_MAX_MS = 63.0

SsMethod = Callable[[Any, Any, str, int], Lattice]

#: name -> ss enumerator ``f(N, T, cs_mode, k) -> Lattice``; the first is the reference.
METHODS: dict[str, SsMethod] = {
    "arrangement": enumerate_ss_arrangement,
    "zonotope": enumerate_ss_zonotope,
    "brute": enumerate_ss_brute,
}
#: Methods that are slow (exponential, or the full arrangement built by Minkowski sums):
#: fewer repeats, and skipped past ``--brute-max-contacts``.
SLOW_METHODS = {"zonotope", "brute"}


# --------------------------------------------------------------------------- scenes


def box_in_corner(per_wall: int) -> dict[str, Any]:
    """A unit cube against the floor and two walls, ``per_wall`` face corners on each."""
    corners = [(-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)][:per_wall]
    contacts = []
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        for s1, s2 in corners:
            p = [0.0, 0.0, 0.0]
            p[axis], p[others[0]], p[others[1]] = -0.5, s1, s2
            n = [0.0, 0.0, 0.0]
            n[axis] = 1.0
            contacts.append({"point": p, "normal": n})
    return {"name": f"box_corner_{per_wall}x3", "dim": 3, "contacts": contacts}


def scenes(extra: bool) -> list[tuple[str, Scene, bool]]:
    """``(name, scene, is_reference)``: the reference scenes, then (``extra``) larger ones."""
    out = [(p.stem, load_scene(p), True) for p in sorted(SHARED_CASES.glob("*.json"))]
    if extra:
        out += [(d["name"], scene_from_dict(d), False) for d in map(box_in_corner, (2, 3, 4))]
    return out


# --------------------------------------------------------------------------- timing


def _modes(lattices: Sequence[Lattice]) -> list[dict[str, int]]:
    return [dict(zip(lat.signs, lat.ranks.tolist(), strict=True)) for lat in lattices]


def _whole_scene(
    f: SsMethod, N: Any, T: Any, k: int, cs_modes: Sequence[str]
) -> Callable[[], list[Lattice]]:
    """The call that enumerates the ss-modes of every cs-mode of one scene with f."""
    return lambda: [f(N, T, m, k) for m in cs_modes]


def time_methods(
    calls: dict[str, Callable[[], Any]],
    repeats: int,
    slow_repeats: int,
    clock: Callable[[], float],
) -> dict[str, float]:
    """Median time (ms) of each call, interleaved round by round.

    Each of ``slow_repeats`` rounds times every slow method once and every other method
    ``repeats / slow_repeats`` times (at least once). Every call runs once untimed first.

    Args:
        calls: Method name -> zero-argument call (the enumeration of one whole scene).
        repeats: Timed calls of each fast method.
        slow_repeats: Timed calls of each slow method (and the number of rounds).
        clock: ``time.perf_counter`` (wall) or ``time.process_time`` (CPU of this process).

    Returns:
        Method name -> median milliseconds.
    """
    for call in calls.values():
        call()
    rounds = max(1, slow_repeats if any(n in SLOW_METHODS for n in calls) else repeats)
    per_round = max(1, repeats // rounds)
    samples: dict[str, list[float]] = {name: [] for name in calls}
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(rounds):
            for name, call in calls.items():
                for _ in range(1 if name in SLOW_METHODS else per_round):
                    t0 = clock()
                    call()
                    samples[name].append(1e3 * (clock() - t0))
    finally:
        if enabled:
            gc.enable()
    return {name: statistics.median(v) for name, v in samples.items()}


# --------------------------------------------------------------------------- main


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print the table; exit status 1 when a target is missed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50, help="timed calls per fast method")
    parser.add_argument("--brute-repeats", type=int, default=3, help="timed brute-force calls")
    parser.add_argument("--extra", action="store_true", help="add larger scenes")
    parser.add_argument(
        "--brute-max-contacts", type=int, default=6, help="skip slow methods past this size"
    )
    parser.add_argument(
        "--clock",
        choices=("wall", "process"),
        default="wall",
        help="wall time (perf_counter) or this process's CPU time (for a loaded machine)",
    )
    args = parser.parse_args(argv)
    clock = time.perf_counter if args.clock == "wall" else time.process_time

    names = list(METHODS)
    ref = names[0]
    head = f"{'scene':<24} {'n':>3} {'n_cs':>5} {'n_ss':>6}"
    for name in names:
        head += f" {name + ' ms':>15}"
    for name in names[1:]:
        head += f" {name + '/' + ref:>18}"
    head += "  same"
    print(f"ss-mode enumeration, median {args.clock} time over all cs-modes of a scene")
    print(head)
    print("-" * len(head))
    ref_ms: list[float] = []
    all_same = True
    for scene_name, scene, is_reference in scenes(args.extra):
        rows = scene_rows(scene)
        N, T, k = rows.N, rows.T, rows.k
        cs_modes = list(enumerate_cs_brute(N).signs) if scene.n_contacts else [""]
        run = {
            name: _whole_scene(f, N, T, k, cs_modes)
            for name, f in METHODS.items()
            if name not in SLOW_METHODS or scene.n_contacts <= args.brute_max_contacts
        }
        results = {name: _modes(call()) for name, call in run.items()}
        same = all(r == results[ref] for r in results.values())
        all_same &= same
        ms = time_methods(run, args.repeats, args.brute_repeats, clock)
        n_ss = sum(len(m) for m in results[ref])
        line = f"{scene_name:<24} {scene.n_contacts:>3} {len(cs_modes):>5} {n_ss:>6}"
        for name in names:
            line += f" {ms[name]:>15.2f}" if name in ms else f" {'skipped':>15}"
        for name in names[1:]:
            line += f" {ms[name] / ms[ref]:>17.1f}x" if name in ms else f" {'':>18}"
        line += f"  {'yes' if same else 'NO'}"
        print(line)
        if is_reference:
            ref_ms.append(ms[ref])
    print()
    ok = all_same
    if ref_ms:
        med, worst = statistics.median(ref_ms), max(ref_ms)
        hit_med, hit_max = med <= TARGET_MEDIAN_MS, worst <= TARGET_MAX_MS
        ok &= hit_med and hit_max
        print(
            f"{ref} over {len(ref_ms)} reference scenes: median {med:.2f} ms "
            f"(target <= {TARGET_MEDIAN_MS:.0f} ms): {'met' if hit_med else 'MISSED'}; "
            f"slowest {worst:.2f} ms (target <= {TARGET_MAX_MS:.0f} ms): "
            f"{'met' if hit_max else 'MISSED'}"
        )
    else:
        print(f"no reference scenes in {SHARED_CASES}")
    if not all_same:
        print("methods disagree on some scene")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
