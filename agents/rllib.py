"""RLlib PPO with action masks on amp_gym envs: training as a library function, and its agent.

:func:`train_rllib` is what ``train.py --backend rllib`` runs. RLlib's env runners (Ray
actors, ``workers`` of them; 0 samples in this process) each build their own env from
plain data (:func:`make_masked_env` of the env id and keywords), so the PyBullet client is
created inside the worker and never crosses a process. The policy is
:class:`~agents.rllib_module.MaskedPPOTorchRLModule` on :class:`~amp_gym.wrappers.DictActionMask`
observations. The run writes the outputs of the SB3 path (``train.py``) in its output
folder: ``checkpoint/`` (RLlib's ``Algorithm.save_to_path``), ``progress.csv`` (one row per
training iteration), ``evaluations.npz`` (periodic evaluations, SB3 ``EvalCallback``
layout), ``learning_curve.png``, ``eval.md`` / ``eval.json`` (a held-out evaluation with
the rollout tool, masked, deterministic) and ``config.json``.
"""

from __future__ import annotations

import csv
import math
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from agents.base import Agent, action_mask
from agents.training import (
    EVAL_SEED_OFFSET,
    FINAL_SEED_OFFSET,
    N_EVALS,
    TrainResult,
    check_at_least,
    finish_run,
)
from amp_gym.errors import InvalidOption

if TYPE_CHECKING:
    from gymnasium import spaces

__all__ = [
    "OUTPUT_FILES",
    "RLLIB_PPO_PARAMS",
    "RLlibAgent",
    "make_masked_env",
    "train_rllib",
    "build_masked_ppo",
]

#: PPO's hyper-parameters (``PPOConfig.training`` keywords; the SB3 path's values).
RLLIB_PPO_PARAMS: dict[str, Any] = {
    "train_batch_size_per_learner": 512,
    "minibatch_size": 64,
    "num_epochs": 10,
    "lr": 3e-4,
    "gamma": 0.98,
    "lambda_": 0.95,
    "entropy_coeff": 0.01,
}
_ENV_NAME = "amp_gym_dict_action_mask"  # RLlib's name for make_masked_env
_HIDDEN = [64, 64]  # policy and value networks (the SB3 path's net_arch)
#: What a run writes in its output folder (name → description), as ``train.py`` lists it.
OUTPUT_FILES = {
    "checkpoint": "the final policy (RLlib Algorithm.save_to_path)",
    "progress.csv": "one row per training iteration",
    "evaluations.npz": "periodic evaluations (SB3 EvalCallback layout)",
    "learning_curve.png": "training and evaluation returns and success rates",
    "eval.md": "held-out evaluation of the final policy (table)",
    "eval.json": "held-out evaluation of the final policy (JSON)",
    "config.json": "arguments, hyper-parameters, summary, versions",
}
_PROGRESS_COLUMNS = (
    "iteration",
    "env_steps",
    "episodes",
    "episode_return_mean",
    "episode_len_mean",
    "success_rate",
    "time_s",
)


def make_masked_env(env_config: Mapping[str, Any]) -> Any:
    """The env an RLlib env runner builds: ``DictActionMask(make_env(id, kwargs))``.

    Args:
        env_config: ``{"env_id": str, "env_kwargs": dict}`` (plain data: it is sent to the
            workers, which build the env, and its PyBullet client, themselves).
    """
    from agents.rollout import make_env
    from amp_gym.wrappers import DictActionMask

    return DictActionMask(make_env(env_config["env_id"], env_config.get("env_kwargs") or {}))


class RLlibAgent(Agent):
    """The deterministic masked policy of an RLlib module, as an :class:`Agent`.

    It acts on the raw env (the rollout tool's), building the ``DictActionMask`` dict from
    ``obs`` and ``info["action_mask"]``, and returns the valid action of highest logit.

    Args:
        module: A :class:`~agents.rllib_module.MaskedPPOTorchRLModule`.
        n_actions: Size of the ``Discrete`` action space.
        name: The name in tables.
    """

    name = "rllib_ppo"

    def __init__(self, module: Any, n_actions: int, name: str = "rllib_ppo") -> None:
        self.module = module
        self.n_actions = int(n_actions)
        self.name = name  # type: ignore[misc]

    def act(self, obs: Any, info: Mapping[str, Any]) -> int:
        """The valid slot of highest logit (slot 0, the env's no-op, when none is valid)."""
        import torch
        from ray.rllib.core.columns import Columns

        mask = action_mask(info, self.n_actions)
        if not mask.any():
            return 0
        batch = {
            Columns.OBS: {
                "observations": torch.as_tensor(np.asarray(obs, dtype=np.float32)[None]),
                "action_mask": torch.as_tensor(mask.astype(np.float32)[None]),
            }
        }
        with torch.no_grad():
            logits = self.module.forward_inference(batch)[Columns.ACTION_DIST_INPUTS][0]
        return int(torch.argmax(logits).item())


