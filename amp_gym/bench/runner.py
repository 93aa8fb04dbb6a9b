"""The benchmark of AMP §8.1–8.2: enumeration and autogeneration times per scene.

For every scene it times, side by side in one run with the methods interleaved, the
cs-mode, ss-mode and primitive-library methods (the latter with three LP set-ups,
:func:`amp_columns`), each call with a fresh solver, and says whether the scene took a path
that is not exact by construction (:attr:`BenchRow.non_exact`)
(docs/tooling.md#bench-runner).
"""

from __future__ import annotations

import csv
import json
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

from amp_gym.bench.timing import interleaved_medians_ms, machine_info
from amp_gym.contact import scene_rows
from amp_gym.modes import ContactModes, enumerate_cs_modes, enumerate_modes, enumerate_ss_all
from amp_gym.modes.cs_hull import COMPLETION_STATS
from amp_gym.scene import Scene

__all__ = [
    "BenchRow",
    "BenchConfig",
    "bench_scene",
    "amp_columns",
    "run_benchmark",
    "write_results",
    "format_table",
    "TABLE_COLUMNS",
    "LP_SETUPS",
    "summary",
]


@dataclass(frozen=True)
class BenchConfig:
    """What to run and how often.

    Attributes:
        repeats: Timed rounds per scene (medians are reported).
        brute_max_contacts: Brute force runs only on scenes with at most this many contacts.
        zonotope_max_contacts: The zonotope runs only up to this many contacts.
        amp: Whether to benchmark the primitive library (AMP vs full-mode).
    """

    repeats: int = 5
    brute_max_contacts: int = 8
    zonotope_max_contacts: int = 16
    amp: bool = True


@dataclass
class BenchRow:
    """One scene's measurements; times are medians in milliseconds, None when skipped."""

    scene: str
    n_contacts: int
    dim: int
    n_cs: int
    n_ss_total: int
    cs_hull_ms: float
    cs_brute_ms: float | None
    ss_arrangement_ms: float
    ss_zonotope_ms: float | None
    ss_brute_ms: float | None
    methods_agree: bool
    amp: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    #: Existence LPs and wall time (ms) of Alg. 1's completion search in one hull call.
    completion_lps: int = 0
    completion_ms: float = 0.0
    #: Colouring warnings of the ss arrangement over the scene's cs-modes (one pass).
    colouring_warnings: int = 0

    @property
    def non_exact(self) -> str:
        """Which non-exact paths the scene took (empty when none), e.g. ``"hull+33LP"``."""
        parts = []
        if self.completion_lps:
            parts.append(f"hull+{self.completion_lps}LP")
        if self.colouring_warnings:
            parts.append(f"colour×{self.colouring_warnings}")
        return " ".join(parts)

    def flat(self) -> dict[str, Any]:
        """A flat mapping for CSV (AMP columns prefixed ``amp_``)."""
        out = {k: v for k, v in asdict(self).items() if k not in ("amp", "notes")}
        out.update({f"amp_{k}": v for k, v in self.amp.items()})
        out["non_exact"] = self.non_exact
        out["notes"] = "; ".join(self.notes)
        return out


def _mode_sets(modes: ContactModes) -> dict[str, tuple[str, ...]]:
    return {cs: modes.ss[cs].signs for cs in modes.cs.signs}


