"""Train an SB3 agent to sequence AMP primitives (MaskablePPO on PushBox by default).

    python train.py                                   # MaskablePPO, amp_gym/PushBox-v1, 20,480 steps
    python train.py --algo ppo --env amp_gym/PivotBlock-v1 --timesteps 50000 --n-envs 2
    python train.py --env-kwargs mass:2.0 -params n_steps:64 -f runs/heavy

Flag names follow rl-baselines3-zoo (``--algo --env -n/--n-timesteps --seed --n-envs
--vec-env --eval-freq --eval-episodes --n-eval-envs --env-kwargs -params -f``). The output
folder (default ``runs/ALGO_ENV_sSEED``, e.g. ``runs/maskable_ppo_PushBox-v1_s0``; a new
``…-2``, ``…-3`` when that one already holds files) receives ``model.zip``,
``best_model.zip`` (best periodic evaluation), ``evaluations.npz``, ``monitor/*.monitor.csv``
(training episodes), ``learning_curve.png``, ``eval.md`` / ``eval.json`` (a held-out
evaluation of the final model with the rollout tool), ``rollout.gif`` and ``config.json``.

The flags are the fields of :class:`agents.training.TrainConfig` and the run is
:func:`agents.training.train` (what ``scripts/make_results.py`` calls); this file only parses
and prints. Every argument is checked (env id, env keywords, hyper-parameters) before
anything is written; a previous run's files are never deleted: an explicit ``-f`` folder
that already holds files is an error unless ``--overwrite`` is given. Progress goes to stderr (a bar on a
terminal, a line every 10% or minute otherwise), the summary JSON to stdout, and the last
lines on stderr list the files written.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

from agents.training import (
    DEFAULT_ENV,
    DEFAULT_N_ENVS,
    DEFAULT_TIMESTEPS,
    HYPERPARAMS,
    N_EVALS,
    OUTPUT_FILES,
    TrainConfig,
    train,
)

__all__ = [
    "DEFAULT_ENV",
    "DEFAULT_N_ENVS",
    "DEFAULT_TIMESTEPS",
    "HYPERPARAMS",
    "OUTPUT_FILES",
    "TrainConfig",
    "build_parser",
    "config_from_args",
    "main",
    "train",
]

_DEFAULTS = TrainConfig()


class _DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows ``(default: X)`` except where the default is computed (``None``)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None:
            return action.help
        return super()._get_help_string(action)


class _StoreDict(argparse.Action):
    """``key:value key:value ...`` → dict, values parsed as Python literals (zoo's StoreDict)."""

    def __call__(self, parser, namespace, values, option_string=None):  # noqa: D102
        from agents.rollout import parse_env_kwargs
        from amp_gym.errors import InvalidOption

        try:
            setattr(namespace, self.dest, parse_env_kwargs(values, flag=option_string))
        except InvalidOption as exc:
            parser.error(str(exc))


def _add_key_values(p: argparse.ArgumentParser, *flags: str, help: str) -> None:
    """A ``KEY:VALUE ...`` option (:class:`_StoreDict`), empty by default."""
    p.add_argument(
        *flags, type=str, nargs="+", action=_StoreDict, default={}, metavar="KEY:VALUE", help=help
    )


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser (rl-baselines3-zoo flag names; defaults from TrainConfig)."""
    from agents.sb3 import ALGOS
    from agents.training import BACKENDS, VEC_ENVS

    d = _DEFAULTS
    p = argparse.ArgumentParser(
        prog="train.py",
        description=__doc__.splitlines()[0],
        formatter_class=_DefaultsFormatter,
    )
    p.add_argument("--algo", default=d.algo, choices=ALGOS, help="RL algorithm")
    p.add_argument("--env", default=d.env, help="env id (registered, or module:Id)")
    p.add_argument(
        "-n",
        "--n-timesteps",
        "--timesteps",
        dest="timesteps",
        type=int,
        default=d.timesteps,
        help="training env steps (all envs together)",
    )
    p.add_argument("--seed", type=int, default=d.seed, help="random seed of model and envs")
    p.add_argument("--n-envs", type=int, default=d.n_envs, help="training envs")
    p.add_argument(
        "--vec-env",
        default=d.vec_env,
        choices=VEC_ENVS,
        help="VecEnv type when --n-envs > 1 (one env always runs in-process)",
    )
    p.add_argument(
        "--eval-freq",
        type=int,
        default=d.eval_freq,
        help=f"evaluate every N env steps (default: timesteps / {N_EVALS}; <= 0 disables)",
    )
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=d.eval_episodes,
        help="episodes per periodic evaluation",
    )
    p.add_argument(
        "--n-eval-envs", type=int, default=d.n_eval_envs, help="envs for periodic evaluation"
    )
    p.add_argument(
        "--final-episodes",
        type=int,
        default=d.final_episodes,
        help="episodes of the final evaluation table",
    )
    _add_key_values(p, "--env-kwargs", help="env keyword arguments")
    _add_key_values(
        p,
        "-params",
        "--hyperparams",
        help="override hyper-parameters (e.g. n_steps:64 learning_rate:1e-3)",
    )
    p.add_argument(
        "-f",
        "--out",
        "--log-folder",
        dest="out",
        default=d.out,
        help="output folder (default: runs/ALGO_ENV_sSEED, or a new runs/ALGO_ENV_sSEED-N "
        "when that one holds files)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="reuse an output folder that holds a run: its monitor CSVs and train.py outputs "
        "are deleted first (other files are kept)",
    )
    p.add_argument("--device", default=d.device, help="torch device")
    p.add_argument(
        "--torch-threads", type=int, default=d.torch_threads, help="torch intra-op threads"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar or progress lines")
    p.add_argument("--no-gif", action="store_true", help="do not write rollout.gif")
    p.add_argument("--verbose", type=int, default=d.verbose, help="SB3 verbosity (0, 1, 2)")
    p.add_argument(
        "--backend", default=d.backend, choices=BACKENDS, help="sb3, or RLlib masked PPO"
    )
    p.add_argument(
        "--workers", type=int, default=d.workers, help="RLlib env runners (rllib backend)"
    )
    p.add_argument("--address", default=d.address, help="Ray cluster (rllib; default RAY_ADDRESS)")
    return p


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """The :class:`TrainConfig` of parsed arguments (one field per flag).

    Raises:
        InvalidOption: A count below its minimum (:class:`TrainConfig`).
    """
    return TrainConfig(**{f.name: getattr(args, f.name) for f in fields(TrainConfig)})


def main(argv: Sequence[str] | None = None) -> int:
    """Train, evaluate and write the outputs; returns the exit status (2 on bad input)."""
    args = build_parser().parse_args(argv)
    from amp_gym.errors import AmpGymError

    try:
        result = train(config_from_args(args), command="python train.py " + " ".join(sys.argv[1:]))
    except AmpGymError as exc:
        sys.stderr.write(f"train.py: error: {str(exc).splitlines()[0]}\n")
        return 2
    summary: dict[str, Any] = result.summary
    print(json.dumps(summary, indent=1), flush=True)
    out = Path(summary["out"])
    lines = [f"train.py: wrote {out}{'/' if str(out)[-1:] != '/' else ''}"]
    described = OUTPUT_FILES
    if args.backend == "rllib":
        from agents.rllib import OUTPUT_FILES as described
    for name in summary["files"]:
        lines.append(f"  {name:<22} {described.get(name, 'training episodes (Monitor)')}")
    sys.stderr.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
