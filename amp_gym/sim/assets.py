"""Paths of the project's asset files (``assets/`` beside the package: URDFs, scenes)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["ASSETS_DIR", "asset_path"]

#: The repository's ``assets/`` directory.
ASSETS_DIR = Path(__file__).resolve().parents[2] / "assets"


def asset_path(relative: str | Path) -> Path:
    """Absolute path of an asset file.

    Args:
        relative: Path inside ``assets/``, e.g. ``"urdf/box.urdf"``; an absolute path is
            returned as it is.

    Returns:
        The existing file's absolute path.

    Raises:
        FileNotFoundError: ``File <path> does not exist``.
    """
    path = Path(relative)
    if not path.is_absolute():
        path = ASSETS_DIR / path
    if not path.exists():
        raise FileNotFoundError(f"File {path} does not exist")
    return path
