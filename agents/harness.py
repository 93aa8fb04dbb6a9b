"""Running the experiments of docs/results.md: cells, records, reuse and resumption.

:func:`run_cell` runs one :class:`agents.experiments.Cell` from plain arguments and
returns its *record* (JSON: the cell, the provenance of the code, wall time
and the result). :func:`run_cells` writes each record as soon as its cell finishes, so an
interrupted run loses at most the cell it was in; with ``reuse=True`` a cell whose record
exists and is valid (:func:`check_record`) is not run again. A record is valid when it is
of the same cell, the code that made it is the code of now
(:func:`amp_gym.provenance.reuse_verdict`) and the records it was made from are the ones
there now.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, cast

from agents import experiments as ex
from agents.experiments import Cell, task_name
from agents.replay import ReplayAgent
from agents.rollout import RolloutReport, run_rollouts
from agents.sb3 import ALGOS
from agents.training import TrainConfig, learning_curve_data, train
from amp_gym.provenance import git_state, provenance, reuse_verdict, same_code

__all__ = [
    "RECORD_VERSION",
    "check_record",
    "estimate_s",
    "model_dir",
    "read_record",
    "record_path",
    "run_cell",
    "run_cells",
    "steps_to_level",
    "valid_records",
    "write_record",
]

RECORD_VERSION = 1  # bumped when the record layout changes (older records are refused)
#: Rough seconds per episode, (task, agent) → s, measured at an older commit on the 2-core
#: machine (docs/results.md of 2026-12-12: mean steps × ms/step); only for ``--plan``
#: estimates of cells with no record to measure from.
_GUESS_EPISODE_S = {
    "PushBox": {"random": 0.7, "greedy": 0.12, "search": 0.55, "maskable_ppo": 0.08},
    "PivotBlock": {"random": 0.3, "greedy": 0.15, "search": 0.16, "maskable_ppo": 0.05},
    "PickUpBook": {"random": 1.3, "greedy": 0.53, "search": 2.3, "maskable_ppo": 0.12},
    "RetrieveBottle": {"random": 1.9, "greedy": 0.38, "search": 6.4, "maskable_ppo": 0.34},
}
#: Rough MaskablePPO training env steps per second (2 envs): the first 1,024 steps of
#: ``train.py`` at 1352ce9 on the 2-core machine (2026-12-17).
_GUESS_TRAIN_STEPS_PER_S = {"PushBox": 20.7, "PivotBlock": 18.4, "PickUpBook": 23.6,
                            "RetrieveBottle": 12.3}  # fmt: skip
_GUESS_DEFAULT_EPISODE_S = 1.0
#: Rough env steps per second of the baseline action spaces as a multiple of the AMP env's:
#: ms per step of 2 held-out PushBox episodes each (AMP 215, hand-written 97, low-level 34;
#: ``make_results.py --only-comparison --comparison-tasks PushBox --timesteps 256`` at
#: b0c355b, loaded 2-core machine); only for ``--plan`` estimates.
_GUESS_SPACE_SPEEDUP = {"HandWritten": 2.2, "LowLevel": 6.3}


# ----------------------------------------------------------------------------- records


def record_path(runs: Path, name: str) -> Path:
    """Where the record of cell ``name`` lives."""
    return Path(runs) / f"{name}.json"


def read_record(runs: Path, name: str) -> dict[str, Any] | None:
    """The record of cell ``name``, or None when there is none (or it is not JSON)."""
    path = record_path(runs, name)
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def _digest(record: Mapping[str, Any]) -> str:
    return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()[:16]


def check_record(cell: Cell, runs: Path, now: Mapping[str, Any], repo: Path | None = None,
                 ) -> tuple[dict[str, Any] | None, str]:  # fmt: skip
    """The valid record of ``cell``, or why there is none.

    Args:
        cell: The cell.
        runs: The runs folder.
        now: The current :func:`amp_gym.provenance.provenance`.
        repo: The git work tree (default the package's).

    Returns:
        ``(record, reason)``: ``record`` is None when the cell must be run; ``reason`` is
        one line (``"same commit …"``, ``"code identical to …"``, or the refusal).
    """
    rec = read_record(runs, cell.name)
    where = record_path(runs, cell.name)
    if rec is None:
        return None, f"{where}: no record"
    if rec.get("version") != RECORD_VERSION or rec.get("cell") != cell.spec():
        return None, f"{where}: made for other settings (cell or record version differs)"
    ok, why = reuse_verdict(rec.get("provenance", {}), now, repo)
    if not ok:
        return None, f"{where}: not reused: {why}"
    for need in cell.needs:
        dep = read_record(runs, need)
        if dep is None or rec.get("inputs", {}).get(need) != _digest(dep):
            return None, f"{where}: not reused: its input {need} changed since"
    if cell.kind == "train" and not (Path(runs) / rec["result"]["model"]).is_file():
        return None, f"{where}: not reused: its model file is missing"
    return rec, why


def valid_records(
    cells: Sequence[Cell], runs: Path, now: Mapping[str, Any], repo: Path | None = None
) -> tuple[dict[str, dict[str, Any]], list[str]]:
    """The valid records of ``cells``, running none (``make_results.py --render-only``).

    The arguments are :func:`check_record`'s, with every cell of ``cells`` checked.

    Returns:
        ``(records, missing)``: cell name → valid record (with ``"reuse"``, its verdict),
        and for each cell without one, in order, why (:func:`check_record`).
    """
    records: dict[str, dict[str, Any]] = {}
    missing: list[str] = []
    for cell in cells:
        rec, why = check_record(cell, runs, now, repo)
        if rec is None:
            missing.append(why)
        else:
            records[cell.name] = {**rec, "reuse": why}
    return records, missing


def run_cells(
    cells: Sequence[Cell],
    runs: Path,
    reuse: bool = False,
    progress: bool = True,
    log: Callable[[str], None] = lambda msg: None,
    repo: Path | None = None,
    workers: int = 0,
) -> dict[str, dict[str, Any]]:
    """Run cells in order, writing each record as soon as its cell finishes.

    Args:
        cells: The cells (:func:`plan_cells` order: needs first).
        runs: The runs folder.
        reuse: Skip cells whose record is valid (:func:`check_record`).
        progress: tqdm bars (stderr).
        log: Where to say what is run, reused or refused (one line each).
        repo: The git work tree (default the package's).
        workers: Spread each rollout cell's episodes over this many Ray tasks (0: in
            this process; :func:`agents.rollout.run_rollouts`). Records are the same.

    Returns:
        Cell name → record (reused or new), with ``"reuse"`` (the verdict, or ``""``).
    """
    now = provenance(repo)
    records: dict[str, dict[str, Any]] = {}
    bar = _bar(len(cells), "cells") if progress else None
    for cell in cells:
        rec = None
        if reuse:
            rec, why = check_record(cell, runs, now, repo)
            log(f"reused {cell.name}: {why}" if rec is not None else why)
        if rec is None:
            log(f"run {cell.name}")
            inputs = {n: records[n] for n in cell.needs}
            rec = write_record(run_cell(cell, runs, inputs, progress=progress, workers=workers), runs, now,
                               inputs, repo)  # fmt: skip
            rec["reuse"] = ""
        else:
            rec["reuse"] = why
        records[cell.name] = rec
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return records


def write_record(
    rec: dict[str, Any],
    runs: Path,
    now: Mapping[str, Any],
    inputs: Mapping[str, Mapping[str, Any]],
    repo: Path | None = None,
) -> dict[str, Any]:
    """Stamp a fresh :func:`run_cell` record and write it to its file.

    Args:
        rec: The record (changed in place and returned).
        runs: The runs folder.
        now: The session's :func:`amp_gym.provenance.provenance` (taken before the cell
            ran; marked dirty if the code changed meanwhile).
        inputs: The records the cell was made from (their digests are stored).
        repo: The git work tree (default the package's).
    """
    rec["provenance"] = _still(now, repo)
    rec["inputs"] = {n: _digest(_stored(r)) for n, r in inputs.items()}
    path = record_path(runs, rec["cell"]["name"])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_stored(rec), indent=1) + "\n")
    return rec


def _stored(rec: Mapping[str, Any]) -> dict[str, Any]:
    """A record as written to disk (without the session's ``reuse`` note)."""
    return {k: v for k, v in rec.items() if k != "reuse"}


def _still(start: Mapping[str, Any], repo: Path | None) -> dict[str, Any]:
    """The session's provenance, marked dirty when the code changed while the cell ran.

    Commits that leave :data:`amp_gym.provenance.CODE_PATHS` unchanged (docs, tests,
    scripts) do not count: the cell ran the code its provenance names.
    """
    state = git_state(repo)
    moved = state["commit"] != start["commit"] and not (
        state["commit"] and start["commit"] and same_code(start["commit"], state["commit"], repo)
    )
    if moved or state["dirty"] != start["dirty"]:
        return {**start, "dirty": True, "dirty_paths": ["(the code changed during the run)"]}
    return dict(start)


def run_cell(
    cell: Cell,
    runs: Path,
    inputs: Mapping[str, Mapping[str, Any]] | None = None,
    progress: bool = False,
    workers: int = 0,
) -> dict[str, Any]:
    """Run one cell and return its record (not written; :func:`run_cells` writes it).

    Plain arguments only, so that a worker process can run it.

    Args:
        cell: The cell.
        runs: The runs folder (training writes its model folder below it).
        inputs: The records of ``cell.needs``, by name.
        progress: A tqdm bar over the episodes.
        workers: Ray tasks for a rollout cell's episodes (0: in this process). A *fixed
            plan* cell always runs in this process: its agent is the replayed plan, an
            object, not a name a worker could make the agent from.

    Returns:
        ``{"version", "cell", "wall_s", "result"}``; ``result`` is the rollout's
        :meth:`RolloutReport.to_dict` or the training summary and learning curve.
    """
    inputs = dict(inputs or {})
    t0 = time.perf_counter()
    if cell.kind == "train":
        result = _train(cell, Path(runs))
    elif cell.kind == "rollout":
        result = _rollout(cell, Path(runs), inputs, progress, workers).to_dict()
    else:
        raise ValueError(f"cell {cell.name}: unknown kind {cell.kind!r}")
    record = {"version": RECORD_VERSION, "cell": cell.spec(), "wall_s": time.perf_counter() - t0,
              "result": result}  # fmt: skip
    return json.loads(json.dumps(record))  # what a reader of the file gets (lists, not tuples)


def _rollout(cell: Cell, runs: Path, inputs: Mapping[str, Mapping[str, Any]],
             progress: bool, workers: int = 0) -> RolloutReport:  # fmt: skip
    seeds = list(cell.seeds)
    if seeds != list(range(seeds[0], seeds[0] + len(seeds))):
        raise ValueError(f"cell {cell.name}: seeds must be consecutive")
    agent: Any = cell.agent
    kwargs = dict(cell.agent_kwargs)
    if cell.agent in ALGOS:  # the model of the training cell it needs
        result = inputs[cell.needs[0]]["result"]
        agent = str(runs / result["model"])
    elif cell.agent == "fixed plan":
        episodes = inputs[cell.needs[0]]["result"]["episodes"]
        agent = ReplayAgent({e["seed"]: e["actions"] for e in episodes})
    report = run_rollouts(
        cell.env_id,
        agent,
        n_episodes=len(seeds),
        seed=seeds[0],
        env_kwargs=cell.env_kwargs,
        agent_kwargs=kwargs if isinstance(agent, str) else None,
        progress=progress,
        workers=workers if isinstance(agent, str) else 0,  # an agent object runs here
    )
    from dataclasses import replace

    return replace(report, agent=cell.label or cell.agent, agent_kwargs=kwargs)


def _train(cell: Cell, runs: Path) -> dict[str, Any]:
    rel = model_dir(cell)
    out = runs / rel
    t = cell.train
    config = TrainConfig(
        algo=cell.agent,
        env=cell.env_id,
        timesteps=int(t["timesteps"]),
        seed=int(cast(int, cell.train_seed)),
        n_envs=int(t["n_envs"]),
        eval_freq=int(t["eval_freq"]),
        eval_episodes=int(t["eval_episodes"]),
        final_episodes=0,
        out=str(out),
        overwrite=True,  # a re-run cell (no valid record) retrains into its own folder
        no_progress=True,
        no_gif=True,
    )
    result = train(config)
    curve = learning_curve_data(out)
    ev, tr = curve["eval"], curve["train"]
    wall = _wall_at(ev["timesteps"], tr["timesteps"], tr.get("time_s", []))
    best = out / "best_model.zip"
    model = rel.with_suffix(".zip")  # the evaluated model, beside the git-ignored run folder
    shutil.copyfile(best if best.is_file() else out / "model.zip", runs / model)
    eval_curve = {"timesteps": ev["timesteps"], "success": ev["success"], "wall_s": wall}
    return {
        "summary": result.summary,
        "hyperparams": result.config["hyperparams"],
        "model": model.as_posix(),
        "eval_curve": eval_curve,
        "train_curve": _thin(tr),
        "to_level": steps_to_level(eval_curve, ex.SUCCESS_LEVEL),
    }


def model_dir(cell: Cell) -> Path:
    """A training cell's run folder below the records folder, ``models/<Task>_s<seed>``.

    The folder (monitor files, both checkpoints, plots) is git-ignored
    (``results/.gitignore``); the model the cell's rollouts evaluate is copied beside it as
    ``models/<Task>_s<seed>.zip`` (about 0.2 MB for the 64×64 policies), which is committed
    with the record. ``<Task>`` is :func:`agents.experiments.task_name` of the env id, so
    each action space of a task (``PushBoxLowLevel``) has its own.
    """
    return Path("models") / f"{task_name(cell.env_id)}_s{cell.train_seed}"


def _wall_at(steps: Sequence[int], train_steps: Sequence[int], train_t: Sequence[float],
             ) -> list[float | None]:  # fmt: skip
    """Wall-clock (s since the training envs started) at each eval's env step count."""
    import numpy as np

    if not train_t or not train_steps:
        return [None] * len(steps)
    return [float(x) for x in np.interp(steps, train_steps, train_t)]


def _thin(tr: Mapping[str, Sequence[Any]], n_points: int = 200) -> dict[str, list[Any]]:
    """Every k-th training episode (rolling success over the episodes in between)."""
    n = len(tr["timesteps"])
    k = max(1, -(-n // n_points))
    success = [float(v or 0) for v in tr["success"]]
    out: dict[str, list[Any]] = {"timesteps": [], "success": [], "wall_s": []}
    times = tr.get("time_s", [None] * n)
    for i in range(k - 1, n, k):
        window = success[max(0, i - k + 1) : i + 1]
        out["timesteps"].append(tr["timesteps"][i])
        out["success"].append(sum(window) / len(window))
        out["wall_s"].append(times[i])
    return out


def steps_to_level(curve: Mapping[str, Sequence[Any]], level: float) -> dict[str, Any]:
    """The first periodic evaluation whose success rate reaches ``level``.

    Args:
        curve: ``{"timesteps": [...], "success": [...], "wall_s": [...]}``.
        level: Success rate in [0, 1].

    Returns:
        ``{"level", "env_steps", "wall_s"}``; the last two None when never reached.
    """
    for i, s in enumerate(curve.get("success", [])):
        if s is not None and s >= level:
            return {"level": level, "env_steps": int(curve["timesteps"][i]),
                    "wall_s": curve["wall_s"][i]}  # fmt: skip
    return {"level": level, "env_steps": None, "wall_s": None}


# ----------------------------------------------------------------------------- plan


def estimate_s(cell: Cell, runs: Path) -> float:
    """Estimated wall time of a cell, s.

    Scaled from the cell's record when there is one (at any commit), else a rough guess
    from older measurements.
    """
    rec = read_record(runs, cell.name)
    if rec is not None and rec.get("wall_s"):
        old = rec.get("cell", {})
        if cell.kind == "train":
            done = max(int(old.get("train", {}).get("timesteps", 1)), 1)
            return float(rec["wall_s"]) * int(cell.train["timesteps"]) / done
        n_old = max(len(old.get("seeds", ())), 1)
        return float(rec["wall_s"]) * len(cell.seeds) / n_old
    task = task_name(cell.env_id)
    if cell.kind == "train":
        t = cell.train
        n_eval = int(t["timesteps"]) // max(int(t["eval_freq"]), 1) * int(t["eval_episodes"])
        base, speedup = _guess_space(task)
        ppo_ep = _GUESS_EPISODE_S.get(base, {}).get("maskable_ppo", _GUESS_DEFAULT_EPISODE_S)
        rate = _GUESS_TRAIN_STEPS_PER_S.get(base, 10.0) * speedup
        return int(t["timesteps"]) / rate + n_eval * ppo_ep
    agent = {"fixed plan": "greedy", "ppo": "maskable_ppo"}.get(cell.agent, cell.agent)
    base, _ = _guess_space(task)
    per = _GUESS_EPISODE_S.get(base, {}).get(agent, _GUESS_DEFAULT_EPISODE_S)
    return per * len(cell.seeds)


def _guess_space(task: str) -> tuple[str, float]:
    """``"PushBoxLowLevel"`` → ``("PushBox", 10.0)``: the AMP task and the guessed speed-up."""
    for suffix, speedup in _GUESS_SPACE_SPEEDUP.items():
        if task.endswith(suffix):
            return task.removesuffix(suffix), speedup
    return task, 1.0


def _bar(total: int, desc: str) -> Any:
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="cell")
