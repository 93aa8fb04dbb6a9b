"""Write docs/results.md: task × agent success rates, learning curves, robustness variants.

Reproduce (on the 2-core CPU machine of the README; several hours, most of it training
and search)::

    python scripts/make_results.py                      # everything, ≥ 20 seeds per cell
    python scripts/make_results.py --quick              # 3 seeds, 2k PPO steps: a smoke run
    python scripts/make_results.py --skip-train         # reuse runs/results/ppo_* models
    python scripts/make_results.py --only-variants      # the robustness section alone (below)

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
With ``--only-variants`` only step 3 runs: its JSON goes to ``runs/results/robustness/``
(one file per rollout and ``summary.json``), its markdown section to
``runs/results/robustness.md`` and its figure to ``docs/results/robustness.png``;
``--rerender`` rewrites the section and the figure from ``summary.json`` without rollouts.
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
from agents.base import idle_action  # noqa: E402
from amp_gym.rollout import RolloutReport, make_env, run_rollouts, wilson_interval  # noqa: E402

TASKS = (
    "amp_gym/PushBox-v1",
    "amp_gym/PivotBlock-v1",
    "amp_gym/PickUpBook-v1",
    "amp_gym/RetrieveBottle-v1",
)
AGENTS = ("random", "greedy", "search", "maskable_ppo")
#: Targets of issue 7: (task, agent) → minimum success rate.
TARGETS = {
    ("amp_gym/PushBox-v1", "search"): 0.9,
    ("amp_gym/PivotBlock-v1", "search"): 0.9,
    ("amp_gym/PickUpBook-v1", "search"): 0.7,
    ("amp_gym/RetrieveBottle-v1", "search"): 0.7,
    ("amp_gym/PushBox-v1", "maskable_ppo"): 0.8,
}
#: What the table's agents are and what limits them (static text of the report).
NOTES = (
    "- **random**: uniform over the action mask. **greedy**: the paper's ranking, the filled "
    'slot with the largest certificate · desired twist (`info["slot_progress"]`). '
    "**search**: best-first search over slot sequences on the env's snapshots, re-running "
    "AMP at every node (`agents/search.py`, default 48-node budget). **maskable_ppo**: "
    "`python train.py --env <id> --timesteps N` (sb3-contrib MaskablePPO, 2 envs, the "
    "best periodic-evaluation model; N in the learning-curve table).",
    "- Every agent acts on the same library: at every step AMP regenerates it from the "
    "contacts PyBullet reports, and a slot is masked when no feasible primitive fills it.",
    "- **greedy** takes the best one-step ranking and cannot look past it (`PivotBlock`). "
    "On `RetrieveBottle` its first two steps tilt the carton into a held pose where no "
    "slot is filled; the envs have no 'let go' action, so it idles until the time limit. "
    "Search and PPO find the tilt-grasp-lift.",
    "- Time per step is wall time on the shared 2-core machine (other jobs ran alongside);"
    " search's agent time is its simulated look-ahead.",
)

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
        note: How the variant stands for it in our envs (what differs from the paper).
        plan_should_fail: Whether the paper's story has the fixed plan fail in the changed
            worlds (False for the side of Fig. 19 where the pivot still completes).
    """

    name: str
    figure: str
    env_id: str
    nominal: Mapping[str, Any]
    plan_slots: tuple[str, ...] | None
    worlds: tuple[tuple[str, Mapping[str, Any]], ...]
    story: str
    note: str = ""
    plan_should_fail: bool = True


