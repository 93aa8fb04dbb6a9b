"""Train an SB3 agent to sequence AMP primitives (MaskablePPO on PushBox by default).

    python train.py                                   # MaskablePPO, amp_gym/PushBox-v1, ≤ 10 min
    python train.py --algo ppo --env amp_gym/PivotBlock-v1 --timesteps 50000 --n-envs 2
    python train.py --env-kwargs mass:2.0 -params n_steps:64 -f runs/heavy

Flag names follow rl-baselines3-zoo (``--algo --env -n/--n-timesteps --seed --n-envs
--vec-env --eval-freq --eval-episodes --n-eval-envs --env-kwargs -params -f``). The output
folder (default ``runs/ALGO_ENV_sSEED``, e.g. ``runs/maskable_ppo_PushBox-v1_s0``; a new
``…-2``, ``…-3`` when that one already holds files) receives ``model.zip``,
``best_model.zip`` (best periodic evaluation), ``evaluations.npz``, ``monitor/*.monitor.csv``
(training episodes), ``learning_curve.png``, ``eval.md`` / ``eval.json`` (a held-out
evaluation of the final model with the rollout tool), ``rollout.gif`` and ``config.json``.

Every argument is checked (env id, env keywords, hyper-parameters) before anything is
written; a previous run's files are never deleted: an explicit ``-f`` folder that already
holds files is an error unless ``--overwrite`` is given. Progress goes to stderr (a bar on a
terminal, a line every 10% or minute otherwise), the summary JSON to stdout, and the last
lines on stderr list the files written.
"""

from __future__ import annotations

import argparse
import ast
import csv
import functools
import json
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

DEFAULT_ENV = "amp_gym/PushBox-v1"
#: Default budget of a no-argument run: chosen so that ``python train.py`` (2 subprocess
#: envs) finishes in about 7 minutes on a 2-core CPU (measured: 20,480 steps at 54 env
#: steps/s, 6 min 50 s wall in all, 100% success on 20 held-out seeds).
DEFAULT_TIMESTEPS = 20_000
DEFAULT_N_ENVS = 2
_N_EVALS = 5  # periodic evaluations in a run when --eval-freq is not given
_EVAL_SEED_OFFSET = 1_000  # periodic-evaluation envs use seeds seed + 1000, ...
_FINAL_SEED_OFFSET = 10_000  # the final evaluation table uses seeds seed + 10000, ...
_LOG_EVERY_S = 60.0  # without a terminal, a progress line at least this often (and every 10%)

#: What a run writes into its folder (deleted first by --overwrite, nothing else is).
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


#: Hyper-parameters per algorithm (overridden by ``-params key:value``).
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


class _DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows ``(default: X)`` except where the default is computed (``None``)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None:
            return action.help
        return super()._get_help_string(action)