def bench_scene(
    name: str,
    scene: Scene,
    config: BenchConfig,
    amp_columns: Callable[[Scene, ContactModes, int], dict[str, Any]] | None = None,
) -> BenchRow:
    """Benchmark one scene.

    Args:
        name: Scene name for the table.
        scene: The scene (its hand contacts are used for the AMP columns).
        config: What to run.
        amp_columns: Measures the primitive library given the enumerated modes; None
            skips the AMP columns.

    Returns:
        The row.
    """
    rows = scene_rows(scene)
    notes: list[str] = []
    n = scene.n_contacts
    run_brute = n <= config.brute_max_contacts
    run_zono = n <= config.zonotope_max_contacts
    if not run_brute:
        notes.append(f"brute skipped (> {config.brute_max_contacts} contacts)")
    if not run_zono:
        notes.append(f"zonotope skipped (> {config.zonotope_max_contacts} contacts)")

    before = COMPLETION_STATS.snapshot()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reference = enumerate_modes(scene, "hull", "arrangement")
    completion = {k: v - before[k] for k, v in COMPLETION_STATS.snapshot().items()}
    colouring = sum(1 for w in caught if "colour" in str(w.message).lower())
    for w in caught:  # pass on what this pass does not account for
        if "colour" not in str(w.message).lower():
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    cs_modes = reference.cs.signs

    def ss_all(method: str) -> Callable[[], Any]:
        return lambda: enumerate_ss_all(rows.N, rows.T, list(cs_modes), rows.k, method)

    cs_fns: dict[str, Callable[[], Any]] = {"hull": lambda: enumerate_cs_modes(rows.N, "hull")}
    ss_fns: dict[str, Callable[[], Any]] = {"arrangement": ss_all("arrangement")}
    if run_brute:
        cs_fns["brute"] = lambda: enumerate_cs_modes(rows.N, "brute")
        ss_fns["brute"] = ss_all("brute")
    if run_zono:
        ss_fns["zonotope"] = ss_all("zonotope")
    # Correctness first: every method run must give the reference's modes.
    agree = True
    for cs_method in cs_fns:
        for ss_method in ss_fns:
            if (cs_method, ss_method) == ("hull", "arrangement"):
                continue
            if cs_method == "brute" and ss_method != "brute":
                continue
            other = enumerate_modes(scene, cs_method, ss_method)
            if _mode_sets(other) != _mode_sets(reference):
                agree = False
                notes.append(f"{cs_method}/{ss_method} disagrees with hull/arrangement")
    with warnings.catch_warnings():
        # counted once, in the reference pass above
        warnings.filterwarnings("ignore", message=".*colour")
        cs_t = interleaved_medians_ms(cs_fns, config.repeats)
        ss_t = interleaved_medians_ms(ss_fns, config.repeats)
    amp = amp_columns(scene, reference, config.repeats) if (config.amp and amp_columns) else {}
    return BenchRow(
        scene=name,
        n_contacts=n,
        dim=scene.dim,
        n_cs=reference.n_cs,
        n_ss_total=reference.n_ss_total,
        cs_hull_ms=cs_t["hull"],
        cs_brute_ms=cs_t.get("brute"),
        ss_arrangement_ms=ss_t["arrangement"],
        ss_zonotope_ms=ss_t.get("zonotope"),
        ss_brute_ms=ss_t.get("brute"),
        methods_agree=agree,
        amp=amp,
        notes=notes,
        completion_lps=int(completion["n_lps"]),
        completion_ms=float(completion["time_ms"]),
        colouring_warnings=colouring,
    )


#: LP set-ups of :func:`amp_columns`: name -> (hot start, certificate bank).
LP_SETUPS: dict[str, tuple[bool, bool]] = {
    "uncached": (False, False),
    "cached": (True, False),
    "bank": (True, True),
}


def amp_columns(scene: Scene, modes: ContactModes, repeats: int) -> dict[str, Any]:
    """Measure the primitive library of a scene (its hand contacts) on enumerated modes.

    Times AMP (Alg. 5) and full-mode (Alg. 4), each with the three LP set-ups of
    :data:`LP_SETUPS` -- ``uncached`` (cold HiGHS per LP), ``cached`` (hot start alone,
    bank off: the paper's cache) and ``bank`` (hot start and certificate bank) --
    interleaved per repeat, every call with a fresh solver (nothing carries over between
    repeats or algorithms); counts LP solves (and, with the bank, how many it answered);
    checks that all six give the same feasible set; and times the whole library
    (enumeration + AMP with the bank, as the envs run it, the solver cache cleared first).

    Args:
        scene: The scene with its hand contacts.
        modes: Its enumerated environment modes (reused by every variant).
        repeats: Timed rounds.

    Returns:
        Columns ``amp_lp_solves``, ``full_lp_solves``, ``{amp,full}_{uncached,cached,
        bank}_ms``, ``{amp,full}_bank_reused`` (LPs the bank answered without HiGHS),
        ``library_ms``, ``n_modes``, ``n_feasible``, ``feasible_agree``.
    """
    from amp_gym.amp import SOLVER_CACHE, amp, contact_dynamics, full_mode, generate_primitives
    from amp_gym.amp.lp import make_solver

    dynamics = contact_dynamics(scene)
    walks = {"amp": amp, "full": full_mode}
    variants = {
        f"{a}_{setup}": (walk, hot, bank)
        for a, walk in walks.items()
        for setup, (hot, bank) in LP_SETUPS.items()
    }

    def run(key: str) -> tuple[Any, Any]:
        walk, hot, bank = variants[key]
        solver = make_solver(dynamics, cache=hot, reuse_certificates=bank)
        return walk(modes, solver), solver

    first = {k: run(k) for k in variants}
    feasible = {k: tuple(f.feasible_modes()) for k, (f, _) in first.items()}
    # the untimed calls of `first` are the warm-up
    times = interleaved_medians_ms({k: partial(run, k) for k in variants}, repeats, warmup=0)

    def library() -> None:
        SOLVER_CACHE.clear()  # a fresh solver, as on a new scene
        generate_primitives(scene, "amp", True, None, cs_method="hull", ss_method="arrangement")

    library_ms = interleaved_medians_ms({"library": library}, repeats)["library"]
    full = first["full_cached"][0]
    return {
        "n_modes": full.n_modes,
        "n_feasible": full.n_feasible,
        "amp_lp_solves": first["amp_cached"][0].lp_solves,
        "full_lp_solves": full.lp_solves,
        **{f"{k}_ms": v for k, v in times.items()},
        "amp_bank_reused": first["amp_bank"][1].n_reused,
        "full_bank_reused": first["full_bank"][1].n_reused,
        "library_ms": library_ms,
        "feasible_agree": len(set(feasible.values())) == 1,
    }