_PRESS_PULL = ("top*",)  # PushBox: a fingertip on the top face (or its edges) drags the box
_TOP_EDGE = ("top_edge*",)  # PivotBlock: the paper's pivot, a fingertip on the top near an edge
# PivotBlock starts the same way every episode (only the goal side is random, and it is
# fixed here), so each seed draws the mass and the frictions ×[0.8, 1.2]: 20 seeds are 20
# different blocks, in the nominal world and the changed one alike.
_PIVOT_SPREAD = {"randomize": {"mass": 0.2, "friction": 0.2}}
VARIANTS = (
    Variant(
        "heavy box",
        "Fig. 18",
        "amp_gym/PushBox-v1",
        {},
        _PRESS_PULL,
        (
            ("3 kg box, AMP assumes 0.5 kg", {"object_mass": 3.0, "model_mass": 0.5}),
            ("3 kg box, AMP knows", {"object_mass": 3.0}),
        ),
        "the grasp that lifted the empty box let the filled one slip; a press-pull moved it",
        "PushBox has no grasp slot and only planar motions (a grasp that drags the box "
        "along the table carries none of its weight, so it cannot slip the way a lift "
        "does), so the strategy that works for the light box and fails for the heavy one "
        "is the press-pull: at the 20 N fingertip limit, 0.8 N > 0.4 (mg + N) holds up to "
        "about 2 kg. The fixed plan is the press-pull plan of the 0.5 kg box; pushes are "
        "the other primitives of the library",
    ),
    Variant(
        "rhomboid, onto +x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": 1, **_PIVOT_SPREAD},
        None,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": 1, **_PIVOT_SPREAD}),),
        "the pivot that rotated the block failed on the rhomboid and succeeded when "
        "approached from the other side",
        "the plan is the search's pivot of the block (a finger high on the side away from "
        "the goal). Our rhomboid leans 0.3 rad towards +x: onto +x it is tipped the way it "
        "leans, and its centre of mass passes over the +x bottom edge after 11° (the "
        "block's after 27°), so the block's plan tips it over as well",
        plan_should_fail=False,
    ),
    Variant(
        "rhomboid, onto -x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": -1, **_PIVOT_SPREAD},
        None,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": -1, **_PIVOT_SPREAD}),),
        "the same",
        "the same pivot, mirrored, against the rhomboid's lean: its centre of mass passes "
        "over the -x bottom edge only after 39°. The block's two-step plan (pivot, then a "
        "push near the top edge) leaves the rhomboid at about 23°, held by the finger, in a "
        "state where AMP fills no slot; the re-generating search tips it with other "
        "sequences (a push high on the +x side, then low)",
    ),
    Variant(
        "rhomboid, top-edge pivot onto +x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": 1, **_PIVOT_SPREAD},
        _TOP_EDGE,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": 1, **_PIVOT_SPREAD}),),
        "the finger on the top-right of the block pivoted it on the right edge; on the "
        "rhomboid the obtuse top-right edge let the finger slip, the acute one did not",
        "the paper's pivot as the plan (slots `top_edge*`: a finger on the top face near "
        "the edge the block tips towards); onto +x that is the rhomboid's acute (73°) top "
        "edge",
        plan_should_fail=False,
    ),
    Variant(
        "rhomboid, top-edge pivot onto -x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": -1, **_PIVOT_SPREAD},
        _TOP_EDGE,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": -1, **_PIVOT_SPREAD}),),
        "the same",
        "onto -x the finger is near the obtuse (107°) top edge, the paper's failing case. "
        "The plan fails here too, but not by the paper's slip: our placement `top_edge-x` "
        "is a point on the flat top face, a quarter of the half-width from the edge, so "
        "the edge angle does not change the finger's contact; as with the side pivot, the "
        "block's plan stops the rhomboid at about 28°, short of its 39° balance angle",
    ),
    Variant(
        "felt on the bottom",
        "Fig. 20",
        "amp_gym/PushBox-v1",
        {},
        _PRESS_PULL,
        (
            (
                "hand friction 0.3 < table 0.4, AMP assumes 0.8",
                {"fingertip_friction": 0.3, "model_fingertip_friction": 0.8},
            ),
            ("felt on the bottom: table friction 1.0 > hand 0.8", {"table_friction": 1.0}),
        ),
        "the press-pull worked while the hand contact had more friction than the table "
        "contact (felt on top) and failed with the felt on the bottom (Fig. 20 middle: a "
        "low-friction hand contact); a push, which needs no hand friction, moved the block",
        "two changed worlds. (1) The hand contact loses its friction while AMP still "
        "assumes the nominal one (`model_fingertip_friction`), so the press-pull is "
        "executed and fails in the physics. (2) High friction under the block (the "
        "table's friction, the only surface the bottom touches): AMP reads the true "
        "friction from PyBullet, so it leaves the press-pull slots empty and the fixed "
        "plan's steps are no-ops. A world where AMP is wrong about the *table* friction "
        "would need a `model_table_friction` option in `amp_gym/envs/slots.py`",
    ),
)


