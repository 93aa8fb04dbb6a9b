"""Training an SB3 agent on an amp_gym env: a typed :class:`TrainConfig` in, a run folder out.

:func:`train` is what ``python train.py`` runs (``train.py`` parses its flags into a
:class:`TrainConfig`) and what ``scripts/make_results.py`` calls for its training cells. The
run folder receives ``model.zip``, ``best_model.zip`` (best periodic evaluation),
``evaluations.npz``, ``monitor/*.monitor.csv`` (training episodes), ``learning_curve.png``,
``eval.md`` / ``eval.json`` (a held-out evaluation of the final model with the rollout tool),
``rollout.gif`` and ``config.json`` (:data:`OUTPUT_FILES`); ``backend="rllib"`` runs
:func:`agents.rllib.train_rllib` instead. Everything is checked before anything is written,
and a previous run's files are never deleted unless ``overwrite`` is set.
"""

from __future__ import annotations

import csv
import functools
import json
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from amp_gym.errors import InvalidOption

if TYPE_CHECKING:
    from agents.rollout import RolloutReport

__all__ = [
    "DEFAULT_ENV",
    "DEFAULT_N_ENVS",
    "DEFAULT_TIMESTEPS",
    "EVAL_SEED_OFFSET",
    "FINAL_SEED_OFFSET",
    "HYPERPARAMS",
    "N_EVALS",
    "OUTPUT_FILES",
    "BACKENDS",
    "TrainConfig",
    "TrainResult",
    "check_at_least",
    "finish_run",
    "learning_curve_data",
    "plot_learning_curve",
    "train",
    "VEC_ENVS",
]

DEFAULT_ENV = "amp_gym/PushBox-v1"
#: Default budget of a no-argument run: 20,000 env steps, which MaskablePPO rounds up to
#: 20,480 (whole rollouts of 2 envs × 256 steps). What that costs in wall time depends on the
#: env's speed: see the README's "Numbers" section for the measured env steps per second.
DEFAULT_TIMESTEPS = 20_000
DEFAULT_N_ENVS = 2
N_EVALS = 5  # periodic evaluations in a run when eval_freq is not given
EVAL_SEED_OFFSET = 1_000  # periodic-evaluation envs use seeds seed + 1000, ...
FINAL_SEED_OFFSET = 10_000  # the final evaluation table uses seeds seed + 10000, ...
_LOG_EVERY_S = 60.0  # without a terminal, a progress line at least this often (and every 10%)

#: What a run writes into its folder (deleted first by ``overwrite``, nothing else is).
OUTPUT_FILES = {
    "model.zip": "the final model (amp-gym rollout --agent PATH)",
    "best_model.zip": "the model of the best periodic evaluation",
    "evaluations.npz": "periodic evaluations (SB3 EvalCallback)",
    "learning_curve.png": "training and evaluation returns and success rates",
    "eval.md": "held-out evaluation of the final model (table)",
    "eval.json": "held-out evaluation of the final model (JSON)",
    "rollout.gif": "the first held-out episode",
    "config.json": "arguments, hyper-parameters, summary, versions",
}


def _ppo_params() -> dict[str, Any]:
    """PPO's hyper-parameters, shared by MaskablePPO (a fresh dict each call)."""
    return {
        "n_steps": 256,
        "batch_size": 64,
        "n_epochs": 10,
        "learning_rate": 3e-4,
        "gamma": 0.98,
        "gae_lambda": 0.95,
        "ent_coef": 0.01,
        "policy_kwargs": {"net_arch": [64, 64]},
    }


#: Hyper-parameters per algorithm (overridden by :attr:`TrainConfig.hyperparams`).
HYPERPARAMS: dict[str, dict[str, Any]] = {
    "maskable_ppo": _ppo_params(),
    "ppo": _ppo_params(),
    "dqn": {
        "learning_rate": 1e-3,
        "buffer_size": 50_000,
        "learning_starts": 500,
        "batch_size": 64,
        "gamma": 0.98,
        "train_freq": 4,
        "target_update_interval": 500,
        "exploration_fraction": 0.3,
        "exploration_final_eps": 0.05,
        "policy_kwargs": {"net_arch": [64, 64]},
    },
}


