"""The registry of benchmark scenes: look one up by name, write the files and their table.

:data:`BENCHMARK_SCENES` maps each scene name of the suite (:mod:`amp_gym.bench.suite`) to
its entry, in table order; :func:`benchmark_scene` builds one, :func:`write_benchmark_scenes`
writes them all to ``assets/scenes/`` (``python -m amp_gym.bench.scenes`` does it), with the
``README.md`` table of :func:`benchmark_readme`.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from amp_gym.bench.suite import SUITE, BenchmarkScene
from amp_gym.errors import InvalidOption, did_you_mean
from amp_gym.scene import Scene, dump_scene

__all__ = [
    "BENCHMARK_SCENES",
    "BenchmarkScene",
    "benchmark_readme",
    "benchmark_scene",
    "write_benchmark_scenes",
]

_DEFAULT_SCENE_DIR = Path(__file__).resolve().parents[2] / "assets" / "scenes"

#: The benchmark suite by name: scene name -> entry, in table order.
BENCHMARK_SCENES: dict[str, BenchmarkScene] = {entry.name: entry for entry in SUITE}


def benchmark_scene(name: str) -> Scene:
    """Build one benchmark scene by name.

    Args:
        name: A key of :data:`BENCHMARK_SCENES`.

    Returns:
        The validated scene, named ``name``.

    Raises:
        InvalidOption: ``name`` is not a benchmark scene (the message suggests the closest).
    """
    if name not in BENCHMARK_SCENES:
        raise InvalidOption(
            f"benchmark scene {name!r} doesn't exist{did_you_mean(name, BENCHMARK_SCENES)}"
        )
    return BENCHMARK_SCENES[name].build()


def write_benchmark_scenes(directory: str | Path | None = None) -> list[Path]:
    """Write every benchmark scene as ``<name>.json``, and the ``README.md`` table.

    Args:
        directory: Destination folder (created if missing); default ``assets/scenes/`` of
            the source tree.

    Returns:
        The paths written, scene files in registry order, then the README.
    """
    directory = Path(directory) if directory is not None else _DEFAULT_SCENE_DIR
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in BENCHMARK_SCENES:
        path = directory / f"{name}.json"
        dump_scene(benchmark_scene(name), path)
        paths.append(path)
    readme = directory / "README.md"
    readme.write_text(benchmark_readme())
    paths.append(readme)
    return paths


def benchmark_readme() -> str:
    """Return the text of ``assets/scenes/README.md``: the table of benchmark scenes."""
    lines = [
        "# Benchmark scenes",
        "",
        f"{len(BENCHMARK_SCENES)} single-object scenes for the experiments of AMP §8.1–8.2",
        "(contact-mode enumeration and primitive generation), in the scene-file format of",
        "DESIGN.md. Each is expressed in the object frame (origin at the centre of mass,",
        "metres, kg), with gravity the world's -9.81 m/s² vertical in that frame, `k = 2`",
        "in 3D, and one or two fingertip contacts (`hand_contacts`, μ = 0.8) where a",
        "manipulation would start. `box_corner_3walls` is DESIGN.md's sanity case",
        "(n_cs = 136), as is `book_shelf_corner`, the paper's 136-mode outlier.",
        "",
        "The files are generated: do not edit them. Regenerate with",
        "",
        "```",
        "python -m amp_gym.bench.scenes            # writes assets/scenes/*.json and this file",
        "```",
        "",
        "(`amp_gym/bench/builders.py` holds the geometry, `amp_gym/bench/suite.py` the list;",
        "`tests/bench/test_scenes.py` fails when a file differs from what the generator",
        "produces.)",
        "",
        "| name | group | dim | contacts | hands | description |",
        "|---|---|---|---|---|---|",
    ]
    for name, entry in BENCHMARK_SCENES.items():
        scene = entry.build()
        lines.append(
            f"| `{name}` | {entry.group} | {scene.dim} | {scene.n_contacts} "
            f"| {len(scene.hand_contacts)} | {entry.description} |"
        )
    return "\n".join(lines) + "\n"


def _main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m amp_gym.bench.scenes",
        description="Write the benchmark scene files and their README table.",
    )
    parser.add_argument(
        "directory",
        nargs="?",
        default=str(_DEFAULT_SCENE_DIR),
        help="destination folder (default: assets/scenes of the source tree)",
    )
    args = parser.parse_args(argv)
    paths = write_benchmark_scenes(args.directory)
    print(f"wrote {len(paths) - 1} scenes and README.md to {args.directory}")


if __name__ == "__main__":
    _main()