class _StoreDict(argparse.Action):
    """``key:value key:value ...`` → dict, values parsed as Python literals (zoo's StoreDict)."""

    def __call__(self, parser, namespace, values, option_string=None):  # noqa: D102
        out: dict[str, Any] = {}
        for item in values:
            key, sep, raw = item.partition(":")
            if not sep or not key:
                parser.error(f"{option_string}: expected key:value, got {item!r}")
            try:
                out[key] = ast.literal_eval(raw)
            except (ValueError, SyntaxError):
                out[key] = raw
        setattr(namespace, self.dest, out)


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser (rl-baselines3-zoo flag names)."""
    from agents.sb3 import ALGOS

    p = argparse.ArgumentParser(
        prog="train.py",
        description=__doc__.splitlines()[0],
        formatter_class=_DefaultsFormatter,
    )
    p.add_argument("--algo", default="maskable_ppo", choices=ALGOS, help="RL algorithm")
    p.add_argument("--env", default=DEFAULT_ENV, help="env id (registered, or module:Id)")
    p.add_argument(
        "-n",
        "--n-timesteps",
        "--timesteps",
        dest="timesteps",
        type=int,
        default=DEFAULT_TIMESTEPS,
        help="training env steps (all envs together)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed of model and envs")
    p.add_argument("--n-envs", type=int, default=DEFAULT_N_ENVS, help="training envs")
    p.add_argument(
        "--vec-env",
        default="subproc",
        choices=["dummy", "subproc"],
        help="VecEnv type when --n-envs > 1 (one env always runs in-process)",
    )
    p.add_argument(
        "--eval-freq",
        type=int,
        default=None,
        help=f"evaluate every N env steps (default: timesteps / {_N_EVALS}; <= 0 disables)",
    )
    p.add_argument("--eval-episodes", type=int, default=5, help="episodes per periodic evaluation")
    p.add_argument("--n-eval-envs", type=int, default=1, help="envs for periodic evaluation")
    p.add_argument(
        "--final-episodes", type=int, default=20, help="episodes of the final evaluation table"
    )
    p.add_argument(
        "--env-kwargs",
        type=str,
        nargs="+",
        action=_StoreDict,
        default={},
        metavar="KEY:VALUE",
        help="env keyword arguments",
    )
    p.add_argument(
        "-params",
        "--hyperparams",
        type=str,
        nargs="+",
        action=_StoreDict,
        default={},
        metavar="KEY:VALUE",
        help="override hyper-parameters (e.g. n_steps:64 learning_rate:1e-3)",
    )
    p.add_argument(
        "-f",
        "--out",
        "--log-folder",
        dest="out",
        default=None,
        help="output folder (default: runs/ALGO_ENV_sSEED, or a new runs/ALGO_ENV_sSEED-N "
        "when that one holds files)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="reuse an output folder that holds a run: its monitor CSVs and train.py outputs "
        "are deleted first (other files are kept)",
    )
    p.add_argument("--device", default="cpu", help="torch device")
    p.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads")
    p.add_argument("--no-progress", action="store_true", help="no progress bar or progress lines")
    p.add_argument("--no-gif", action="store_true", help="do not write rollout.gif")
    p.add_argument("--verbose", type=int, default=0, help="SB3 verbosity (0, 1, 2)")
    p.add_argument(
        "--backend", default="sb3", choices=["sb3", "rllib"], help="sb3, or RLlib masked PPO"
    )
    p.add_argument("--workers", type=int, default=1, help="RLlib env runners (rllib backend)")
    p.add_argument("--address", default=None, help="Ray cluster (rllib; default RAY_ADDRESS)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Train, evaluate and write the outputs; returns the exit status (2 on bad input)."""
    args = build_parser().parse_args(argv)
    from amp_gym.errors import AmpGymError

    try:
        if args.backend == "rllib":  # RLlib PPO with masks: agents/rllib.py
            from agents.rllib import train_rllib

            result = train_rllib(
                args.env, args.seed, args.timesteps, args.eval_freq, args.eval_episodes,
                args.out, args.workers, args.address, args.env_kwargs, args.final_episodes,
                args.hyperparams,
            )  # fmt: skip
        else:
            result = train(args)
    except AmpGymError as exc:
        sys.stderr.write(f"train.py: error: {str(exc).splitlines()[0]}\n")
        return 2
    print(json.dumps(result["summary"], indent=1), flush=True)
    out = Path(result["summary"]["out"])
    lines = [f"train.py: wrote {out}{'/' if str(out)[-1:] != '/' else ''}"]
    described = OUTPUT_FILES
    if args.backend == "rllib":
        from agents.rllib import OUTPUT_FILES as described
    for name in result["summary"]["files"]:
        lines.append(f"  {name:<22} {described.get(name, 'training episodes (Monitor)')}")
    sys.stderr.write("\n".join(lines) + "\n")
    return 0