VEC_ENVS = ("dummy", "subproc")  # TrainConfig.vec_env
BACKENDS = ("sb3", "rllib")  # TrainConfig.backend


@dataclass(frozen=True)
class TrainConfig:
    """One training run: ``train.py``'s flags as data (field ``x_y`` is flag ``--x-y``).

    The field order is ``train.py``'s, so ``config.json``'s ``args`` lists them as the
    parser does. Counts are checked on construction.

    Attributes:
        algo: ``"maskable_ppo"``, ``"ppo"`` or ``"dqn"`` (:data:`agents.sb3.ALGOS`).
        env: Env id (registered, or ``module:Id``).
        timesteps: Training env steps, all envs together (SB3 rounds up to whole rollouts).
        seed: Seed of the model and the envs (training env ``i`` resets with ``seed + i``).
        n_envs: Training envs.
        vec_env: ``"subproc"`` or ``"dummy"`` VecEnv when ``n_envs > 1``.
        eval_freq: Evaluate every this many env steps (None: ``timesteps // N_EVALS``;
            ``<= 0`` disables periodic evaluation).
        eval_episodes: Episodes per periodic evaluation (seeds ``seed + EVAL_SEED_OFFSET``…).
        n_eval_envs: Envs of the periodic evaluation.
        final_episodes: Episodes of the final evaluation table (seeds
            ``seed + FINAL_SEED_OFFSET``…; 0: none).
        env_kwargs: Env keyword arguments.
        hyperparams: Overrides of :data:`HYPERPARAMS`.
        out: Output folder (None: ``runs/ALGO_ENV_sSEED``, or a new ``…-N`` when it holds
            files).
        overwrite: Reuse an output folder that holds a run (its run files deleted first).
        device: torch device.
        torch_threads: torch intra-op threads.
        no_progress: No progress bar or progress lines on stderr.
        no_gif: Do not write ``rollout.gif``.
        verbose: SB3 verbosity (0, 1, 2).
        backend: ``"sb3"``, or ``"rllib"`` (:func:`agents.rllib.train_rllib`).
        workers: RLlib env runners (rllib backend).
        address: Ray cluster (rllib backend; None: ``RAY_ADDRESS``).

    Raises:
        InvalidOption: A count below its minimum or an unknown ``vec_env`` / ``backend``,
            naming the flag.
    """

    algo: str = "maskable_ppo"
    env: str = DEFAULT_ENV
    timesteps: int = DEFAULT_TIMESTEPS
    seed: int = 0
    n_envs: int = DEFAULT_N_ENVS
    vec_env: str = "subproc"
    eval_freq: int | None = None
    eval_episodes: int = 5
    n_eval_envs: int = 1
    final_episodes: int = 20
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    hyperparams: Mapping[str, Any] = field(default_factory=dict)
    out: str | None = None
    overwrite: bool = False
    device: str = "cpu"
    torch_threads: int = 1
    no_progress: bool = False
    no_gif: bool = False
    verbose: int = 0
    backend: str = "sb3"
    workers: int = 1
    address: str | None = None

    def __post_init__(self) -> None:  # noqa: D105
        for flag, value, choices in (
            ("--vec-env", self.vec_env, VEC_ENVS),
            ("--backend", self.backend, BACKENDS),
        ):
            if value not in choices:
                raise InvalidOption(f"{flag}: expected one of {', '.join(choices)}, got {value!r}")
        if self.backend == "sb3":  # train_rllib checks its own counts
            check_at_least(
                ("--timesteps", self.timesteps, 1),
                ("--n-envs", self.n_envs, 1),
                ("--n-eval-envs", self.n_eval_envs, 1),
                ("--eval-episodes", self.eval_episodes, 1),
                ("--final-episodes", self.final_episodes, 0),
            )


@dataclass(frozen=True)
class TrainResult:
    """What a run returns (and wrote to its folder).

    Attributes:
        summary: The run's summary (printed by ``train.py``; ``files`` lists what it wrote,
            relative to ``summary["out"]``).
        config: ``config.json``: ``args``, ``hyperparams``, ``summary``, ``versions``,
            ``command``.
    """

    summary: dict[str, Any]
    config: dict[str, Any]


