"""Train an SB3 agent to sequence AMP primitives (MaskablePPO on PushBox by default).

    python train.py                                   # MaskablePPO, amp_gym/PushBox-v1, ≤ 10 min
    python train.py --algo ppo --env amp_gym/PivotBlock-v1 --timesteps 50000 --n-envs 2
    python train.py --env-kwargs mass:2.0 -params n_steps:64 -f runs/heavy

Flag names follow rl-baselines3-zoo (``--algo --env -n/--n-timesteps --seed --n-envs
--vec-env --eval-freq --eval-episodes --n-eval-envs --env-kwargs -params -f``). The output
folder receives ``model.zip``, ``best_model.zip`` (best periodic evaluation),
``evaluations.npz``, ``learning_curve.png``, ``eval.md`` / ``eval.json`` (a held-out
evaluation of the final model with the rollout tool), ``rollout.gif`` and ``config.json``.
"""

from __future__ import annotations

import argparse
import ast
import csv
import functools
import json
import platform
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
        help="output folder (default: runs/ALGO_ENV_sSEED)",
    )
    p.add_argument("--device", default="cpu", help="torch device")
    p.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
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
    print(json.dumps(result["summary"], indent=1))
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

    from amp_gym.rollout import make_env, run_rollouts

    torch.set_num_threads(max(args.torch_threads, 1))
    env_name = args.env.split(":")[-1].split("/")[-1]
    out = Path(args.out or f"runs/{args.algo}_{env_name}_s{args.seed}")
    out.mkdir(parents=True, exist_ok=True)
    monitor_dir = out / "monitor"
    for old in monitor_dir.glob("*.monitor.csv"):
        old.unlink()

    make_env(args.env, args.env_kwargs).close()  # fail fast, in-process, on a bad id or kwarg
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
    hyper = {**HYPERPARAMS[args.algo], **args.hyperparams}
    policy = "MultiInputPolicy" if _is_dict_space(train_env.observation_space) else "MlpPolicy"
    try:
        model = cls(
            policy, train_env, seed=args.seed, verbose=args.verbose, device=args.device, **hyper
        )
    except TypeError as exc:
        train_env.close()
        raise InvalidOption(f"-params: {exc}") from exc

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
    t0 = time.perf_counter()
    try:
        model.learn(
            total_timesteps=args.timesteps, callback=callbacks, progress_bar=not args.no_progress
        )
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
        report = run_rollouts(
            args.env,
            agent,
            n_episodes=args.final_episodes,
            seed=args.seed + _FINAL_SEED_OFFSET,
            env_kwargs=args.env_kwargs,
            gif_path=None if args.no_gif else out / "rollout.gif",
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
    config = {
        "args": {k: v for k, v in vars(args).items()},
        "hyperparams": hyper,
        "summary": summary,
        "versions": _versions(),
        "command": "python train.py " + " ".join(sys.argv[1:]),
    }
    (out / "config.json").write_text(json.dumps(config, indent=1, default=str) + "\n")
    if report is not None:
        _write_eval_table(out, report, summary)
    return config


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


def _write_eval_table(out: Path, report: Any, summary: dict[str, Any]) -> None:
    lines = [
        f"# Evaluation of `{summary['algo']}` on `{summary['env']}`",
        "",
        f"Trained {summary['timesteps']} env steps in {summary['train_time_s']} s "
        f"({summary['env_steps_per_s']} env steps/s); evaluated on {report.n_episodes} held-out "
        f"seeds ({report.seed}–{report.seed + report.n_episodes - 1}), deterministic actions.",
        "",
        report.to_markdown(),
        "",
        "![learning curve](learning_curve.png)",
        "",
    ]
    (out / "eval.md").write_text("\n".join(lines))
    (out / "eval.json").write_text(
        json.dumps({"summary": summary, "report": report.to_dict()}, indent=1) + "\n"
    )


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


def _versions() -> dict[str, str]:
    import gymnasium
    import sb3_contrib
    import stable_baselines3
    import torch

    return {
        "python": platform.python_version(),
        "gymnasium": gymnasium.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "sb3_contrib": sb3_contrib.__version__,
        "torch": torch.__version__,
    }


if __name__ == "__main__":
    raise SystemExit(main())
