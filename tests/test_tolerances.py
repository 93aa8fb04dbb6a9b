"""One home for tolerances: no threshold literal in the math packages."""

from __future__ import annotations

import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "amp_gym"
# a small float literal such as 1e-9, 1e-6, 0.000001 (the shape of a tolerance)
TOLERANCE_LITERAL = re.compile(r"(?<![\w.])(\d+(\.\d*)?[eE]-\d+|0\.0000*[1-9]\d*)(?![\w.])")


def test_no_threshold_literals_outside_tolerances_py():
    offenders = []
    for pkg in ("contact", "modes", "amp"):
        for path in (PACKAGE / pkg).rglob("*.py"):
            for lineno, line in enumerate(path.read_text().splitlines(), 1):
                code = line.split("#", 1)[0]
                if TOLERANCE_LITERAL.search(code) and '"""' not in code:
                    offenders.append(f"{path.relative_to(PACKAGE)}:{lineno}: {line.strip()}")
    assert not offenders, "threshold literals (move them to amp_gym/tolerances.py):\n" + "\n".join(
        offenders
    )


def test_every_tolerance_is_documented():
    text = (PACKAGE / "tolerances.py").read_text()
    for name in re.findall(r"^([A-Z_]+) = ", text, re.M):
        before = text.split(f"\n{name} = ")[0].rstrip().splitlines()[-1]
        assert before.startswith("#:"), f"{name} has no '#:' comment saying what it decides"