def check_at_least(*checks: tuple[str, int, int]) -> None:
    """Check integer options against their minimum.

    Args:
        checks: ``(flag, value, minimum)`` triples, checked in order.

    Raises:
        InvalidOption: The first value below its minimum, naming its flag.
    """
    for flag, value, low in checks:
        if value < low:
            raise InvalidOption(f"{flag}: expected an integer >= {low}, got {value}")


def train(config: TrainConfig, command: str | None = None) -> TrainResult:
    """Train, evaluate and write the run folder.

    Args:
        config: The run.
        command: The command line recorded in ``config.json`` (default: this process's
            arguments after ``python train.py``).

    Returns:
        The summary and ``config.json``'s content.

    Raises:
        InvalidOption: A bad env id, env keyword, hyper-parameter or output folder (nothing
            is written then).
        DependencyNotInstalled: torch / SB3 / sb3-contrib (or Ray for ``rllib``) is missing.
    """
    command = command if command is not None else "python train.py " + " ".join(sys.argv[1:])
    if config.backend == "rllib":  # RLlib PPO with masks
        from agents.rllib import train_rllib

        return train_rllib(
            config.env, config.seed, config.timesteps, config.eval_freq, config.eval_episodes,
            config.out, config.workers, config.address, config.env_kwargs,
            config.final_episodes, config.hyperparams, command=command,
        )  # fmt: skip
    return _train_sb3(config, command)