def train_rllib(
    env_id: str,
    seed: int = 0,
    timesteps: int = 20_000,
    eval_freq: int | None = None,
    eval_episodes: int = 5,
    out_dir: str | Path | None = None,
    workers: int = 1,
    address: str | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    final_episodes: int = 20,
    hyperparams: Mapping[str, Any] | None = None,
    num_cpus: int | None = None,
    command: str | None = None,
) -> TrainResult:
    """Train masked PPO with RLlib, evaluate with the mask, write the outputs.

    Args:
        env_id: A registered amp_gym id (``amp_gym/PushBox-v1``).
        seed: Seed of RLlib (modules, env runners' env seeds); evaluations use seeds
            ``seed + 1000 + i`` (periodic) and ``seed + 10000 + i`` (final table).
        timesteps: Training env steps (all env runners together); training stops at the
            first iteration that reaches it.
        eval_freq: Evaluate every this many env steps (``None``: ``timesteps / 5``; ``<= 0``
            disables), at the end of the iteration that crosses it.
        eval_episodes: Episodes per periodic evaluation.
        out_dir: Output folder (default ``runs/rllib_ppo_<Task>_s<seed>``).
        workers: RLlib env runners (Ray actors, one CPU each); 0 samples in this process.
        address: A Ray cluster to join (else ``RAY_ADDRESS``, else a local Ray bound to
            localhost with ``max(workers, 1)`` CPUs, or ``num_cpus``).
        env_kwargs: Env keyword arguments.
        final_episodes: Episodes of the final evaluation table (0: none).
        hyperparams: Overrides of :data:`RLLIB_PPO_PARAMS` (``PPOConfig.training`` keywords).
        num_cpus: CPUs of the local Ray.
        command: The command line recorded in ``config.json`` (default: this process's
            arguments after ``python train.py``).

    Returns:
        The summary and ``config.json``'s content; the summary has ``env_steps_per_s`` (training
        wall time only), ``n_masked_actions`` (actions the env runners sent whose mask was 0
        while some action was valid: 0 for a correct masking) and the final evaluation.

    Raises:
        InvalidOption: A bad value (named), env id, env keyword or hyper-parameter, or an
            unreachable ``address``.
        DependencyNotInstalled: Ray / RLlib is missing (names ``pip install "amp_gym[ray]"``).
    """
    from agents.rollout import make_env, run_rollouts
    from amp_gym.parallel import ray_session, require_ray

    check_at_least(
        ("--timesteps", timesteps, 1),
        ("--workers", workers, 0),
        ("--eval-episodes", eval_episodes, 1),
        ("--final-episodes", final_episodes, 0),
    )
    require_ray("--backend rllib")
    env_kwargs = dict(env_kwargs or {})
    probe = make_env(env_id, env_kwargs)  # fail fast, in-process, on a bad id or keyword
    n_actions = int(cast("spaces.Discrete", probe.action_space).n)  # amp_gym: Discrete
    probe.close()
    hyper = {**RLLIB_PPO_PARAMS, **dict(hyperparams or {})}
    env_name = env_id.split(":")[-1].split("/")[-1]
    out = Path(out_dir or f"runs/rllib_ppo_{env_name}_s{seed}")
    out.mkdir(parents=True, exist_ok=True)
    eval_every = eval_freq if eval_freq is not None else max(timesteps // N_EVALS, 1)

    with ray_session("--backend rllib", address, num_cpus or max(workers, 1)):
        algo = build_masked_ppo(env_id, env_kwargs, seed, workers, hyper)
        try:
            rows, evals, train_s = _train_loop(
                algo, env_id, env_kwargs, n_actions, seed, timesteps, eval_every, eval_episodes
            )
            n_masked, n_no_valid, n_received = _masked_action_counts(algo)
            checkpoint = Path(algo.save_to_path(str((out / "checkpoint").resolve())))
            agent = RLlibAgent(algo.get_module(), n_actions)
        finally:
            algo.stop()
    _write_progress(out / "progress.csv", rows)
    _write_evaluations(out / "evaluations.npz", evals)
    _plot_learning_curve(rows, evals, out / "learning_curve.png", f"RLlib PPO on {env_id}")

    report = None
    if final_episodes > 0:
        report = run_rollouts(
            env_id,
            agent,
            n_episodes=final_episodes,
            seed=seed + FINAL_SEED_OFFSET,
            env_kwargs=env_kwargs,
        )
    n_steps = rows[-1]["env_steps"] if rows else 0
    summary: dict[str, Any] = {
        "algo": "rllib_ppo",
        "backend": "rllib",
        "env": env_id,
        "seed": seed,
        "workers": workers,
        "timesteps": n_steps,
        "iterations": len(rows),
        "train_time_s": round(train_s, 1),
        "env_steps_per_s": round(n_steps / train_s, 1) if train_s > 0 else None,
        "n_masked_actions": n_masked,
        "n_no_valid_action": n_no_valid,
        "n_actions_received": n_received,
        "checkpoint": str(checkpoint),
        "out": str(out),
    }
    if evals["timesteps"]:
        summary["best_eval_success"] = float(np.max(np.mean(evals["successes"], axis=1)))
    if report is not None:
        summary.update(report.headline())
    args = {
        "env": env_id,
        "seed": seed,
        "timesteps": timesteps,
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "workers": workers,
        "address": address,
        "env_kwargs": env_kwargs,
        "final_episodes": final_episodes,
    }
    how = (
        f"Trained {summary['timesteps']} env steps in {summary['train_time_s']} s "
        f"({summary['env_steps_per_s']} env steps/s, {summary['workers']} env runners, "
        f"{summary['n_masked_actions']} masked actions sent), deterministic masked actions"
    )

    def files() -> list[str]:
        return [name for name in OUTPUT_FILES if name == "config.json" or (out / name).exists()]

    if command is None:
        command = "python train.py " + " ".join(sys.argv[1:])
    return finish_run(out, args, hyper, summary, report, "RLlib PPO (masked)", how, files,
                      command)  # fmt: skip


def build_masked_ppo(
    env_id: str,
    env_kwargs: Mapping[str, Any] | None = None,
    seed: int = 0,
    workers: int = 1,
    hyperparams: Mapping[str, Any] | None = None,
) -> Any:
    """RLlib's masked-PPO ``Algorithm`` of :func:`train_rllib`, built but not trained.

    Ray must be running (:func:`amp_gym.parallel.ray_session`); the caller calls
    ``algo.train()`` and ``algo.stop()``.

    Args:
        env_id: Env id.
        env_kwargs: Env keyword arguments.
        seed: RLlib's seed.
        workers: Env runners (0: sample in this process).
        hyperparams: Overrides of :data:`RLLIB_PPO_PARAMS`.

    Raises:
        InvalidOption: An unknown hyper-parameter.
    """
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec
    from ray.tune.registry import register_env

    from agents.rllib_module import MaskedPPOTorchRLModule

    register_env(_ENV_NAME, make_masked_env)  # in the cluster's registry: workers find it
    config = (
        PPOConfig()
        .environment(
            env=_ENV_NAME,
            env_config={"env_id": env_id, "env_kwargs": dict(env_kwargs or {})},
            # RLlib's env check steps random, unmasked actions (ray #27987): off.
            disable_env_checking=True,
        )
        .framework("torch")
        .env_runners(num_env_runners=workers, num_envs_per_env_runner=1, num_cpus_per_env_runner=1)
        .learners(num_learners=0)
        .rl_module(
            rl_module_spec=RLModuleSpec(
                module_class=MaskedPPOTorchRLModule,
                model_config={"fcnet_hiddens": _HIDDEN, "vf_share_layers": False},
            )
        )
        .callbacks(on_episode_end=_log_success)
        .debugging(seed=seed, log_level="ERROR")
        .reporting(metrics_num_episodes_for_smoothing=20)
    )
    try:
        config = config.training(**{**RLLIB_PPO_PARAMS, **dict(hyperparams or {})})
    except TypeError as exc:
        raise InvalidOption(f"-params: {str(exc).splitlines()[0]}") from exc
    return config.build_algo()


def _log_success(*, episode: Any, metrics_logger: Any = None, **_: Any) -> None:
    """RLlib callback: the episode's ``info["is_success"]`` as the metric ``success_rate``."""
    if metrics_logger is None:
        return
    infos = episode.get_infos()
    last = infos[-1] if len(infos) else {}
    metrics_logger.log_value("success_rate", float(bool(last.get("is_success", False))))


def _train_loop(
    algo: Any,
    env_id: str,
    env_kwargs: dict[str, Any],
    n_actions: int,
    seed: int,
    timesteps: int,
    eval_every: int,
    eval_episodes: int,
) -> tuple[list[dict[str, Any]], dict[str, list], float]:
    """Iterate ``algo.train()`` up to ``timesteps`` env steps; evaluate when due.

    Returns:
        (progress rows, periodic evaluations, training wall time in s without evaluations).
    """
    from agents.rollout import run_rollouts

    rows: list[dict[str, Any]] = []
    evals: dict[str, list] = {"timesteps": [], "results": [], "ep_lengths": [], "successes": []}
    train_s, n_steps, next_eval = 0.0, 0, eval_every if eval_every > 0 else math.inf
    while n_steps < timesteps:
        t0 = time.perf_counter()
        result = algo.train()
        train_s += time.perf_counter() - t0
        runners = result.get("env_runners", {})
        n_steps = int(runners.get("num_env_steps_sampled_lifetime", n_steps))
        rows.append(
            {
                "iteration": len(rows) + 1,
                "env_steps": n_steps,
                "episodes": int(runners.get("num_episodes_lifetime", 0)),
                "episode_return_mean": _number(runners.get("episode_return_mean")),
                "episode_len_mean": _number(runners.get("episode_len_mean")),
                "success_rate": _number(runners.get("success_rate")),
                "time_s": round(train_s, 3),
            }
        )
        if n_steps >= next_eval:
            agent = RLlibAgent(algo.get_module(), n_actions)
            report = run_rollouts(
                env_id, agent, eval_episodes, seed + EVAL_SEED_OFFSET, env_kwargs=env_kwargs
            )
            evals["timesteps"].append(n_steps)
            evals["results"].append([e.episode_return for e in report.episodes])
            evals["ep_lengths"].append([e.n_steps for e in report.episodes])
            evals["successes"].append([e.success for e in report.episodes])
            while next_eval <= n_steps:
                next_eval += eval_every
    return rows, evals, train_s


def _masked_action_counts(algo: Any) -> tuple[int, int, int]:
    """Sum of the ``DictActionMask`` counters over every env runner's envs."""
    per_runner = algo.env_runner_group.foreach_env_runner(_runner_counts, local_env_runner=True)
    totals = np.sum(np.array([c for c in per_runner if c is not None]).reshape(-1, 3), axis=0)
    return int(totals[0]), int(totals[1]), int(totals[2])


def _runner_counts(env_runner: Any) -> tuple[int, int, int] | None:
    env = getattr(env_runner, "env", None)
    if env is None:
        return None
    counts = [0, 0, 0]
    for sub in getattr(env.unwrapped, "envs", ()):
        for i, name in enumerate(("n_masked_actions", "n_no_valid_action", "n_actions_received")):
            counts[i] += int(sub.get_wrapper_attr(name))
    return counts[0], counts[1], counts[2]


def _number(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _write_progress(path: Path, rows: list[dict[str, Any]]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=_PROGRESS_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def _write_evaluations(path: Path, evals: dict[str, list]) -> None:
    if evals["timesteps"]:
        arrays: dict[str, Any] = {k: np.asarray(v) for k, v in evals.items()}
        np.savez(path, **arrays)  # (typed Any: numpy's stub lets ** reach allow_pickle)


def _plot_learning_curve(
    rows: list[dict[str, Any]], evals: dict[str, list], png: Path, title: str
) -> None:
    """Training (per iteration, RLlib's smoothed means) and evaluation return and success."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_r, ax_s) = plt.subplots(1, 2, figsize=(10, 3.6))
    steps = [r["env_steps"] for r in rows]
    ax_r.plot(steps, [r["episode_return_mean"] for r in rows], ".-", label="train (mean of 20)")
    ax_s.plot(steps, [r["success_rate"] for r in rows], ".-", label="train (mean of 20)")
    if evals["timesteps"]:
        results = np.asarray(evals["results"], dtype=np.float64)
        ax_r.errorbar(
            evals["timesteps"], results.mean(1), yerr=results.std(1), fmt="o-", label="eval"
        )
        ax_s.plot(evals["timesteps"], np.mean(evals["successes"], axis=1), "o-", label="eval")
    for ax, label in ((ax_r, "episode return"), (ax_s, "success rate")):
        ax.set_xlabel("env steps")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    ax_s.set_ylim(-0.05, 1.05)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
