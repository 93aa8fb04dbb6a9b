"""The figures of docs/results.md, drawn from the records of :mod:`agents.harness`.

:mod:`agents.report` writes the markdown and calls these; nothing here runs an env.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from agents import experiments as ex
from agents.experiments import Cell, task_name

__all__ = ["plot_comparison", "plot_learning_curves", "plot_robustness"]


def plot_learning_curves(train: Sequence[Cell], records: Mapping[str, Mapping[str, Any]],
                         path: Path) -> None:  # fmt: skip
    """Success vs env steps and vs wall-clock, one row per task, one line per training seed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(dict.fromkeys(c.env_id for c in train))
    fig, axes = plt.subplots(len(tasks), 2, figsize=(9, 2.8 * len(tasks)), squeeze=False)
    for row, t in zip(axes, tasks, strict=True):
        for i, c in enumerate(x for x in train if x.env_id == t):
            ev = records[c.name]["result"]["eval_curve"]
            _plot_curve(row, ev, f"C{i}", f"seed {c.train_seed}", marker="o", ms=3)
        _curve_axes(row, task_name(t))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_comparison(summary: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Success vs env steps and vs wall-clock, one row per task, one colour per action space.

    Args:
        summary: :func:`agents.report.comparison_summary` (each run's periodic-evaluation
            curve: ``timesteps``, ``success``, ``wall_s``); one thin line per training seed.
        path: The PNG.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(summary), 2, figsize=(9, 2.8 * len(summary)), squeeze=False)
    for row, t in zip(axes, summary, strict=True):
        for i, (space, sp) in enumerate(t["spaces"].items()):
            for j, run in enumerate(sp["runs"]):
                label = f"{space} ({sp['algo']})" if j == 0 else None
                _plot_curve(row, run["curve"], f"C{i}", label, lw=1)
        _curve_axes(row, t["task"])
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_robustness(summary: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Grouped bars: one panel per variant, one group per world, one bar per agent (95% CI)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"fixed plan": "tab:red", "greedy": "tab:blue", "search": "tab:green"}
    n_cols = min(3, len(summary))
    n_rows = -(-len(summary) // n_cols)
    fig, axes = plt.subplots(
        n_rows, n_cols, figsize=(4.2 * n_cols, 3.4 * n_rows + 0.6), sharey=True, squeeze=False
    )
    flat = list(axes.flat)
    for ax in flat[len(summary) :]:
        ax.set_visible(False)
    handles: dict[str, Any] = {}
    for ax, v in zip(flat, summary, strict=False):
        worlds = list(dict.fromkeys(row["world"] for row in v["rows"]))
        agents = list(colors)
        width = 0.8 / len(agents)
        for i, world in enumerate(worlds):
            for row in (r for r in v["rows"] if r["world"] == world):
                if world == "nominal":  # one bar: the search that made the plan
                    label, x = "nominal plan", float(i)
                else:
                    label = row["agent"]
                    x = i + (agents.index(label) - (len(agents) - 1) / 2) * width
                k, n = row["n_successes"], row["n_episodes"]
                rate = k / n
                lo, hi = row["success_ci95"]
                bar = ax.bar(x, rate, width, color=colors.get(label, "tab:gray"))
                handles.setdefault(label, bar)
                ax.errorbar(x, rate, yerr=[[max(rate - lo, 0.0)], [max(hi - rate, 0.0)]],
                            color="k", capsize=2, lw=0.8)  # fmt: skip
                ax.text(x, 1.02, f"{k}", ha="center", va="bottom", fontsize=6)
        ax.set_xticks(range(len(worlds)))
        ax.set_xticklabels([_wrap(w) for w in worlds], fontsize=7)
        ax.set_title(f"{v['variant']} ({v['figure']})", fontsize=9)
        ax.set_ylim(0, 1.12)
    for row_axes in axes:
        row_axes[0].set_ylabel(f"success of {summary[0]['rows'][0]['n_episodes']} seeds")
    labels = [g for g in ("nominal plan", *colors) if g in handles]
    fig.legend([handles[g] for g in labels], labels, loc="lower center", ncol=len(labels),
               fontsize=8, frameon=False)  # fmt: skip
    fig.suptitle("Robustness (AMP Figs. 18–20): success with 95% Wilson intervals "
                 "(count of successes above each bar)", fontsize=9)  # fmt: skip
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _plot_curve(row: Any, ev: Mapping[str, Sequence[Any]], color: str, label: str | None,
                **style: Any) -> None:  # fmt: skip
    """One periodic-evaluation curve on a (vs env steps, vs wall-clock minutes) pair of axes."""
    row[0].plot(ev["timesteps"], ev["success"], color=color, label=label, **style)
    walls = [w / 60 if w is not None else float("nan") for w in ev["wall_s"]]
    row[1].plot(walls, ev["success"], color=color, **style)


def _curve_axes(row: Any, task: str) -> None:
    """Labels, limits and the success level of a (vs env steps, vs wall-clock) pair of axes."""
    for ax, xlabel in zip(row, ("env steps", "wall-clock (min)"), strict=True):
        ax.axhline(ex.SUCCESS_LEVEL, color="gray", lw=0.8, ls="--")
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("eval success")
        ax.grid(alpha=0.3)
        ax.set_title(f"{task}: success vs {xlabel.split(' (')[0]}", fontsize=9)
    row[0].legend(fontsize=7, loc="lower right")


def _wrap(text: str, width: int = 18) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width)) or text
