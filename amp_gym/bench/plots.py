"""Plots of the benchmark: AMP Figs. 13, 14 and 15, and the scaling study (PNG files)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from amp_gym.bench.runner import BenchRow

__all__ = [
    "plot_enumeration_times",
    "plot_mode_counts",
    "plot_autogeneration_times",
    "plot_scaling",
]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")  # headless: no display on the benchmark machines
    import matplotlib.pyplot as plt

    return plt


def _value(row: BenchRow, key: str) -> Any:
    return getattr(row, key) if hasattr(row, key) else row.amp.get(key)


#: (row key, legend label, marker) of each series of a figure.
_Series = tuple[tuple[str, str, str], ...]

#: The figures of :func:`plot_enumeration_times`, :func:`plot_mode_counts` and
#: :func:`plot_autogeneration_times`: name -> (series, y label, title).
_FIGURES: dict[str, tuple[_Series, str, str]] = {
    "enumeration": (
        (
            ("cs_hull_ms", "cs: convex hull (Alg. 1)", "o"),
            ("ss_arrangement_ms", "ss: partial arrangement (Alg. 3)", "s"),
            ("ss_zonotope_ms", "ss: zonotope (Alg. 2)", "^"),
        ),
        "runtime per scene (ms, median)",
        "Contact-mode enumeration (cf. AMP Fig. 13)",
    ),
    "mode_counts": (
        (("n_cs", "cs-modes", "o"), ("n_ss_total", "ss-modes (all cs-modes)", "s")),
        "# modes",
        "Contact-mode counts (cf. AMP Fig. 14)",
    ),
    "autogeneration": (
        (
            ("full_uncached_ms", "full mode, no cache (Alg. 4)", "^"),
            ("full_cached_ms", "full mode, hot start (Alg. 4)", "s"),
            ("full_bank_ms", "full mode, hot start + certificate bank", "D"),
            ("amp_cached_ms", "AMP, hot start (Alg. 5)", "o"),
        ),
        "feasibility time per scene (ms, median)",
        "Autogeneration of primitives (cf. AMP Fig. 15)",
    ),
}


def plot_enumeration_times(rows: Sequence[BenchRow], path: str | Path) -> Path:
    """Fig. 13: enumeration runtime vs number of contacts (log y); returns the path."""
    return _scatter_figure(rows, "enumeration", path)


def plot_mode_counts(rows: Sequence[BenchRow], path: str | Path) -> Path:
    """Fig. 14: numbers of cs-modes and of all ss-modes vs contacts; returns the path."""
    return _scatter_figure(rows, "mode_counts", path)


def plot_autogeneration_times(rows: Sequence[BenchRow], path: str | Path) -> Path:
    """Fig. 15: feasibility time vs contacts: full mode uncached / cached / bank, and AMP.

    "cached" is the hot start alone (the paper's cache), "bank" adds the certificate bank.
    """
    return _scatter_figure(rows, "autogeneration", path)


def plot_scaling(results: dict[str, list[tuple[int, float | None]]], path: str | Path) -> Path:
    """Scaling study: runtime vs contacts per method on generated scenes.

    Args:
        results: Method name -> (n_contacts, median ms or None when it gave up).
        path: PNG file to write.

    Returns:
        The path written.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, pts in results.items():
        pts = [(n, t) for n, t in pts if t is not None]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=name)
    return _finish(fig, ax, "runtime (ms, median)", "Scaling on generated scenes", path)


def _scatter_figure(rows: Sequence[BenchRow], figure: str, path: str | Path) -> Path:
    """One log-y scatter of row quantities against the number of contacts.

    Args:
        rows: Benchmark rows.
        figure: A key of :data:`_FIGURES`; a series' missing values are skipped.
        path: PNG file to write.
    """
    series, ylabel, title = _FIGURES[figure]
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label, marker in series:
        pts = [(r.n_contacts, _value(r, key)) for r in rows]
        pts = [(n, t) for n, t in pts if t is not None]
        if pts:
            ax.scatter(
                [p[0] for p in pts], [p[1] for p in pts], label=label, marker=marker, alpha=0.8
            )
    return _finish(fig, ax, ylabel, title, path)


def _finish(fig: Any, ax: Any, ylabel: str, title: str, path: str | Path) -> Path:
    """Log y axis, labels, grid and legend; write the PNG and close the figure."""
    ax.set_yscale("log")
    ax.set_xlabel("# contacts")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