def run_benchmark(
    scenes: Sequence[tuple[str, Scene]],
    config: BenchConfig,
    amp_columns: Callable[[Scene, ContactModes, int], dict[str, Any]] | None = None,
    progress: bool = True,
) -> list[BenchRow]:
    """Benchmark every scene, with a progress bar.

    Args:
        scenes: (name, scene) pairs.
        config: What to run.
        amp_columns: See :func:`bench_scene`.
        progress: Show a tqdm progress bar on stderr.

    Returns:
        One row per scene, in input order.
    """
    from tqdm.auto import tqdm

    out = []
    bar = tqdm(scenes, desc="bench", unit="scene", disable=not progress)
    for name, scene in bar:
        bar.set_postfix_str(name)
        out.append(bench_scene(name, scene, config, amp_columns))
    return out


def _fmt(x: Any) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.3g}" if x < 100 else f"{x:.0f}"
    return str(x)


def format_table(
    rows: Sequence[BenchRow], columns: Sequence[tuple[str, Callable[[BenchRow], Any]]]
) -> str:
    """A Markdown table of the rows.

    Args:
        rows: Benchmark rows.
        columns: (header, getter) pairs.

    Returns:
        The table text.
    """
    head = "| " + " | ".join(h for h, _ in columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_fmt(get(r)) for _, get in columns) + " |" for r in rows]
    return "\n".join([head, rule, *body])


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b == 0 else a / b


#: The printed table: (header, getter) pairs. LP columns (ms, medians): "uncached" a cold
#: HiGHS model per LP, "cached" hot start alone (bank off), "bank" hot start + certificate
#: bank; "non-exact" names the non-exact paths a scene took (see :attr:`BenchRow.non_exact`).
TABLE_COLUMNS: list[tuple[str, Callable[[BenchRow], Any]]] = [
    ("scene", lambda r: r.scene),
    ("contacts", lambda r: r.n_contacts),
    ("n_cs", lambda r: r.n_cs),
    ("n_ss", lambda r: r.n_ss_total),
    ("cs hull ms", lambda r: r.cs_hull_ms),
    ("cs brute ms", lambda r: r.cs_brute_ms),
    ("brute/hull", lambda r: _ratio(r.cs_brute_ms, r.cs_hull_ms)),
    ("ss arr ms", lambda r: r.ss_arrangement_ms),
    ("ss zono ms", lambda r: r.ss_zonotope_ms),
    ("ss brute ms", lambda r: r.ss_brute_ms),
    ("zono/arr", lambda r: _ratio(r.ss_zonotope_ms, r.ss_arrangement_ms)),
    ("LPs full", lambda r: r.amp.get("full_lp_solves")),
    ("LPs AMP", lambda r: r.amp.get("amp_lp_solves")),
    ("full/AMP LPs", lambda r: _ratio(r.amp.get("full_lp_solves"), r.amp.get("amp_lp_solves"))),
    ("full uncached ms", lambda r: r.amp.get("full_uncached_ms")),
    ("full cached ms", lambda r: r.amp.get("full_cached_ms")),
    ("full bank ms", lambda r: r.amp.get("full_bank_ms")),
    (
        "uncached/cached",
        lambda r: _ratio(r.amp.get("full_uncached_ms"), r.amp.get("full_cached_ms")),
    ),
    ("uncached/bank", lambda r: _ratio(r.amp.get("full_uncached_ms"), r.amp.get("full_bank_ms"))),
    ("bank hits", lambda r: r.amp.get("full_bank_reused")),
    ("AMP cached ms", lambda r: r.amp.get("amp_cached_ms")),
    ("AMP bank ms", lambda r: r.amp.get("amp_bank_ms")),
    ("library ms", lambda r: r.amp.get("library_ms")),
    ("non-exact", lambda r: r.non_exact or "–"),
    ("agree", lambda r: r.methods_agree and r.amp.get("feasible_agree", True)),
]


