"""The ``amp-gym`` command line: JSON on stdout, one-line errors on stderr (exit 2).

Sub-commands register themselves in ``_COMMANDS``: each has an ``add_arguments`` function
and a ``run`` function returning the JSON-ready result (or an exit status).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from amp_gym.errors import AmpGymError

__all__ = ["main", "build_parser", "check_env_id"]


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr, exit 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"amp-gym: error: {message}\n")
        raise SystemExit(2)


def check_env_id(env_id: str, masks: bool = False) -> str:
    """Check, without making it, that ``env_id`` names an amp_gym env.

    An amp_gym env is an id in the ``amp_gym`` namespace (the tasks and their baseline action
    spaces, ``…HandWritten-v1``, ``…LowLevel-v1``) or one whose class offers
    ``action_masks()`` over primitive slots (docs/env_contract.md); an env id whose entry
    point is a factory function is accepted unchecked.

    Args:
        env_id: A registered id (``amp_gym/PushBox-v1``) or ``module:Id``.
        masks: The env must offer ``action_masks()`` (MaskablePPO).

    Returns:
        ``env_id``, unchanged.

    Raises:
        InvalidOption: Unknown or deprecated id (Gymnasium's message, with its suggestion),
            a module that cannot be imported, an env that is not an amp_gym env (e.g.
            ``CartPole-v1``), or, with ``masks``, an env class without ``action_masks()``.
    """
    import importlib

    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    import amp_gym
    from amp_gym.errors import InvalidOption

    amp_gym.register_envs()  # registers only what is missing (gymnasium may come later)
    module, _, name = env_id.rpartition(":")
    if module:
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:
            raise InvalidOption(f"--env {env_id!r}: cannot import module {module!r}") from exc
    try:
        spec = gym.spec(name)
    except gym.error.Error as exc:
        raise InvalidOption(f"--env: {exc}") from exc
    entry = spec.entry_point
    creator = load_env_creator(entry) if isinstance(entry, str) else entry
    if not isinstance(creator, type) or callable(getattr(creator, "action_masks", None)):
        return env_id
    if spec.namespace != "amp_gym":
        raise InvalidOption(
            f"--env {env_id!r}: not an amp_gym env (no action_masks() over primitive slots); "
            "try amp_gym/PushBox-v1, amp_gym/PivotBlock-v1, amp_gym/PickUpBook-v1 or "
            "amp_gym/RetrieveBottle-v1"
        )
    if masks:
        raise InvalidOption(
            f"--env {env_id!r}: has no action masks (action_masks()), which MaskablePPO "
            "needs; train it with --algo ppo"
        )
    return env_id


def _add_method_options(p: argparse.ArgumentParser) -> None:
    """The enumerator choices shared by ``modes`` and ``primitives``."""
    p.add_argument("--cs-method", default="hull", choices=["hull", "brute"])
    p.add_argument(
        "--ss-method", default="arrangement", choices=["arrangement", "zonotope", "brute"]
    )


def _add_modes(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("modes", help="enumerate the contact modes of a scene file")
    p.add_argument("scene", help="scene file (JSON; format: docs/scene_format.md)")
    _add_method_options(p)
    p.set_defaults(run=_run_modes)


def _run_modes(args: argparse.Namespace) -> dict[str, Any]:
    from amp_gym.modes import enumerate_modes
    from amp_gym.scene import load_scene

    scene = load_scene(args.scene)
    return enumerate_modes(scene, cs_method=args.cs_method, ss_method=args.ss_method).to_dict()


def _add_primitives(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("primitives", help="the feasible manipulation primitives of a scene file")
    p.add_argument("scene", help="scene file (JSON; format: docs/scene_format.md), with its hand contacts")
    p.add_argument("--algorithm", default="amp", choices=["amp", "full"])
    p.add_argument("--no-cache", action="store_true", help="build a fresh LP model per mode")
    _add_method_options(p)
    p.set_defaults(run=_run_primitives)


def _run_primitives(args: argparse.Namespace) -> dict[str, Any]:
    from amp_gym.amp import generate_primitives
    from amp_gym.scene import load_scene

    scene = load_scene(args.scene)
    library = generate_primitives(
        scene,
        algorithm=args.algorithm,
        cache=not args.no_cache,
        cs_method=args.cs_method,
        ss_method=args.ss_method,
    )
    return library.to_dict()


def _add_bench(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="benchmark enumeration and AMP on the benchmark scenes")
    p.add_argument("--scenes", nargs="+", metavar="NAME", help="subset of benchmark scene names")
    p.add_argument(
        "--repeats", type=_positive_int, default=5, help="timed rounds per scene (medians)"
    )
    p.add_argument(
        "--quick", action="store_true", help="a few scenes, one repeat, no plots or scaling"
    )
    p.add_argument(
        "--out", default="runs/bench", help="output folder for bench.json, bench.csv, PNGs"
    )
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("--no-amp", action="store_true", help="skip the primitive-library columns")
    p.add_argument(
        "--scaling", action="store_true", help="also run the scaling study on generated scenes"
    )
    p.add_argument("--brute-max-contacts", type=_positive_int, default=8)
    _add_ray_options(p, "scenes as Ray tasks on N CPUs (timings then include contention)")
    p.set_defaults(run=_run_bench)


def _add_ray_options(p: argparse.ArgumentParser, what: str) -> None:
    """``--workers N`` and ``--address`` (amp_gym.parallel; needs the [ray] extra)."""
    p.add_argument("--workers", type=_positive_int, default=None, metavar="N", help=what)
    p.add_argument(
        "--address", default=None, help="Ray cluster for --workers (default: RAY_ADDRESS, or local)"
    )


_QUICK_SCENES = ("sphere_on_table", "box_on_table", "cup_on_table_6", "parallelogram_wall_2d")


def _run_bench(args: argparse.Namespace) -> int:
    from pathlib import Path

    from amp_gym.bench import BENCHMARK_SCENES, benchmark_scene
    from amp_gym.bench.runner import (
        TABLE_COLUMNS,
        BenchConfig,
        amp_columns,
        format_table,
        run_benchmark,
        summary,
        write_results,
    )

    names = list(args.scenes or (_QUICK_SCENES if args.quick else BENCHMARK_SCENES))
    scenes = [(name, benchmark_scene(name)) for name in names]  # raises InvalidOption on a typo
    config = BenchConfig(
        repeats=1 if args.quick else args.repeats,
        brute_max_contacts=args.brute_max_contacts,
        amp=not args.no_amp,
    )
    if args.workers:
        from amp_gym.parallel import bench_scenes_on_ray

        rows = bench_scenes_on_ray(names, config, args.workers, args.address)
    else:
        rows = run_benchmark(scenes, config, amp_columns)
    out = Path(args.out)
    write_results(
        rows, out, {"command": "amp-gym " + " ".join(sys.argv[1:]), "repeats": config.repeats}
    )
    print(format_table(rows, TABLE_COLUMNS))
    print()
    for key, value in summary(rows).items():
        print(f"{key}: {'–' if value is None else f'{value:.3g}'}")
    if not (args.quick or args.no_plots):
        from amp_gym.bench import plots

        plots.plot_enumeration_times(rows, out / "fig13_enumeration.png")
        plots.plot_mode_counts(rows, out / "fig14_mode_counts.png")
        if config.amp:
            plots.plot_autogeneration_times(rows, out / "fig15_autogeneration.png")
    if args.scaling and not args.quick:
        import json

        from amp_gym.bench import plots
        from amp_gym.bench.scaling import run_scaling

        for kind in ("corner", "ellipsoid"):
            result = run_scaling([2, 4, 6, 8, 10, 12, 16, 20, 24], kind=kind)
            (out / f"scaling_{kind}.json").write_text(json.dumps(result, indent=1) + "\n")
            plots.plot_scaling(result, out / f"scaling_{kind}.png")
    print(
        f"\nwrote {out}/bench.json, {out}/bench.csv"
        + ("" if args.quick or args.no_plots else " and PNGs")
    )
    return 0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _add_rollout(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "rollout",
        help="evaluate an agent on an env: success rate (95%% CI), return, steps, primitives used",
        description="JSON on stdout (and in --json PATH); a markdown table on stderr.",
    )
    p.add_argument("--env", required=True, help="env id, e.g. amp_gym/PushBox-v1")
    p.add_argument("--agent", default="greedy", help="random | greedy | search | PATH.zip")
    p.add_argument("--episodes", type=_positive_int, default=10, help="episodes (seeds S, S+1…)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--gif", metavar="PATH", help="write the first episode as a GIF")
    p.add_argument("--json", metavar="PATH", help="also write the JSON report to PATH")
    p.add_argument("--env-kwargs", nargs="+", default=[], metavar="KEY:VALUE", help="env keywords")
    p.add_argument(
        "--agent-kwargs", nargs="+", default=[], metavar="KEY:VALUE",
        help="agent options, e.g. max_nodes:96 (search) or deterministic:False (model)",
    )  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no table or progress bar on stderr")
    _add_ray_options(p, "run the episodes as N Ray tasks (same report as serial)")
    p.set_defaults(run=_run_rollout)


def _run_rollout(args: argparse.Namespace) -> dict[str, Any]:
    from pathlib import Path

    from agents.rollout import parse_env_kwargs, run_rollouts
    from amp_gym.errors import InvalidOption

    check_env_id(args.env)
    if args.agent.endswith(".zip") and not Path(args.agent).is_file():
        raise InvalidOption(f"--agent: model file {args.agent!r} does not exist")
    report = run_rollouts(
        args.env,
        args.agent,
        n_episodes=args.episodes,
        seed=args.seed,
        env_kwargs=parse_env_kwargs(args.env_kwargs),
        agent_kwargs=parse_env_kwargs(args.agent_kwargs, flag="--agent-kwargs"),
        gif_path=args.gif,
        progress=not args.quiet and sys.stderr.isatty(),
        workers=args.workers or 0,
        address=args.address,
    )
    result = report.to_dict()
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    if not args.quiet:
        sys.stderr.write(report.to_markdown() + "\n")
    return result


def _add_bench_env(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench-env", help="env steps per second and where the time goes")
    p.add_argument("--env", default="amp_gym/PushBox-v1", help="registered env id")
    p.add_argument("--steps", type=int, default=100, help="env steps to time")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--no-cache",
        action="store_true",
        help="time only AMP run afresh on every step (default: also the exact memo, side by side)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of the table")
    p.set_defaults(run=_run_bench_env)


def _run_bench_env(args: argparse.Namespace) -> dict[str, Any] | int:
    from amp_gym.bench.env import DEFAULT_CONFIGS, bench_env, format_table
    from amp_gym.errors import InvalidOption

    if args.steps < 1:
        raise InvalidOption(f"--steps: expected a positive integer, got {args.steps}")
    check_env_id(args.env)
    configs = dict(DEFAULT_CONFIGS)
    if args.no_cache:
        configs = {k: v for k, v in configs.items() if not v["amp_cache"]}
    result = bench_env(args.env, args.steps, args.seed, configs=configs)
    if args.json:
        return result
    sys.stdout.write(format_table(result) + "\n")
    return 0


_COMMANDS = [_add_modes, _add_bench, _add_primitives, _add_rollout, _add_bench_env]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command."""
    parser = _Parser(prog="amp-gym", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in _COMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Args:
        argv: Arguments without the program name; default ``sys.argv[1:]``.

    Returns:
        Exit status: 0 on success, 2 on bad input (one line on stderr).
    """
    args = build_parser().parse_args(argv)
    try:
        result = args.run(args)
    except AmpGymError as exc:
        sys.stderr.write(f"amp-gym: error: {str(exc).splitlines()[0]}\n")
        return 2
    if isinstance(result, int):
        return result
    try:
        json.dump(result, sys.stdout, indent=1)
        sys.stdout.write("\n")
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. `amp-gym modes … | head`: the reader left; not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0
