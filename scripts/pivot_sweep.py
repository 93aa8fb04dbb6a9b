"""Old vs consistent knot check on a block pivoting on an edge (issue 11, part 3's sweep).

A 0.1 x 0.1 x 0.2 m block (1 kg) pivots about its +x bottom edge in the mode
``00++|0000`` (edge corners contacting and sticking, the others lifting), pushed by one
fingertip: on the -x side face high up (pushing +x), or on the top face near its -x edge
(pressing down). For 9 (finger, table) friction pairs and tilts of 1-29 degrees it asks:

- the **old** check (the executor before issue 11): Problem 7.1 with gravity turned into
  the tilted object frame, the table contacts left where they were -- a table that tilts
  with the block;
- the **consistent** check (:class:`amp_gym.control.ModeAlongPlan`): the table normal turns
  in the object frame too, and the twist must realize the mode in the moved rows.

Prints one line per placement and friction pair (a ``.`` where both agree, ``o`` where only
the old check says feasible, ``n`` where only the consistent one does) and the totals.

Usage: ``python scripts/pivot_sweep.py``
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from amp_gym.amp import contact_dynamics, solve_feasibility
from amp_gym.control import ModeAlongPlan, se3_exp
from amp_gym.scene import Scene, scene_from_dict

HALF, HEIGHT = 0.05, 0.2  # m
CS, SS = "00++", "0000"
PLACEMENTS = {
    "side-x high": {"point": [-HALF, 0.0, 0.08], "normal": [1.0, 0.0, 0.0]},
    "top near -x": {"point": [-0.04, 0.0, HEIGHT / 2], "normal": [0.0, 0.0, -1.0]},
}
FRICTIONS = [(f, t) for f in (0.3, 0.5, 0.8) for t in (0.2, 0.4, 0.8)]  # (finger, table)
TILTS = range(1, 30)  # degrees


def block(finger: dict, mu_finger: float, mu_table: float) -> Scene:
    """The block on the table with one fingertip (20 N limit)."""
    corners = [(HALF, -HALF), (HALF, HALF), (-HALF, HALF), (-HALF, -HALF)]
    contacts = [
        {"point": [x, y, -HEIGHT / 2], "normal": [0, 0, 1], "mu": mu_table} for x, y in corners
    ]
    hand = {**finger, "mu": mu_finger, "max_normal_force": 20.0}
    return scene_from_dict(
        {"name": "pivot", "dim": 3, "contacts": contacts, "hand_contacts": [hand], "mass": 1.0}
    )


def pivot_twist() -> np.ndarray:
    """1 rad/s about the +x bottom edge, top towards +x."""
    w = np.array([0.0, 1.0, 0.0])
    return np.concatenate([-np.cross(w, [HALF, 0.0, -HEIGHT / 2]), w])


def old_check(scene: Scene, motion: np.ndarray) -> bool:
    """The pre-issue-11 knot check: only gravity turns into the knot's object frame."""
    tilted = dataclasses.replace(scene, gravity=motion[:3, :3].T @ scene.gravity)
    return bool(solve_feasibility(contact_dynamics(tilted), CS, SS).feasible)


def main() -> None:
    """Run the sweep and print the table and the totals."""
    twist = pivot_twist()
    total = only_old = only_new = 0
    print(f"tilts {TILTS.start}-{TILTS.stop - 1} deg; '.' agree, 'o' only old, 'n' only new")
    for name, finger in PLACEMENTS.items():
        for mu_f, mu_t in FRICTIONS:
            scene = block(finger, mu_f, mu_t)
            marks = []
            for tilt in TILTS:
                motion = se3_exp(twist, math.radians(tilt))
                old = old_check(scene, motion)
                new = ModeAlongPlan(scene, CS, SS, twist)(motion)
                total += 1
                only_old += old and not new
                only_new += new and not old
                marks.append("." if old == new else ("o" if old else "n"))
            print(f"{name:12s} finger {mu_f:.1f} table {mu_t:.1f}  {''.join(marks)}")
    print(
        f"{total} (placement, friction, tilt) cases: disagree on {only_old + only_new} "
        f"({only_new} feasible only consistently, {only_old} feasible only in the old check)"
    )


if __name__ == "__main__":
    main()
