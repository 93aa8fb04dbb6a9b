"""Write docs/results.md: task × agent success rates, learning curves, robustness variants.

Reproduce (on the 2-core CPU machine of the README; several hours, most of it training
and search)::

    python scripts/make_results.py                      # everything, ≥ 20 seeds per cell
    python scripts/make_results.py --quick              # 3 seeds, 2k PPO steps: a smoke run
    python scripts/make_results.py --skip-train         # reuse runs/results/ppo_* models

What it runs (AMP §8.3–8.4):

1. Every task × agent (random, greedy, search, MaskablePPO trained by ``train.py``) over
   seeds ``0 … n-1`` with the rollout tool (``amp_gym.rollout``).
2. MaskablePPO per task, ``--timesteps`` env steps (default 50k) with ``train.train``;
   the rollouts use ``best_model.zip`` (best periodic evaluation, on seeds 1000+, disjoint
   from the table's seeds); learning curves are copied next to the report.
3. The robustness experiments of Figs. 18–20 as env variants. A *fixed plan* is the slot
   sequence the search agent found on the nominal env, replayed open loop on the variant
   (the same seed); the closed-loop agents re-generate the AMP library every step on the
   variant itself.

JSON of every rollout goes to ``runs/results/`` (``--runs``); figures to ``docs/results/``.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # train.py lives at the repo root
    sys.path.insert(0, str(REPO))

from agents import Agent, SearchAgent  # noqa: E402
from amp_gym.rollout import RolloutReport, make_env, run_rollouts, wilson_interval  # noqa: E402

TASKS = (
    "amp_gym/PushBox-v0",
    "amp_gym/PivotBlock-v0",
    "amp_gym/PickUpBook-v0",
    "amp_gym/RetrieveBottle-v0",
)
AGENTS = ("random", "greedy", "search", "maskable_ppo")
#: Targets of issue 7: (task, agent) → minimum success rate.
TARGETS = {
    ("amp_gym/PushBox-v0", "search"): 0.9,
    ("amp_gym/PivotBlock-v0", "search"): 0.9,
    ("amp_gym/PickUpBook-v0", "search"): 0.7,
    ("amp_gym/RetrieveBottle-v0", "search"): 0.7,
    ("amp_gym/PushBox-v0", "maskable_ppo"): 0.8,
}
#: Search settings used for the tables (the agent's defaults unless stated here).
SEARCH_KWARGS: dict[str, Any] = {}


@dataclass(frozen=True)
class Variant:
    """One robustness experiment: a plan made in the nominal world, then the world changed.

    Attributes:
        name: Short name.
        figure: The paper's figure.
        env_id: The task.
        nominal: Env kwargs of the nominal world, where the fixed plan is made.
        plan_slots: Slot patterns the nominal plan may use (the paper's strategy, e.g.
            ``("top*",)`` = press-pull), or ``None`` for every slot.
        worlds: ``(label, env kwargs)`` of the changed worlds.
        story: What the paper observed.
    """

    name: str
    figure: str
    env_id: str
    nominal: Mapping[str, Any]
    plan_slots: tuple[str, ...] | None
    worlds: tuple[tuple[str, Mapping[str, Any]], ...]
    story: str


_PRESS_PULL = ("top*",)  # PushBox: a fingertip on the top face (or its edges) drags the box
VARIANTS = (
    Variant(
        "heavy box",
        "Fig. 18",
        "amp_gym/PushBox-v0",
        {},
        _PRESS_PULL,
        (
            ("3 kg box, AMP assumes 0.5 kg", {"object_mass": 3.0, "model_mass": 0.5}),
            ("3 kg box, AMP knows", {"object_mass": 3.0}),
        ),
        "the grasp that lifted the empty box let the filled one slip; press-pull moved it",
    ),
    Variant(
        "rhomboid, onto +x",
        "Fig. 19",
        "amp_gym/PivotBlock-v0",
        {"goal_side": 1},
        None,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": 1}),),
        "the pivot slipped on the obtuse edge of the rhomboid",
    ),
    Variant(
        "rhomboid, onto -x",
        "Fig. 19",
        "amp_gym/PivotBlock-v0",
        {"goal_side": -1},
        None,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": -1}),),
        "approached from the other side, the acute edge let the pivot complete",
    ),
    Variant(
        "felt on the bottom",
        "Fig. 20",
        "amp_gym/PushBox-v0",
        {},
        _PRESS_PULL,
        (("table friction 1.0 > fingertip 0.8", {"table_friction": 1.0}),),
        "press-pull no longer slid the block over the high-friction felt; a push did",
    ),
)


class ReplayAgent(Agent):
    """Replays a fixed slot sequence open loop (the *fixed plan* of the robustness tables)."""

    name: ClassVar[str] = "fixed plan"

    def __init__(self, plans: Mapping[int, Sequence[int]]) -> None:
        self.plans = {int(k): list(v) for k, v in plans.items()}
        self._plan: list[int] = []
        self._i = 0

    def reset(self, seed: int | None = None) -> None:
        """Start the plan recorded for this seed."""
        self._plan = self.plans.get(int(seed or 0), [])
        self._i = 0

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """The next planned slot (slot 0, a no-op if masked, once the plan is used up)."""
        a = self._plan[self._i] if self._i < len(self._plan) else 0
        self._i += 1
        return int(a)


class _RecordingAgent(Agent):
    """Wraps an agent and records the actions it takes per seed."""

    def __init__(self, inner: Agent) -> None:
        self.inner = inner
        self.name = inner.name  # type: ignore[misc]
        self.actions: dict[int, list[int]] = {}
        self._seed = 0

    def reset(self, seed: int | None = None) -> None:
        self._seed = int(seed or 0)
        self.actions[self._seed] = []
        self.inner.reset(seed)

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        a = self.inner.act(obs, info)
        self.actions[self._seed].append(a)
        return a

    def close(self) -> None:
        self.inner.close()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the experiments and write the report."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20, help="seeds per task × agent cell")
    p.add_argument("--tasks", nargs="+", default=list(TASKS))
    p.add_argument("--agents", nargs="+", default=list(AGENTS), choices=AGENTS)
    p.add_argument("--timesteps", type=int, default=50_000, help="MaskablePPO env steps per task")
    p.add_argument("--n-envs", type=int, default=2, help="training envs (SubprocVecEnv)")
    p.add_argument("--skip-train", action="store_true", help="reuse trained models in --runs")
    p.add_argument("--no-variants", action="store_true", help="skip the robustness experiments")
    p.add_argument("--quick", action="store_true", help="3 seeds, 2k PPO steps")
    p.add_argument("--runs", default=str(REPO / "runs" / "results"), help="work folder")
    p.add_argument("--out", default=str(REPO / "docs" / "results.md"), help="the report")
    args = p.parse_args(argv)
    if args.quick:
        args.episodes, args.timesteps = 3, 2_000

    runs, out = Path(args.runs), Path(args.out)
    figs = out.parent / "results"
    runs.mkdir(parents=True, exist_ok=True)
    figs.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()

    reports: dict[tuple[str, str], RolloutReport] = {}
    training: dict[str, dict[str, Any]] = {}
    for env_id in args.tasks:
        task = _task(env_id)
        for agent in args.agents:
            if agent == "maskable_ppo":
                run_dir = runs / f"ppo_{task}"
                if not (args.skip_train and (run_dir / "model.zip").is_file()):
                    training[env_id] = _train(env_id, run_dir, args.timesteps, args.n_envs)
                else:
                    training[env_id] = json.loads((run_dir / "config.json").read_text())["summary"]
                if (run_dir / "learning_curve.png").is_file():
                    shutil.copy(run_dir / "learning_curve.png", figs / f"learning_curve_{task}.png")
                best = run_dir / "best_model.zip"  # selected on the eval seeds (1000+), not 0…n-1
                spec: Any = str(best if best.is_file() else run_dir / "model.zip")
            else:
                spec = agent
            _log(f"rollout {agent} on {env_id} ({args.episodes} seeds)")
            kwargs = SEARCH_KWARGS if agent == "search" else {}
            report = run_rollouts(
                env_id, spec, n_episodes=args.episodes, seed=0, agent_kwargs=kwargs
            )
            report = _renamed(report, agent)
            reports[(env_id, agent)] = report
            _save(runs / f"{task}_{agent}.json", report)
            _log(
                f"  {report.n_successes}/{report.n_episodes} successes, "
                f"{report.time_per_step_ms:.0f} ms/step"
            )

    robustness: list[dict[str, Any]] = []
    if not args.no_variants:
        for v in VARIANTS:
            if v.env_id in args.tasks:
                robustness.append(_robustness(v, args.episodes, runs))

    text = render(reports, training, robustness, args, time.perf_counter() - t_start, figs, out)
    out.write_text(text)
    _log(f"wrote {out}")
    return 0


def _train(env_id: str, run_dir: Path, timesteps: int, n_envs: int) -> dict[str, Any]:
    import train

    _log(f"train maskable_ppo on {env_id} for {timesteps} steps → {run_dir}")
    argv = [
        "--algo", "maskable_ppo", "--env", env_id, "--timesteps", str(timesteps),
        "--n-envs", str(n_envs), "--seed", "0", "-f", str(run_dir), "--no-progress",
        "--eval-freq", str(max(timesteps // 10, 1)), "--eval-episodes", "10",
        "--final-episodes", "0",
    ]  # fmt: skip
    config = train.train(train.build_parser().parse_args(argv))
    return config["summary"]


def _robustness(v: Variant, n_episodes: int, runs: Path) -> dict[str, Any]:
    """Fixed plan (search in the nominal world, replayed) vs closed-loop agents per world."""
    _log(f"robustness: {v.name} ({v.figure})")
    nominal_env = make_env(v.env_id, v.nominal)
    plan_kwargs = {**SEARCH_KWARGS, "slots": v.plan_slots}
    recorder = _RecordingAgent(SearchAgent(nominal_env, **plan_kwargs))
    label = "search" + (f" ({', '.join(v.plan_slots)} only)" if v.plan_slots else "")
    nominal = _renamed(run_rollouts(nominal_env, recorder, n_episodes=n_episodes, seed=0), label)
    recorder.close()
    nominal_env.close()
    planned = {e.seed for e in nominal.episodes if e.success}
    rows: list[dict[str, Any]] = [{"world": "nominal", "kwargs": v.nominal, "report": nominal}]
    for world, kwargs in v.worlds:
        for name, agent in (
            ("fixed plan", ReplayAgent(recorder.actions)),
            ("greedy", "greedy"),
            ("search", "search"),
        ):
            agent_kwargs = SEARCH_KWARGS if agent == "search" else None
            r = run_rollouts(
                v.env_id, agent, n_episodes=n_episodes, seed=0, env_kwargs=kwargs,
                agent_kwargs=agent_kwargs,
            )  # fmt: skip
            row = {"world": world, "kwargs": kwargs, "report": _renamed(r, name)}
            if name == "fixed plan":
                row["of_planned"] = (
                    sum(e.success for e in r.episodes if e.seed in planned),
                    len(planned),
                )
            rows.append(row)
    slug = v.name.replace(" ", "_").replace(",", "").replace("+", "p").replace("-", "m")
    for i, row in enumerate(rows):
        _save(runs / f"robust_{slug}_{i}_{row['report'].agent.split()[0]}.json", row["report"])
    return {"variant": v, "rows": rows}


def render(
    reports: Mapping[tuple[str, str], RolloutReport],
    training: Mapping[str, Mapping[str, Any]],
    robustness: Sequence[Mapping[str, Any]],
    args: argparse.Namespace,
    total_s: float,
    figs: Path,
    out: Path,
) -> str:
    """The markdown report."""
    tasks = [t for t in args.tasks if any((t, a) in reports for a in args.agents)]
    lines = [
        "# Results: agents that sequence AMP primitives",
        "",
        "Generated by `python scripts/make_results.py"
        + (" --quick" if args.quick else "")
        + f"` ({time.strftime('%Y-%m-%d')}, {total_s / 60:.0f} min on {_machine()}). "
        f"Every cell: seeds 0–{args.episodes - 1}, one episode each; success = "
        '`info["is_success"]` at the end of the episode; 95% Wilson intervals.',
        "",
        "## Success rate by task and agent",
        "",
        "| task | " + " | ".join(args.agents) + " |",
        "|---|" + "---:|" * len(args.agents),
    ]
    for t in tasks:
        cells = []
        for a in args.agents:
            r = reports.get((t, a))
            if r is None:
                cells.append("–")
                continue
            lo, hi = r.success_ci95
            cells.append(f"{r.success_rate:.0%} ({lo:.0%}–{hi:.0%})")
        lines.append(f"| `{_task(t)}` | " + " | ".join(cells) + " |")
    lines += ["", "Mean steps per episode and wall time per step (agent + env):", ""]
    lines += [
        "| task | agent | mean steps | mean return | ms/step | env ms/step |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for t in tasks:
        for a in args.agents:
            r = reports.get((t, a))
            if r is not None:
                lines.append(
                    f"| `{_task(t)}` | {a} | {r.mean_steps:.1f} | {r.mean_return:.2f} "
                    f"| {r.time_per_step_ms:.0f} | {r.env_ms_per_step:.0f} |"
                )
    lines += ["", "## Targets (issue 7)", ""]
    for (t, a), target in TARGETS.items():
        r = reports.get((t, a))
        if r is None:
            lines.append(f"- {a} on `{_task(t)}` ≥ {target:.0%}: not run")
            continue
        status = "**met**" if r.success_rate >= target else "**missed**"
        extra = ""
        if a == "maskable_ppo" and t in training:
            s = training[t]
            extra = f" after {s['timesteps']} env steps ({s['train_time_s'] / 60:.1f} min training)"
        lines.append(
            f"- {a} on `{_task(t)}` ≥ {target:.0%}: {r.success_rate:.0%}{extra} — {status}"
        )
    for t in tasks:
        rr, best = reports.get((t, "random")), None
        others = [
            reports[(t, a)].success_rate for a in args.agents if a != "random" and (t, a) in reports
        ]
        if rr is not None and others:
            best = max(others)
            lines.append(
                f"- random on `{_task(t)}`: {rr.success_rate:.0%} (best other agent {best:.0%})"
            )
    if training:
        lines += ["", "## MaskablePPO learning curves", ""]
        lines += [
            "| task | env steps | training time | env steps/s | best eval success |",
            "|---|---:|---:|---:|---:|",
        ]
        for t, s in training.items():
            best_eval = s.get("best_eval_success")
            lines.append(
                f"| `{_task(t)}` | {s['timesteps']} | {s['train_time_s'] / 60:.1f} min "
                f"| {s['env_steps_per_s']} "
                f"| {'–' if best_eval is None else f'{best_eval:.0%}'} |"
            )
        lines.append("")
        for t in training:
            png = figs / f"learning_curve_{_task(t)}.png"
            if png.is_file():
                lines += [f"![{_task(t)}]({png.relative_to(out.parent)})", ""]
    if robustness:
        lines += [
            "## Robustness to model errors (AMP §8.4, Figs. 18–20)",
            "",
            "*fixed plan*: the slot sequence the search agent found in the nominal world "
            "(restricted to the paper's strategy where a slot pattern is given), replayed open "
            "loop in the changed world on the same seeds. *greedy* and *search* re-generate the "
            "AMP library from the simulated contacts at every step of the changed world. "
            "*of planned*: fixed-plan successes among the seeds where the plan had worked.",
            "",
            "| experiment | world | agent | success | 95% CI | of planned | invalid | most used slots |",
            "|---|---|---|---:|---:|---:|---:|---|",
        ]
        for item in robustness:
            v: Variant = item["variant"]
            for row in item["rows"]:
                r = row["report"]
                lo, hi = r.success_ci95
                top = ", ".join(f"`{k}` {n}" for k, n in list(r.slots.items())[:3]) or "–"
                planned = row.get("of_planned")
                ptxt = f"{planned[0]}/{planned[1]}" if planned else ""
                world = row["world"] + (
                    f" `{_kwargs_text(row['kwargs'])}`" if row["kwargs"] else ""
                )
                lines.append(
                    f"| {v.name} ({v.figure}) | {world} | {r.agent} "
                    f"| {r.n_successes}/{r.n_episodes} | {lo:.0%}–{hi:.0%} | {ptxt} "
                    f"| {r.n_invalid_actions} | {top} |"
                )
        lines += [""]
        for item in robustness:
            v = item["variant"]
            lines.append(f"- {v.name} ({v.figure}), in the paper: {v.story}.")
    lines += ["", "Raw JSON of every rollout: `runs/results/` (not committed).", ""]
    return "\n".join(lines)


def _renamed(report: RolloutReport, name: str) -> RolloutReport:
    from dataclasses import replace

    return replace(report, agent=name)


def _save(path: Path, report: RolloutReport) -> None:
    path.write_text(json.dumps(report.to_dict(), indent=1) + "\n")


def _task(env_id: str) -> str:
    return env_id.split("/")[-1].split(":")[-1].removesuffix("-v0")


def _kwargs_text(kw: Mapping[str, Any]) -> str:
    return " ".join(f"{k}:{v}" for k, v in kw.items())


def _machine() -> str:
    import os

    return f"{os.cpu_count()}-core {platform.machine()} CPU, Python {platform.python_version()}"


def _log(msg: str) -> None:
    sys.stderr.write(f"[make_results] {msg}\n")
    sys.stderr.flush()


__all__ = ["main", "render", "ReplayAgent", "Variant", "VARIANTS", "wilson_interval"]

if __name__ == "__main__":
    raise SystemExit(main())
