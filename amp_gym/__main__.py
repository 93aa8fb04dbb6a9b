"""``python -m amp_gym``: the same program as the ``amp-gym`` command."""

from __future__ import annotations

from amp_gym.cli import main

raise SystemExit(main())