class ReplayAgent(Agent):
    """Replays a fixed slot sequence open loop (the *fixed plan* of the robustness tables).

    Once the plan is used up the agent idles: it returns a slot that is empty now (the
    env's documented no-op), or ``n_slots`` (out of range, the same no-op) when every slot
    is filled -- never a slot that could move the object after the plan has ended.
    """

    name: ClassVar[str] = "fixed plan"

    def __init__(self, plans: Mapping[int, Sequence[int]]) -> None:
        self.plans = {int(k): list(v) for k, v in plans.items()}
        self._plan: list[int] = []
        self._i = 0

    def reset(self, seed: int | None = None) -> None:
        """Start the plan recorded for this seed (an empty plan for an unknown seed)."""
        self._plan = self.plans.get(int(seed or 0), [])
        self._i = 0

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """The next planned slot, or a no-op once the plan is used up."""
        i, self._i = self._i, self._i + 1
        if i < len(self._plan):
            return int(self._plan[i])
        mask = info.get("action_mask")
        return -1 if mask is None else idle_action(mask)  # -1: out of range, a no-op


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
    p.add_argument(
        "--reuse",
        action="store_true",
        help="reuse the task x agent rollout JSON already in --runs (re-run only missing cells)",
    )
    p.add_argument("--no-variants", action="store_true", help="skip the robustness experiments")
    p.add_argument(
        "--only-variants",
        action="store_true",
        help="only the robustness experiments (no task × agent table, no training): JSON in "
        "RUNS/robustness/, the markdown section in RUNS/robustness.md, the figure in "
        "docs/results/robustness.png",
    )
    p.add_argument(
        "--rerender",
        action="store_true",
        help="with --only-variants: no rollouts, write the section and the figure again from "
        "RUNS/robustness/summary.json",
    )
    p.add_argument(
        "--variants", nargs="+", default=None, metavar="NAME", help="only these variants (names)"
    )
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
    for env_id in [] if args.only_variants else args.tasks:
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
            saved = runs / f"{task}_{agent}.json"
            if args.reuse and saved.is_file():
                report = RolloutReport.from_dict(json.loads(saved.read_text()))
                reports[(env_id, agent)] = report
                _log(f"reused {saved} ({report.n_successes}/{report.n_episodes})")
                continue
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
    summary: list[dict[str, Any]] = []
    if not args.no_variants:
        known = [v.name for v in VARIANTS]
        unknown = sorted(set(args.variants or ()) - set(known))
        if unknown:
            p.error(f"--variants: unknown {unknown}; variants are {known}")
        chosen = [
            v
            for v in VARIANTS
            if v.env_id in args.tasks and (args.variants is None or v.name in args.variants)
        ]
        summary_json = runs / "robustness" / "summary.json"
        if args.rerender:  # the section and the figure again, from the last run's JSON
            by_name = {d["variant"]: d for d in json.loads(summary_json.read_text())}
            summary = [{**by_name[v.name], **_variant_data(v)} for v in chosen if v.name in by_name]
        else:
            robustness = [_robustness(v, args.episodes, runs / "robustness") for v in chosen]
            summary = robustness_summary(robustness)
            if summary:
                summary_json.write_text(json.dumps(summary, indent=1) + "\n")
        if summary:
            _plot_robustness(summary, figs / "robustness.png")

    if args.only_variants:
        section = render_robustness(summary, figs / "robustness.png", REPO / "docs", args)
        (runs / "robustness.md").write_text("\n".join(section))
        _log(f"wrote {runs / 'robustness.md'}")
        return 0
    text = render(reports, training, summary, args, time.perf_counter() - t_start, figs, out)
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
        "--final-episodes", "0", "--overwrite",  # retrains into run_dir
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
    runs.mkdir(parents=True, exist_ok=True)
    for i, row in enumerate(rows):
        _save(runs / f"robust_{slug}_{i}_{row['report'].agent.split()[0]}.json", row["report"])
    return {"variant": v, "rows": rows}