def _train_sb3(config: TrainConfig, command: str) -> TrainResult:
    from agents.sb3 import SB3Agent, algo_class

    cls = algo_class(config.algo)  # DependencyNotInstalled (with the pip command) before torch

    import torch
    from sb3_contrib.common.maskable.callbacks import MaskableEvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from agents.rollout import make_env, run_rollouts
    from amp_gym.cli import check_env_id

    torch.set_num_threads(max(config.torch_threads, 1))
    # Everything is checked before the disk is touched: env id, env keywords, parameters.
    check_env_id(config.env, masks=config.algo == "maskable_ppo")
    hyper = {**HYPERPARAMS[config.algo], **config.hyperparams}
    probe = make_env(config.env, config.env_kwargs)  # in-process: a bad keyword fails here
    try:
        if config.algo == "maskable_ppo" and not hasattr(probe.action_space, "n"):
            raise InvalidOption(
                f"--env {config.env!r}: a {probe.action_space} action space, not slots with "
                "masks, which MaskablePPO needs; train it with --algo ppo"
            )
        policy = "MultiInputPolicy" if _is_dict_space(probe.observation_space) else "MlpPolicy"
        _make_model(cls, policy, DummyVecEnv([lambda: probe]), config, hyper)
    finally:
        probe.close()
    out = _output_folder(config)

    out.mkdir(parents=True, exist_ok=True)
    monitor_dir = out / "monitor"
    if config.overwrite:  # only what a run writes; _output_folder refused a full folder otherwise
        for old in [*monitor_dir.glob("*.monitor.csv"), *(out / n for n in OUTPUT_FILES)]:
            old.unlink(missing_ok=True)

    env_fn = functools.partial(make_env, config.env, dict(config.env_kwargs))
    subproc = config.n_envs > 1 and config.vec_env == "subproc"
    train_env = make_vec_env(
        env_fn,
        n_envs=config.n_envs,
        seed=config.seed,
        vec_env_cls=SubprocVecEnv if subproc else DummyVecEnv,
        monitor_dir=str(monitor_dir),
        monitor_kwargs={"info_keywords": ("is_success",)},
    )
    model = _make_model(cls, policy, train_env, config, hyper)
    total = _real_total(model, config.timesteps)

    callbacks = []
    eval_env = None
    eval_freq = (
        config.eval_freq if config.eval_freq is not None else max(config.timesteps // N_EVALS, 1)
    )
    if eval_freq > 0:
        eval_env = make_vec_env(
            env_fn,
            n_envs=config.n_eval_envs,
            seed=config.seed + EVAL_SEED_OFFSET,
            vec_env_cls=DummyVecEnv,
        )
        callbacks.append(
            MaskableEvalCallback(
                eval_env,
                eval_freq=max(eval_freq // config.n_envs, 1),  # in calls, one per n_envs steps
                n_eval_episodes=config.eval_episodes,
                best_model_save_path=str(out),
                log_path=str(out),
                deterministic=True,
                use_masking=config.algo == "maskable_ppo",
                verbose=config.verbose,
            )
        )

    # SB3 warns when the eval VecEnv type differs from the training one (it is fine here).
    warnings.filterwarnings("ignore", message="Training and eval env are not of the same type")
    if not config.no_progress:
        callbacks.append(_progress_callback(total, "train", tty=sys.stderr.isatty()))
        rounded = (
            ""
            if total == config.timesteps
            else f" ({config.timesteps:,} rounded up to whole rollouts)"
        )
        sys.stderr.write(
            f"train.py: {config.algo} on {config.env}, {total:,} env steps{rounded} → {out}\n"
        )
    t0 = time.perf_counter()
    try:
        model.learn(total_timesteps=config.timesteps, callback=callbacks)
    finally:
        train_s = time.perf_counter() - t0
        train_env.close()
        if eval_env is not None:
            eval_env.close()
    n_trained = int(model.num_timesteps)
    model.save(out / "model.zip")

    curve = plot_learning_curve(
        out, out / "learning_curve.png", title=f"{config.algo} on {config.env}"
    )

    report = None
    t1 = time.perf_counter()
    if config.final_episodes > 0:
        agent = SB3Agent(model, deterministic=True)
        agent.name = config.algo  # type: ignore[misc]
        if not config.no_progress:
            sys.stderr.write(
                f"train.py: final evaluation, {config.final_episodes} held-out episodes "
                f"(seeds {config.seed + FINAL_SEED_OFFSET}…)\n"
            )
        report = run_rollouts(
            config.env,
            agent,
            n_episodes=config.final_episodes,
            seed=config.seed + FINAL_SEED_OFFSET,
            env_kwargs=config.env_kwargs,
            gif_path=None if config.no_gif else out / "rollout.gif",
            progress=not config.no_progress and sys.stderr.isatty(),
        )
        if not config.no_progress:
            sys.stderr.write(
                f"train.py: final evaluation done in {time.perf_counter() - t1:.0f} s, "
                f"{report.n_successes}/{report.n_episodes} successes\n"
            )
    eval_s = time.perf_counter() - t1

    summary: dict[str, Any] = {
        "algo": config.algo,
        "env": config.env,
        "seed": config.seed,
        "timesteps": n_trained,
        "train_time_s": round(train_s, 1),
        "env_steps_per_s": round(n_trained / train_s, 1) if train_s > 0 else None,
        "final_eval_time_s": round(eval_s, 1),
        "out": str(out),
    }
    if report is not None:
        summary.update(report.headline())
    if curve:
        summary["best_eval_success"] = curve.get("best_eval_success")
    how = (
        f"Trained {summary['timesteps']} env steps in {summary['train_time_s']} s "
        f"({summary['env_steps_per_s']} env steps/s), deterministic actions"
    )

    def files() -> list[str]:
        return [
            *(n for n in OUTPUT_FILES if n == "config.json" or (out / n).is_file()),
            *(str(p.relative_to(out)) for p in sorted(monitor_dir.glob("*.monitor.csv"))),
        ]

    return finish_run(out, asdict(config), hyper, summary, report, f"`{config.algo}`", how,
                      files, command)  # fmt: skip


def finish_run(
    out: Path,
    args: dict[str, Any],
    hyper: Mapping[str, Any],
    summary: dict[str, Any],
    report: RolloutReport | None,
    title: str,
    how: str,
    files: Callable[[], list[str]],
    command: str,
) -> TrainResult:
    """Write a finished run's ``eval.md`` / ``eval.json`` (when evaluated) and ``config.json``.

    Shared by the SB3 and RLlib paths. ``eval.json`` takes the summary as it is; then
    ``summary["files"]`` becomes ``files()`` (what the run wrote, ``config.json`` included).

    Args:
        out: The run folder.
        args: The run's arguments (``config.json``'s ``args``).
        hyper: The hyper-parameters used.
        summary: The run's summary (``files`` is added to it).
        report: The final evaluation, or None.
        title: The agent in ``eval.md``'s heading.
        how: One sentence on the training (budget, rate), ``eval.md``'s first line.
        files: Lists the run's files, relative to ``out``.
        command: The command line recorded.

    Returns:
        The summary and ``config.json``'s content.
    """
    from agents.rollout import write_evaluation
    from amp_gym.provenance import package_versions

    config = {
        "args": args,
        "hyperparams": dict(hyper),
        "summary": summary,
        "versions": package_versions(),
        "command": command,
    }
    if report is not None:
        write_evaluation(out, report, summary, title, how)
    summary["files"] = files()
    (out / "config.json").write_text(json.dumps(config, indent=1, default=str) + "\n")
    return TrainResult(summary=summary, config=config)


def _make_model(cls: type, policy: str, venv: Any, config: TrainConfig, hyper: dict) -> Any:
    """The SB3 model; a parameter it rejects is an InvalidOption naming ``-params``."""
    try:
        return cls(
            policy, venv, seed=config.seed, verbose=config.verbose, device=config.device, **hyper
        )
    except (TypeError, ValueError, AssertionError) as exc:
        venv.close()
        raise InvalidOption(f"-params: {str(exc).strip() or type(exc).__name__}") from exc


def _output_folder(config: TrainConfig) -> Path:
    """Where the run goes, checked before anything is written.

    ``-f`` as given (refused if it holds files, unless --overwrite), else the first of
    ``runs/ALGO_ENV_sSEED``, ``…-2``, ``…-3`` that is empty or absent.
    """

    def holds_files(path: Path) -> bool:
        return path.is_dir() and any(path.iterdir())

    if config.out:
        out = Path(config.out)
        if out.exists() and not out.is_dir():
            raise InvalidOption(f"-f: {out} exists and is not a folder")
        if holds_files(out) and not config.overwrite:
            raise InvalidOption(
                f"-f: {out} already holds files (a previous run?); pass --overwrite to replace "
                "its run, or choose another folder"
            )
        return out
    env_name = config.env.split(":")[-1].split("/")[-1]
    base = Path("runs") / f"{config.algo}_{env_name}_s{config.seed}"
    out, n = base, 2
    while holds_files(out) and not config.overwrite:
        out, n = base.with_name(f"{base.name}-{n}"), n + 1
    if out.exists() and not out.is_dir():
        raise InvalidOption(f"output folder {out} exists and is not a folder; pass -f")
    return out


def _real_total(model: Any, timesteps: int) -> int:
    """The env steps (all envs together) ``model.learn(timesteps)`` will run.

    SB3 finishes its last rollout (on-policy: ``n_steps`` per env) or train-frequency
    chunk (off-policy), so the budget rounds up to a whole one.
    """
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
    from stable_baselines3.common.type_aliases import TrainFrequencyUnit

    if isinstance(model, OnPolicyAlgorithm):
        chunk = model.n_steps * model.n_envs
    elif getattr(model, "train_freq", None) is not None and (
        model.train_freq.unit == TrainFrequencyUnit.STEP
    ):
        chunk = model.train_freq.frequency * model.n_envs
    else:  # episodes: not known in advance (the progress total then grows)
        chunk = model.n_envs
    return -(-timesteps // chunk) * chunk


def _progress_callback(total: int, desc: str, tty: bool) -> Any:
    """An SB3 callback showing env steps done out of ``total`` at the true mean rate.

    The rate is env steps per second since training started (the summary's
    ``env_steps_per_s``, evaluations included), not a recent burst. On a terminal it is a
    tqdm bar on stderr; otherwise (stderr logged to a file) a line on stderr every 10% of
    the total and at least every minute.

    Args:
        total: The env steps the run will take (:func:`_real_total`).
        desc: Label of the bar or lines.
        tty: Whether stderr is a terminal.
    """
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        def _on_training_start(self) -> None:
            self.t0 = self.last_line = time.perf_counter()
            self.next_tenth = 1
            self.bar = None
            if tty:
                from tqdm.auto import tqdm

                self.bar = tqdm(total=total, desc=desc, unit="step", smoothing=0)

        def _on_step(self) -> bool:
            n = int(self.model.num_timesteps)
            if self.bar is not None:
                self.bar.total = max(self.bar.total, n)
                self.bar.update(n - self.bar.n)
                return True
            now = time.perf_counter()
            if n >= self.next_tenth * total / 10 or now - self.last_line >= _LOG_EVERY_S:
                self.last_line = now
                while self.next_tenth * total / 10 <= n:
                    self.next_tenth += 1
                elapsed = now - self.t0
                rate = n / elapsed if elapsed > 0 else float("nan")
                left = max(total - n, 0) / rate if rate > 0 else float("nan")
                sys.stderr.write(
                    f"{desc}: {n:,}/{total:,} env steps ({100 * n / total:.0f}%), "
                    f"{rate:.1f} env steps/s, {elapsed:.0f} s elapsed, ~{left:.0f} s left\n"
                )
                sys.stderr.flush()
            return True

        def _on_training_end(self) -> None:
            if self.bar is not None:
                self.bar.close()

    return Progress()


def plot_learning_curve(run_dir: Path, png: Path, title: str = "") -> dict[str, Any]:
    """Plot training (Monitor) and periodic-evaluation returns and success rates.

    Args:
        run_dir: A train.py output folder (``monitor/*.monitor.csv``, ``evaluations.npz``).
        png: Where to write the figure.
        title: Figure title.

    Returns:
        The plotted series: ``train`` (timesteps, return, success) and ``eval`` (timesteps,
        mean return, success rate) lists, and ``best_eval_success``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = learning_curve_data(run_dir)
    fig, (ax_r, ax_s) = plt.subplots(1, 2, figsize=(10, 3.6))
    tr, ev = series["train"], series["eval"]
    if tr["timesteps"]:
        ax_r.plot(tr["timesteps"], _rolling(tr["return"]), label="train (rolling mean)", color="C0")
        if any(v is not None for v in tr["success"]):
            ax_s.plot(
                tr["timesteps"],
                _rolling([float(v or 0) for v in tr["success"]]),
                label="train",
                color="C0",
            )
    if ev["timesteps"]:
        ax_r.errorbar(
            ev["timesteps"], ev["return"], yerr=ev["return_std"], fmt="o-", label="eval", color="C1"
        )
        if ev["success"]:
            ax_s.plot(ev["timesteps"], ev["success"], "o-", label="eval", color="C1")
    ax_r.set_xlabel("env steps")
    ax_r.set_ylabel("episode return")
    ax_s.set_xlabel("env steps")
    ax_s.set_ylabel("success rate")
    ax_s.set_ylim(-0.05, 1.05)
    for ax in (ax_r, ax_s):
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    series["best_eval_success"] = max(ev["success"]) if ev["success"] else None
    return series


def learning_curve_data(run_dir: Path) -> dict[str, Any]:
    """Training episodes from the Monitor CSVs (ordered by wall time) and evaluations."""
    import numpy as np

    rows = []
    for path in sorted(Path(run_dir, "monitor").glob("*.monitor.csv")):
        with path.open() as f:
            next(f)  # the '#{"t_start": ...}' header line
            for row in csv.DictReader(f):
                succ = row.get("is_success")
                rows.append((float(row["t"]), int(row["l"]), float(row["r"]), _to_bool(succ)))
    rows.sort()
    steps = np.cumsum([r[1] for r in rows]).tolist()
    train = {
        "timesteps": steps,
        "return": [r[2] for r in rows],
        "success": [r[3] for r in rows],
        "time_s": [r[0] for r in rows],  # wall time since the env's Monitor started, s
    }
    ev: dict[str, list] = {"timesteps": [], "return": [], "return_std": [], "success": []}
    npz = Path(run_dir, "evaluations.npz")
    if npz.is_file():
        data = np.load(npz)
        ev["timesteps"] = data["timesteps"].tolist()
        ev["return"] = data["results"].mean(axis=1).tolist()
        ev["return_std"] = data["results"].std(axis=1).tolist()
        if "successes" in data and data["successes"].size:
            ev["success"] = data["successes"].mean(axis=1).tolist()
    return {"train": train, "eval": ev}


def _is_dict_space(space: Any) -> bool:
    import gymnasium as gym

    return isinstance(space, gym.spaces.Dict)


def _rolling(values: Sequence[float], window: int = 20) -> list[float]:
    import numpy as np

    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return []
    c = np.cumsum(np.insert(v, 0, 0.0))
    n = np.minimum(np.arange(1, v.size + 1), window)
    return ((c[1:] - c[np.arange(1, v.size + 1) - n]) / n).tolist()


def _to_bool(text: str | None) -> bool | None:
    if text is None or text == "":
        return None
    return text.strip() in ("True", "true", "1", "1.0")
