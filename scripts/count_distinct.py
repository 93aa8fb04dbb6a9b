"""Count the distinct problems the seeds of each v1 task pose (initial conditions, greedy plans).

Reproduce the figures of docs/env_contract.md ("Variation")::

    python scripts/count_distinct.py --seeds 100              # 4 tasks x 100 seeds, minutes
    python scripts/count_distinct.py --seeds 100 --greedy 30  # greedy on the first 30 only
    python scripts/count_distinct.py --env amp_gym/PushBox-v1 --seeds 5

Prints a markdown table (the logic is :func:`agents.distinct.count_distinct`). Bad
arguments: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # agents/ lives at the repo root
    sys.path.insert(0, str(REPO))

import amp_gym  # noqa: E402,F401 -- registers the ids
from agents.distinct import count_distinct, format_table  # noqa: E402
from amp_gym.envs import ENV_IDS  # noqa: E402
from amp_gym.errors import AmpGymError  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, count, print the table; 0 on success, 2 on bad input."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", action="append", choices=ENV_IDS, help="env id (repeatable)")
    parser.add_argument(
        "--seeds", type=int, default=100, help="number of seeds (from --first-seed)"
    )
    parser.add_argument("--first-seed", type=int, default=0, help="first seed")
    parser.add_argument(
        "--greedy", type=int, default=None, help="greedy episodes per env (default: every seed)"
    )
    args = parser.parse_args(argv)
    if args.seeds < 1:
        print(f"--seeds: expected a positive integer, got {args.seeds}", file=sys.stderr)
        return 2
    if args.greedy is not None and args.greedy < 0:
        print(f"--greedy: expected an integer >= 0, got {args.greedy}", file=sys.stderr)
        return 2
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    counts = []
    try:
        for env_id in args.env or ENV_IDS:
            counts.append(count_distinct(env_id, seeds, n_greedy=args.greedy))
            print(f"{env_id}: done", file=sys.stderr, flush=True)
    except AmpGymError as error:
        print(str(error).splitlines()[0], file=sys.stderr)
        return 2
    print(format_table(counts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