def summary(rows: Sequence[BenchRow]) -> dict[str, float | None]:
    """Medians (and maxima) across scenes of the quantities the paper's claims are about.

    Args:
        rows: Benchmark rows.

    Returns:
        ``cs_hull_ms`` and ``ss_arrangement_ms`` (median and max), the ratios
        brute/hull (>= 8 contacts), zonotope/arrangement, full/AMP LP solves,
        uncached/cached (hot start alone) and uncached/bank (full mode), ``library_ms``,
        and ``non_exact_share`` (fraction of scenes that took a non-exact path) with
        ``non_exact_ms`` (the completion searches' time in one hull call per scene, summed).
    """
    import statistics

    def med(values: list[float | None]) -> float | None:
        vals = [v for v in values if v is not None]
        return statistics.median(vals) if vals else None

    def full_ratio(r: BenchRow, setup: str) -> float | None:
        return _ratio(r.amp.get("full_uncached_ms"), r.amp.get(f"full_{setup}_ms"))

    return {
        "cs_hull_ms_median": med([r.cs_hull_ms for r in rows]),
        "cs_hull_ms_max": max((r.cs_hull_ms for r in rows), default=None),
        "cs_brute_over_hull_median_8plus": med(
            [_ratio(r.cs_brute_ms, r.cs_hull_ms) for r in rows if r.n_contacts >= 8]
        ),
        "ss_arrangement_ms_median": med([r.ss_arrangement_ms for r in rows]),
        "ss_arrangement_ms_max": max((r.ss_arrangement_ms for r in rows), default=None),
        "zonotope_over_arrangement_median": med(
            [_ratio(r.ss_zonotope_ms, r.ss_arrangement_ms) for r in rows]
        ),
        "full_over_amp_lp_solves_median": med(
            [_ratio(r.amp.get("full_lp_solves"), r.amp.get("amp_lp_solves")) for r in rows]
        ),
        "uncached_over_cached_median": med([full_ratio(r, "cached") for r in rows]),
        "uncached_over_bank_median": med([full_ratio(r, "bank") for r in rows]),
        "library_ms_median": med([r.amp.get("library_ms") for r in rows]),
        "non_exact_share": (sum(1 for r in rows if r.non_exact) / len(rows)) if rows else None,
        "non_exact_ms": float(sum(r.completion_ms for r in rows)),
    }


def write_results(
    rows: Sequence[BenchRow], out_dir: str | Path, extra: dict[str, Any] | None = None
) -> None:
    """Write ``bench.json`` (machine header + rows) and ``bench.csv`` into a directory.

    Args:
        rows: Benchmark rows.
        out_dir: Directory (created if missing).
        extra: More header fields (e.g. the command line).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    header = {
        "machine": machine_info(),
        "non_exact_scenes": {r.scene: r.non_exact for r in rows if r.non_exact},
        **(extra or {}),
    }
    payload = {
        **header,
        "summary": summary(rows),
        "rows": [{**asdict(r), "non_exact": r.non_exact} for r in rows],
    }
    (out / "bench.json").write_text(json.dumps(payload, indent=1) + "\n")
    flat = [r.flat() for r in rows]
    keys: list[str] = []
    for f in flat:
        keys.extend(k for k in f if k not in keys)
    with open(out / "bench.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        writer.writerows(flat)
