"""Write docs/results.md: task × agent success on held-out seeds, learning curves, robustness.

Reproduce (the full run, hours on the 2-core machine; ``--plan`` estimates it)::

    python scripts/make_results.py --plan              # the cells, their records, the cost
    python scripts/make_results.py                     # run every cell at this commit
    python scripts/make_results.py --reuse             # resume: skip cells with a valid record
    python scripts/make_results.py --render-only       # the report from the records alone

With ``--comparison`` (or ``--only-comparison``) it also runs issue 12's comparison: for
each task of ``--comparison-tasks``, MaskablePPO on AMP slots (the table's cells), PPO on
hand-written primitives and PPO on low-level control, with the same budget and training
seeds, evaluated on the held-out seeds, and search on AMP against search on hand-written.

What it runs (AMP §8.3–8.4; the data and the cells are :mod:`agents.experiments`): every
task × agent (random, greedy, search, MaskablePPO) on 100 held-out seeds; MaskablePPO
trained per task and training seed (:func:`agents.training.train`, what ``train.py``
runs), evaluated from its best periodic-evaluation model; the robustness experiments of Figs. 18–20 (a plan found by search in the nominal
world, replayed open loop in changed worlds, against agents that re-generate AMP's library
there). Each cell's record (JSON with the commit, package versions, env and agent kwargs,
seeds, wall time and per-episode results) is written to ``--runs`` (default ``results/``,
tracked: commit it with the report) as soon as the cell finishes (:mod:`agents.harness`);
each training cell keeps its evaluated model beside its record (``results/models/``,
about 0.2 MB) and its run folder, git-ignored, below it. The report is rendered from the
records (:mod:`agents.report`). ``--reuse`` takes a record only when it was made from
committed code identical to this commit's (``amp_gym agents train.py assets``), so a later
session continues from the committed records with ``--reuse``.

The script imports the installed ``agents`` and ``amp_gym`` (``pip install -e .`` of this
repository); from another checkout, run it as ``PYTHONPATH=. python scripts/make_results.py``.
"""

from __future__ import annotations