def train(args: argparse.Namespace) -> dict[str, Any]:
    """Run the whole pipeline for parsed arguments; returns the config and summary."""
    from amp_gym.errors import InvalidOption

    for flag, value, low in (
        ("--timesteps", args.timesteps, 1),
        ("--n-envs", args.n_envs, 1),
        ("--n-eval-envs", args.n_eval_envs, 1),
        ("--eval-episodes", args.eval_episodes, 1),
        ("--final-episodes", args.final_episodes, 0),
    ):
        if value < low:
            raise InvalidOption(f"{flag}: expected an integer >= {low}, got {value}")

    from agents.sb3 import SB3Agent, algo_class

    cls = algo_class(args.algo)  # DependencyNotInstalled (with the pip command) before torch

    import torch
    from sb3_contrib.common.maskable.callbacks import MaskableEvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from agents.rollout import make_env, run_rollouts
    from amp_gym.cli import check_env_id

    torch.set_num_threads(max(args.torch_threads, 1))
    # Everything is checked before the disk is touched: env id, env keywords, parameters.
    check_env_id(args.env)
    hyper = {**HYPERPARAMS[args.algo], **args.hyperparams}
    probe = make_env(args.env, args.env_kwargs)  # in-process: a bad keyword fails here
    try:
        policy = "MultiInputPolicy" if _is_dict_space(probe.observation_space) else "MlpPolicy"
        _make_model(cls, policy, DummyVecEnv([lambda: probe]), args, hyper)
    finally:
        probe.close()
    out = _output_folder(args)

    out.mkdir(parents=True, exist_ok=True)
    monitor_dir = out / "monitor"
    if args.overwrite:  # only what a run writes; _output_folder refused a full folder otherwise
        for old in [*monitor_dir.glob("*.monitor.csv"), *(out / n for n in OUTPUT_FILES)]:
            old.unlink(missing_ok=True)

    env_fn = functools.partial(make_env, args.env, dict(args.env_kwargs))
    vec_cls = SubprocVecEnv if (args.n_envs > 1 and args.vec_env == "subproc") else DummyVecEnv
    monitor_kwargs = {"info_keywords": ("is_success",)}
    train_env = make_vec_env(
        env_fn,
        n_envs=args.n_envs,
        seed=args.seed,
        vec_env_cls=vec_cls,
        monitor_dir=str(monitor_dir),
        monitor_kwargs=monitor_kwargs,
    )
    model = _make_model(cls, policy, train_env, args, hyper)
    total = _real_total(model, args.timesteps)

    callbacks = []
    eval_env = None
    eval_freq = args.eval_freq if args.eval_freq is not None else max(args.timesteps // _N_EVALS, 1)
    if eval_freq > 0:
        eval_env = make_vec_env(
            env_fn,
            n_envs=args.n_eval_envs,
            seed=args.seed + _EVAL_SEED_OFFSET,
            vec_env_cls=DummyVecEnv,
        )
        callbacks.append(
            MaskableEvalCallback(
                eval_env,
                eval_freq=max(
                    eval_freq // args.n_envs, 1
                ),  # counted in calls, one per n_envs steps
                n_eval_episodes=args.eval_episodes,
                best_model_save_path=str(out),
                log_path=str(out),
                deterministic=True,
                use_masking=args.algo == "maskable_ppo",
                verbose=args.verbose,
            )
        )

    # SB3 warns when the eval VecEnv type differs from the training one (it is fine here).
    warnings.filterwarnings("ignore", message="Training and eval env are not of the same type")
    if not args.no_progress:
        callbacks.append(_progress_callback(total, "train", tty=sys.stderr.isatty()))
        rounded = (
            "" if total == args.timesteps else f" ({args.timesteps:,} rounded up to whole rollouts)"
        )
        sys.stderr.write(
            f"train.py: {args.algo} on {args.env}, {total:,} env steps{rounded} → {out}\n"
        )
    t0 = time.perf_counter()
    try:
        model.learn(total_timesteps=args.timesteps, callback=callbacks)
    finally:
        train_s = time.perf_counter() - t0
        train_env.close()
        if eval_env is not None:
            eval_env.close()
    n_trained = int(model.num_timesteps)
    model.save(out / "model.zip")

    curve = plot_learning_curve(out, out / "learning_curve.png", title=f"{args.algo} on {args.env}")

    report = None
    t1 = time.perf_counter()
    if args.final_episodes > 0:
        agent = SB3Agent(model, deterministic=True)
        agent.name = args.algo  # type: ignore[misc]
        if not args.no_progress:
            sys.stderr.write(
                f"train.py: final evaluation, {args.final_episodes} held-out episodes "
                f"(seeds {args.seed + _FINAL_SEED_OFFSET}…)\n"
            )
        report = run_rollouts(
            args.env,
            agent,
            n_episodes=args.final_episodes,
            seed=args.seed + _FINAL_SEED_OFFSET,
            env_kwargs=args.env_kwargs,
            gif_path=None if args.no_gif else out / "rollout.gif",
            progress=not args.no_progress and sys.stderr.isatty(),
        )
        if not args.no_progress:
            sys.stderr.write(
                f"train.py: final evaluation done in {time.perf_counter() - t1:.0f} s, "
                f"{report.n_successes}/{report.n_episodes} successes\n"
            )
    eval_s = time.perf_counter() - t1

    summary = {
        "algo": args.algo,
        "env": args.env,
        "seed": args.seed,
        "timesteps": n_trained,
        "train_time_s": round(train_s, 1),
        "env_steps_per_s": round(n_trained / train_s, 1) if train_s > 0 else None,
        "final_eval_time_s": round(eval_s, 1),
        "out": str(out),
    }
    if report is not None:
        summary.update(
            success_rate=report.success_rate,
            success_ci95=list(report.success_ci95),
            mean_return=round(report.mean_return, 3),
            mean_steps=report.mean_steps,
        )
    if curve:
        summary["best_eval_success"] = curve.get("best_eval_success")
    from amp_gym.provenance import package_versions

    config = {
        "args": {k: v for k, v in vars(args).items()},
        "hyperparams": hyper,
        "summary": summary,
        "versions": package_versions(),
        "command": "python train.py " + " ".join(sys.argv[1:]),
    }
    if report is not None:
        from agents.rollout import write_evaluation

        write_evaluation(
            out, report, summary, f"`{summary['algo']}`",
            f"Trained {summary['timesteps']} env steps in {summary['train_time_s']} s "
            f"({summary['env_steps_per_s']} env steps/s), deterministic actions",
        )  # fmt: skip
    summary["files"] = [
        *(n for n in OUTPUT_FILES if n == "config.json" or (out / n).is_file()),
        *(str(p.relative_to(out)) for p in sorted(monitor_dir.glob("*.monitor.csv"))),
    ]
    (out / "config.json").write_text(json.dumps(config, indent=1, default=str) + "\n")
    return config


def _make_model(cls: type, policy: str, venv: Any, args: argparse.Namespace, hyper: dict) -> Any:
    """The SB3 model; a parameter it rejects is an InvalidOption naming ``-params``."""
    from amp_gym.errors import InvalidOption

    try:
        return cls(policy, venv, seed=args.seed, verbose=args.verbose, device=args.device, **hyper)
    except (TypeError, ValueError, AssertionError) as exc:
        venv.close()
        raise InvalidOption(f"-params: {str(exc).strip() or type(exc).__name__}") from exc


def _output_folder(args: argparse.Namespace) -> Path:
    """Where the run goes, checked before anything is written.

    ``-f`` as given (refused if it holds files, unless --overwrite), else the first of
    ``runs/ALGO_ENV_sSEED``, ``…-2``, ``…-3`` that is empty or absent.
    """
    from amp_gym.errors import InvalidOption

    def holds_files(path: Path) -> bool:
        return path.is_dir() and any(path.iterdir())

    if args.out:
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise InvalidOption(f"-f: {out} exists and is not a folder")
        if holds_files(out) and not args.overwrite:
            raise InvalidOption(
                f"-f: {out} already holds files (a previous run?); pass --overwrite to replace "
                "its run, or choose another folder"
            )
        return out
    env_name = args.env.split(":")[-1].split("/")[-1]
    base = Path("runs") / f"{args.algo}_{env_name}_s{args.seed}"
    out, n = base, 2
    while holds_files(out) and not args.overwrite:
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



if __name__ == "__main__":
    raise SystemExit(main())
