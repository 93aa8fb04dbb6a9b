"""Rollout GIFs of every task (docs/images/<Task>.gif): ``python scripts/render_gifs.py``.

A thin command line over :mod:`agents.gifs` (``--help`` lists the options)::

    python scripts/render_gifs.py
    amp-gym rollout --env amp_gym/RetrieveBottle-v1 --agent search --episodes 1 --json r.json
    python scripts/render_gifs.py --envs amp_gym/RetrieveBottle-v1 --actions-from r.json
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout's agents package

from agents.gifs import main  # noqa: E402

if __name__ == "__main__":
    main()
