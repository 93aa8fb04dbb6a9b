"""The ``amp-gym`` command line: JSON on stdout, one-line errors on stderr (exit 2).

Sub-commands register themselves in ``_COMMANDS``: each has an ``add_arguments`` function
and a ``run`` function returning the JSON-ready result (or an exit status).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from amp_gym.errors import AmpGymError

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr, exit 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"amp-gym: error: {message}\n")
        raise SystemExit(2)


def _add_modes(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("modes", help="enumerate the contact modes of a scene file")
    p.add_argument("scene", help="scene file (JSON, DESIGN.md format)")
    p.add_argument("--cs-method", default="hull", choices=["hull", "brute"])
    p.add_argument("--ss-method", default="arrangement", choices=["arrangement", "zonotope", "brute"])
    p.set_defaults(run=_run_modes)


def _run_modes(args: argparse.Namespace) -> dict[str, Any]:
    from amp_gym.modes import enumerate_modes
    from amp_gym.scene import load_scene

    scene = load_scene(args.scene)
    return enumerate_modes(scene, cs_method=args.cs_method, ss_method=args.ss_method).to_dict()


_COMMANDS = [_add_modes]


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
    json.dump(result, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0