import argparse
import fnmatch
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: The records folder, committed with the report (results/README.md says what it holds).
RECORDS = "results"


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser."""
    from agents import experiments as ex

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=list(ex.TASKS), metavar="ENV_ID")
    p.add_argument("--agents", nargs="+", default=list(ex.AGENTS), choices=ex.AGENTS)
    p.add_argument("--episodes", type=int, default=ex.N_HELDOUT, help="held-out seeds per cell")
    p.add_argument("--train-seeds", type=int, nargs="+", default=list(ex.TRAIN_SEEDS),
                   help="training seeds (every learner)")  # fmt: skip
    p.add_argument("--timesteps", type=int, default=ex.PPO["timesteps"],
                   help="env steps per training run (every learner)")  # fmt: skip
    p.add_argument("--n-envs", type=int, default=ex.PPO["n_envs"], help="training envs")
    p.add_argument("--eval-freq", type=int, default=ex.PPO["eval_freq"],
                   help="env steps between periodic evaluations (the learning curve)")  # fmt: skip
    p.add_argument("--eval-episodes", type=int, default=ex.PPO["eval_episodes"],
                   help="episodes per periodic evaluation")  # fmt: skip
    p.add_argument("--variants", nargs="+", default=None, metavar="NAME",
                   help="only these robustness variants (names)")  # fmt: skip
    p.add_argument("--no-variants", action="store_true", help="no robustness experiments")
    p.add_argument("--only-variants", action="store_true",
                   help="only the robustness experiments (no table, no training)")  # fmt: skip
    p.add_argument("--comparison", action="store_true",
                   help="also the action-space comparison (AMP, hand-written, low-level)")  # fmt: skip
    p.add_argument("--only-comparison", action="store_true",
                   help="only the comparison (no table beyond its AMP cells, no variants)")  # fmt: skip
    p.add_argument("--comparison-tasks", nargs="+", default=list(ex.COMPARISON_TASKS),
                   metavar="TASK", help="task names of the comparison")  # fmt: skip
    p.add_argument("--only-cells", nargs="+", default=None, metavar="PATTERN",
                   help="only cells whose name matches (shell wildcards; their inputs too)")  # fmt: skip
    p.add_argument("--reuse", action="store_true",
                   help="skip cells whose record is valid at this commit (resume)")  # fmt: skip
    p.add_argument("--render-only", action="store_true",
                   help="run nothing: the report from valid records (exit 2 if one is missing)")  # fmt: skip
    p.add_argument("--plan", action="store_true",
                   help="dry run: list the cells, whether each has a valid record, the cost")  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no tqdm bars")
    p.add_argument("--workers", type=int, default=0, help="each cell's episodes as N Ray tasks")
    p.add_argument("--address", default=None, help="Ray cluster for --workers (or RAY_ADDRESS)")
    p.add_argument("--runs", default=str(REPO / RECORDS), help="records folder (tracked)")
    p.add_argument("--out", default=str(REPO / "docs" / "results.md"), help="the report")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Plan, run (or reuse) the cells and write the report; 2 on bad input."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    from amp_gym.errors import AmpGymError

    try:
        if args.workers < 0:
            raise ValueError(f"--workers: expected 0 or more, got {args.workers}")
        if args.workers > 0:  # one Ray for every cell (amp_gym.parallel), stopped at exit
            from amp_gym.parallel import init_ray

            init_ray("--workers", args.address, num_cpus=args.workers)
        return _main(args, argv)
    except (AmpGymError, ValueError) as exc:
        sys.stderr.write(f"make_results: error: {str(exc).splitlines()[0]}\n")
        return 2


def _main(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from agents import experiments as ex
    from agents import harness, report
    from amp_gym.provenance import provenance

    for flag, value in (("--episodes", args.episodes), ("--timesteps", args.timesteps),
                        ("--n-envs", args.n_envs), ("--eval-freq", args.eval_freq),
                        ("--eval-episodes", args.eval_episodes)):  # fmt: skip
        if value < 1:
            raise ValueError(f"{flag}: expected a positive integer, got {value}")
    known = [v.name for v in ex.VARIANTS]
    unknown = sorted(set(args.variants or ()) - set(known))
    if unknown:
        raise ValueError(f"--variants: unknown {unknown}; variants are {known}")
    only = args.only_variants or args.only_comparison
    variants = () if args.no_variants or args.only_comparison else tuple(
        v for v in ex.VARIANTS
        if v.env_id in args.tasks and (args.variants is None or v.name in args.variants)
    )  # fmt: skip
    ppo = {"timesteps": args.timesteps, "n_envs": args.n_envs, "eval_freq": args.eval_freq,
           "eval_episodes": args.eval_episodes}  # fmt: skip
    config = ex.Config(tasks=tuple(args.tasks), agents=tuple(args.agents),
                       n_episodes=args.episodes, train_seeds=tuple(args.train_seeds),
                       ppo=ppo, variants=variants, table=not only,
                       comparison=tuple(args.comparison_tasks)
                       if args.comparison or args.only_comparison else ())  # fmt: skip
    cells, notes = ex.plan_cells(config)
    cells = ex.cells_matching(cells, args.only_cells)
    runs, out = Path(args.runs), Path(args.out)
    now = provenance()
    if args.plan:
        _print_plan(cells, runs, now, notes)
        return 0
    if args.render_only:
        records, missing = harness.valid_records(cells, runs, now)
        if missing:
            raise ValueError(f"--render-only: {len(missing)} of {len(cells)} cells lack a valid "
                             f"record; first: {missing[0]}")  # fmt: skip
    else:
        records = harness.run_cells(cells, runs, reuse=args.reuse,
                                    progress=not args.no_progress, log=_log,
                                    workers=args.workers)  # fmt: skip
    command = shlex.join(["python", "scripts/make_results.py", *argv])
    figs = out.parent / "results"
    text = report.render_report(cells, records, command, now, figs, out, notes, variants,
                                _shown(runs), config.spaces)  # fmt: skip
    if any(a for a in argv if fnmatch.fnmatchcase(a, "--only-*")):
        out = runs / "report.md"  # a partial run does not overwrite the full report
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    _log(f"wrote {out}")
    return 0


def _print_plan(cells, runs: Path, now, notes: Sequence[str]) -> None:
    from agents import harness

    todo_s, n_todo = 0.0, 0
    print(f"{'cell':<52} {'work':>16} {'record':<8} {'est.':>9}  reason")
    for c in cells:
        rec, why = harness.check_record(c, runs, now)
        est = harness.estimate_s(c, runs)
        work = f"{c.train['timesteps']} steps" if c.kind == "train" else f"{len(c.seeds)} ep"
        status = "valid" if rec is not None else "run"
        if rec is None:
            todo_s += est
            n_todo += 1
        print(f"{c.name:<52} {work:>16} {status:<8} {est / 60:>7.1f}m  {why}")
    for n in notes:
        print(n)
    print(f"{len(cells)} cells, {n_todo} without a valid record: about {todo_s / 3600:.1f} h "
          "serial (estimates from each cell's last record, else older measurements)")  # fmt: skip


def _shown(path: Path) -> str:
    """A folder as the report names it: relative to the repository when inside it."""
    try:
        return path.resolve().relative_to(REPO).as_posix() + "/"
    except ValueError:
        return str(path)


def _log(msg: str) -> None:
    sys.stderr.write(f"[make_results] {msg}\n")
    sys.stderr.flush()


if __name__ == "__main__":
    raise SystemExit(main())