def render(
    reports: Mapping[tuple[str, str], RolloutReport],
    training: Mapping[str, Mapping[str, Any]],
    summary: Sequence[Mapping[str, Any]],
    args: argparse.Namespace,
    total_s: float,
    figs: Path,
    out: Path,
) -> str:
    """The markdown report (``summary``: :func:`robustness_summary`, one entry per variant)."""
    tasks = [t for t in args.tasks if any((t, a) in reports for a in args.agents)]
    lines = [
        "# Results: agents that sequence AMP primitives",
        "",
        "Generated by `python scripts/make_results.py"
        + (" --quick" if args.quick else "")
        + (" --reuse" if args.reuse else "")
        + f"` ({time.strftime('%Y-%m-%d')}, {_machine()}"
        + (
            "; rendered from the saved rollout JSON of each cell). "
            if args.reuse
            else f", {total_s / 60:.0f} min). "
        )
        + f"Every cell: seeds 0–{args.episodes - 1}, one episode each; success = "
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
    lines += ["", *NOTES]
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
    if summary:
        lines += render_robustness(summary, figs / "robustness.png", out.parent, args)
    lines += ["", "Raw JSON of every rollout: `runs/results/` (not committed).", ""]
    return "\n".join(lines)


def render_robustness(
    summary: Sequence[Mapping[str, Any]],
    png: Path,
    base: Path,
    args: argparse.Namespace,
) -> list[str]:
    """The markdown section of the robustness experiments (lines).

    Args:
        summary: :func:`robustness_summary` of the results, one entry per variant.
        png: The figure (linked relative to ``base`` when it exists).
        base: The folder of the markdown file the section goes into.
        args: The command line (for the reproduce line).
    """
    cmd = f"nice -n 5 python scripts/make_results.py --only-variants --episodes {args.episodes}"
    if args.variants is not None:
        cmd += " --variants " + " ".join(f'"{v["variant"]}"' for v in summary)
    lines = [
        "## Robustness to model errors (AMP §8.4, Figs. 18–20)",
        "",
        f"Reproduce: `{cmd}` (seeds 0–{args.episodes - 1}, one episode each; success = "
        '`info["is_success"]` at the end of the episode; 95% Wilson intervals).',
        "",
        "*fixed plan*: the slot sequence the search agent found in the nominal world "
        "(restricted to the paper's strategy where a slot pattern is given), replayed open "
        "loop in the changed world on the same seeds. *greedy* and *search* re-generate the "
        "AMP library from the simulated contacts at every step of the changed world. "
        "*of planned*: fixed-plan successes among the seeds where the plan had worked. "
        "*invalid*: steps whose slot was empty (a no-op): a planned slot AMP left empty in "
        "the changed world, or the fixed plan idling after its last slot.",
        "",
        "| experiment | world | agent | success | 95% CI | of planned | invalid | most used slots |",
        "|---|---|---|---:|---:|---:|---:|---|",
    ]
    for v in summary:
        for row in v["rows"]:
            lo, hi = row["success_ci95"]
            top = ", ".join(f"`{k}` {n}" for k, n in list(row["slots"].items())[:3]) or "–"
            planned = row.get("of_planned")
            ptxt = f"{planned[0]}/{planned[1]}" if planned else ""
            world = row["world"] + (f" `{_kwargs_text(row['kwargs'])}`" if row["kwargs"] else "")
            lines.append(
                f"| {v['variant']} ({v['figure']}) | {world} | {row['agent']} "
                f"| {row['n_successes']}/{row['n_episodes']} | {lo:.0%}–{hi:.0%} | {ptxt} "
                f"| {row['n_invalid_actions']} | {top} |"
            )
    lines += [""]
    for v in summary:
        note = f" Here: {v['note']}." if v.get("note") else ""
        lines.append(f"- **{v['variant']}** ({v['figure']}). Paper: {v['story']}.{note}")
        for world, verdict in verdicts(v):
            lines.append(f"  - {world}: {verdict}")
    if png.is_file():
        lines += ["", f"![robustness]({_relative(png, base)})"]
    lines += [""]
    return lines


def verdicts(variant: Mapping[str, Any]) -> list[tuple[str, str]]:
    """Per changed world: does the paper's story hold in our physics?

    *Fails*: the fixed plan's 95% interval lies below the nominal plan's. *Recovers*: the
    best re-generating agent's interval lies above the fixed plan's (no overlap). Where
    the paper's plan still works (``plan_should_fail`` False), the story holds when the
    fixed plan does not fail.
    """
    rows = variant["rows"]
    nominal = rows[0]
    should_fail = variant.get("plan_should_fail", True)
    out = []
    for world in dict.fromkeys(r["world"] for r in rows[1:]):
        here = {r["agent"]: r for r in rows if r["world"] == world}
        fixed = here.get("fixed plan")
        closed = [r for a, r in here.items() if a != "fixed plan"]
        if fixed is None or not closed:
            continue
        best = max(closed, key=lambda r: r["n_successes"])
        fails = fixed["success_ci95"][1] < nominal["success_ci95"][0]
        recovers = best["success_ci95"][0] > fixed["success_ci95"][1]
        text = (
            f"fixed plan {_count(fixed)} (nominal {_count(nominal)}), best re-generating "
            f"agent {best['agent']} {_count(best)} — "
        )
        if not should_fail:
            text += (
                "**as in the paper**: the plan still works on this side"
                if not fails
                else "**not reproduced**: the plan fails on the side where it should work"
            )
        elif fails and recovers:
            text += "**reproduced** (the plan fails, re-generating recovers)"
        elif fails:
            text += "**not reproduced**: the plan fails, but no agent recovers"
        elif recovers:
            text += "**not reproduced**: the agents beat the plan, but the plan did not fail"
        else:
            text += "**not reproduced**: the fixed plan does not fail here"
        if fails and not fixed.get("slots"):
            text += (
                "; the plan never executes: AMP, which knows the change, leaves its first "
                "slot empty (every step a no-op)"
            )
        out.append((world, text))
    return out


def _count(row: Mapping[str, Any]) -> str:
    return f"{row['n_successes']}/{row['n_episodes']}"


def _relative(path: Path, base: Path) -> str:
    import os

    return Path(os.path.relpath(path.resolve(), base.resolve())).as_posix()


def robustness_summary(robustness: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Plain data of :func:`_robustness` results (JSON, and what the section is made from)."""
    data = []
    for item in robustness:
        v: Variant = item["variant"]
        rows = []
        for row in item["rows"]:
            r = row["report"]
            entry = {
                "world": row["world"],
                "kwargs": dict(row["kwargs"]),
                "agent": r.agent,
                "n_successes": r.n_successes,
                "n_episodes": r.n_episodes,
                "success_ci95": list(r.success_ci95),
                "n_invalid_actions": r.n_invalid_actions,
                "slots": r.slots,
            }
            if "of_planned" in row:
                entry["of_planned"] = list(row["of_planned"])
            rows.append(entry)
        data.append({**_variant_data(v), "rows": rows})
    return data


def _variant_data(v: Variant) -> dict[str, Any]:
    return {
        "variant": v.name,
        "figure": v.figure,
        "env_id": v.env_id,
        "nominal": dict(v.nominal),
        "plan_slots": list(v.plan_slots) if v.plan_slots else None,
        "story": v.story,
        "note": v.note,
        "plan_should_fail": v.plan_should_fail,
    }


def _plot_robustness(summary: Sequence[Mapping[str, Any]], path: Path) -> None:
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
                ax.errorbar(
                    x,
                    rate,
                    yerr=[[max(rate - lo, 0.0)], [max(hi - rate, 0.0)]],
                    color="k",
                    capsize=2,
                    lw=0.8,
                )
                ax.text(x, 1.02, f"{k}", ha="center", va="bottom", fontsize=6)
        ax.set_xticks(range(len(worlds)))
        ax.set_xticklabels([_wrap(w) for w in worlds], fontsize=7)
        ax.set_title(f"{v['variant']} ({v['figure']})", fontsize=9)
        ax.set_ylim(0, 1.12)
    for row_axes in axes:
        row_axes[0].set_ylabel(f"success of {summary[0]['rows'][0]['n_episodes']} seeds")
    labels = [g for g in ("nominal plan", *colors) if g in handles]
    fig.legend(
        [handles[g] for g in labels],
        labels,
        loc="lower center",
        ncol=len(labels),
        fontsize=8,
        frameon=False,
    )
    fig.suptitle(
        "Robustness (AMP Figs. 18–20): success with 95% Wilson intervals "
        "(count of successes above each bar)",
        fontsize=9,
    )
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _wrap(text: str, width: int = 18) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width)) or text


def _renamed(report: RolloutReport, name: str) -> RolloutReport:
    from dataclasses import replace

    return replace(report, agent=name)


def _save(path: Path, report: RolloutReport) -> None:
    path.write_text(json.dumps(report.to_dict(), indent=1) + "\n")


def _task(env_id: str) -> str:
    return env_id.split("/")[-1].split(":")[-1].removesuffix("-v1")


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
