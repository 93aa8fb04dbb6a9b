"""Provenance of saved results: the git commit, whether its code was dirty, package versions.

Every rollout and training record carries :func:`provenance`. A record may stand in for a
new run only when the code that produced it is the code of now (:func:`reuse_verdict`):
the same commit, or another commit whose :data:`CODE_PATHS` are identical
(``git diff --quiet OLD NEW -- CODE_PATHS``), and never a record made from uncommitted code.
"""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = [
    "CODE_PATHS",
    "PACKAGES",
    "git_state",
    "package_versions",
    "provenance",
    "repo_root",
    "reuse_verdict",
    "same_code",
]

#: The files whose content decides what a rollout or a training run does: the package
#: (envs, physics, AMP), the agents, the training script and the assets the envs load.
CODE_PATHS = ("amp_gym", "agents", "train.py", "assets")
#: Distributions whose versions a record states (missing ones are recorded as None).
PACKAGES = (
    "amp_gym",
    "numpy",
    "scipy",
    "highspy",
    "pybullet",
    "gymnasium",
    "torch",
    "stable_baselines3",
    "sb3_contrib",
    "ray",
    "daqp",
)


def repo_root() -> Path:
    """The folder holding the ``amp_gym`` package (the repository root of a checkout)."""
    return Path(__file__).resolve().parents[1]


def _git(repo: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["git", "-C", str(repo), *args], capture_output=True, text=True, check=False
    )


def git_state(repo: str | Path | None = None, paths: Sequence[str] = CODE_PATHS) -> dict[str, Any]:
    """The commit checked out in ``repo`` and whether the code under ``paths`` differs from it.

    Args:
        repo: A folder inside a git work tree (default :func:`repo_root`).
        paths: The code paths (relative to the work tree's top).

    Returns:
        ``{"commit": 40-hex str or None, "dirty": bool or None, "dirty_paths": [str]}``:
        ``dirty`` is True when a tracked file under ``paths`` is modified (staged or not)
        or an untracked, not ignored file lies under them; None outside a git work tree.
        Changes outside ``paths`` (a rewritten report, notes) do not make it dirty.
    """
    repo = Path(repo or repo_root())
    head = _git(repo, "rev-parse", "HEAD")
    if head.returncode != 0:
        return {"commit": None, "dirty": None, "dirty_paths": []}
    status = _git(repo, "status", "--porcelain", "--untracked-files=all", "--", *paths)
    changed = sorted(line[3:] for line in status.stdout.splitlines() if line.strip())
    return {"commit": head.stdout.strip(), "dirty": bool(changed), "dirty_paths": changed}


def package_versions(packages: Sequence[str] = PACKAGES) -> dict[str, str | None]:
    """Installed version of each distribution (None when not installed), without importing it.

    ``"python"`` is the interpreter's version.
    """
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def provenance(repo: str | Path | None = None) -> dict[str, Any]:
    """Everything a record states about where it came from.

    Returns:
        ``{"commit", "dirty", "dirty_paths", "code_paths", "versions", "python",
        "machine", "created_utc"}`` (JSON-ready).
    """
    return {
        **git_state(repo),
        "code_paths": list(CODE_PATHS),
        "versions": package_versions(),
        "python": platform.python_version(),
        "machine": f"{os.cpu_count()}-core {platform.machine()}",
        "created_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }


def same_code(
    old: str, new: str, repo: str | Path | None = None, paths: Sequence[str] = CODE_PATHS
) -> bool:
    """Whether commits ``old`` and ``new`` have identical files under ``paths``.

    Raises:
        ValueError: ``git diff`` failed (e.g. ``old`` is not a commit of ``repo``).
    """
    repo = Path(repo or repo_root())
    diff = _git(repo, "diff", "--quiet", old, new, "--", *paths)
    if diff.returncode not in (0, 1):
        raise ValueError(f"commit {old[:12]}: not found in {repo} ({diff.stderr.strip()})")
    return diff.returncode == 0


def reuse_verdict(
    made: Mapping[str, Any], now: Mapping[str, Any], repo: str | Path | None = None
) -> tuple[bool, str]:
    """May a record made with provenance ``made`` stand in for a run with ``now``'s code?

    Args:
        made: The record's :func:`provenance`.
        now: The current :func:`provenance`.
        repo: The git work tree (for the code comparison).

    Returns:
        ``(ok, reason)``: one line, e.g. ``"same commit 1a2b3c4d5e6f"``, ``"code identical
        to 1a2b3c4d5e6f (amp_gym agents train.py assets unchanged)"`` or why it is refused.
    """
    old, new = made.get("commit"), now.get("commit")
    if not old:
        return False, "it records no commit"
    if made.get("dirty") is not False:
        return False, f"it was made from uncommitted code at {old[:12]}"
    if not new:
        return False, "the code now is not in a git work tree"
    if now.get("dirty"):
        paths = ", ".join(now.get("dirty_paths", [])[:3])
        return False, f"the code now has uncommitted changes ({paths})"
    if old == new:
        return True, f"same commit {old[:12]}"
    paths = " ".join(CODE_PATHS)
    try:
        identical = same_code(old, new, repo)
    except ValueError as exc:
        return False, str(exc)
    if identical:
        return True, f"made at {old[:12]}, code identical to {new[:12]} ({paths} unchanged)"
    return False, f"made at {old[:12]}, HEAD is {new[:12]} and {paths} differ"
