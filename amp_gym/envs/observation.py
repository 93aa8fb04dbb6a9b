"""The observation layout of every env (rows, bounds, offsets) and the pure function filling it.

An observation is the :data:`COMMON_ROWS`, then the task's extra rows
(:meth:`Task.extra_rows <amp_gym.envs.task.Task.extra_rows>`), then :data:`SLOT_ROWS` once
per action slot (the release action's last); :class:`ObservationLayout` gives the bounds
and offsets, :func:`observe` the values, float32, clipped to the bounds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from amp_gym.envs.slots import SlotFill, scaled_twist
from amp_gym.envs.task import rotation_vector
from amp_gym.sim.transforms import rotation_matrix
from amp_gym.types import FloatArray

__all__ = [
    "ObservationRow",
    "ObservationLayout",
    "COMMON_ROWS",
    "SLOT_ROWS",
    "FACE_NAMES",
    "face_contact_flags",
    "observe",
]

#: Object-frame faces of the per-face contact flags, in observation order.
FACE_NAMES = ("+x", "-x", "+y", "-y", "+z", "-z")
_FACE_NORMALS = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64
)
#: A contact counts on a face when its outward direction ``-n`` is within ~45° of the
#: face normal (cosine above this).
_FACE_COSINE = 0.7


@dataclass(frozen=True)
class ObservationRow:
    """One documented observation row (for the class docstring table and bounds).

    Attributes:
        name: What the row holds.
        low: Lower bound.
        high: Upper bound.
        unit: Unit and frame.
    """

    name: str
    low: float
    high: float
    unit: str


def _rows(
    names_units: Sequence[tuple[str, str]], low: float, high: float
) -> tuple[ObservationRow, ...]:
    return tuple(ObservationRow(name, low, high, unit) for name, unit in names_units)


_ERROR = "goal position - object position"
_ROTATION = "rotation vector object -> goal"
_TWIST = "unit ranked twist"
_TWIST_UNIT = "object, [v, L w] normalized"

#: Observation rows shared by every task (then the task's extra rows, then the slots).
COMMON_ROWS: tuple[ObservationRow, ...] = (
    *_rows([(f"{_ERROR}, {a}", "world, m") for a in "xyz"], -1.0, 1.0),
    *_rows([(f"{_ERROR}, {a}", "object, m") for a in "xyz"], -1.0, 1.0),
    *_rows([(f"{_ROTATION}, {a}", "world, rad") for a in "xyz"], -math.pi, math.pi),
    ObservationRow("goal_distance", 0.0, 2.0, "m"),
    ObservationRow("number of environment contacts", 0.0, 32.0, "count"),
    *_rows([(f"env contact on face {f}", "object, flag") for f in FACE_NAMES], 0.0, 1.0),
)

#: Rows per slot, in order. The twist rows are the unit twist the slot's primitive was ranked
#: by (``SlotFill.unit_twist``): its certificate, or, for a mode without strict rows (all
#: contacts sticking, e.g. a block tilted on an edge), the projection ``P_V d`` of the slot's
#: motion onto the mode's velocity subspace, the twist the executor holds.
SLOT_ROWS: tuple[ObservationRow, ...] = (
    ObservationRow("mask bit (slot holds a feasible primitive)", 0.0, 1.0, "flag"),
    *_rows([(f"{_TWIST}, {c}", _TWIST_UNIT) for c in ("v_x", "v_y", "v_z")], -1.0, 1.0),
    *_rows([(f"{_TWIST}, {c}", _TWIST_UNIT) for c in ("L w_x", "L w_y", "L w_z")], -1.0, 1.0),
    ObservationRow("progress: cos(ranked twist, goal twist); 0 if empty", -1.0, 1.0, "1"),
)


@dataclass(frozen=True)
class ObservationLayout:
    """Where each row of an env's observation is, and its bounds.

    Attributes:
        rows: The rows before the slots: :data:`COMMON_ROWS`, then the task's extra rows.
        n_slots: Action slots (the release action included), each :data:`SLOT_ROWS`.
    """

    rows: tuple[ObservationRow, ...]
    n_slots: int

    @property
    def size(self) -> int:
        """Length of the observation vector."""
        return len(self.rows) + len(SLOT_ROWS) * self.n_slots

    def slot_offset(self, i: int) -> int:
        """Index of slot ``i``'s first row (its mask bit)."""
        return len(self.rows) + len(SLOT_ROWS) * i

    @cached_property
    def low(self) -> np.ndarray:
        """Lower bounds, shape (size,), float32."""
        return np.array(
            [r.low for r in self.rows] + [r.low for r in SLOT_ROWS] * self.n_slots,
            dtype=np.float32,
        )

    @cached_property
    def high(self) -> np.ndarray:
        """Upper bounds, shape (size,), float32."""
        return np.array(
            [r.high for r in self.rows] + [r.high for r in SLOT_ROWS] * self.n_slots,
            dtype=np.float32,
        )


def face_contact_flags(normals: FloatArray) -> FloatArray:
    """Which object faces touch the environment.

    Args:
        normals: Environment contact normals, shape (n_contacts, 3), object frame, into
            the object.

    Returns:
        Shape (6,), 0 or 1 per face of :data:`FACE_NAMES` (outward normals ±x, ±y, ±z).
    """
    normals = np.reshape(np.asarray(normals, dtype=np.float64), (-1, 3))
    if normals.shape[0] == 0:
        return np.zeros(6)
    cosines = (-normals) @ _FACE_NORMALS.T  # (n, 6)
    return (cosines.max(axis=0) > _FACE_COSINE).astype(np.float64)


def observe(
    layout: ObservationLayout,
    *,
    position: FloatArray,
    quaternion: FloatArray,
    goal_position: FloatArray,
    goal_quaternion: FloatArray,
    goal_distance: float,
    normals: FloatArray,
    extra: FloatArray,
    fills: Sequence[SlotFill],
    holding: bool,
    goal_twist: FloatArray,
    length_scale: float,
) -> np.ndarray:
    """The observation vector of a state, float32, non-finite values as 0, clipped to bounds.

    Args:
        layout: The env's layout (``len(fills) + 1 == layout.n_slots``).
        position: Object position, shape (3,), world (m).
        quaternion: Object orientation, shape (4,), xyzw, world.
        goal_position: Goal position of the object frame, shape (3,), world (m).
        goal_quaternion: Goal orientation, shape (4,), xyzw, world.
        goal_distance: The task's goal distance (m).
        normals: Environment contact normals, shape (n_contacts, 3), object frame.
        extra: The task's extra rows' values, shape (len(layout.rows) - len(COMMON_ROWS),).
        fills: What each primitive slot holds, slot order.
        holding: Whether fingertips hold the object (the release slot's mask bit).
        goal_twist: Displacement twist towards the goal, shape (6,), object frame (m, rad).
        length_scale: The scene's length scale ``L`` (m) of the ``[v, L w]`` coordinates.

    Returns:
        Shape (layout.size,), float32.
    """
    error = np.asarray(goal_position, dtype=np.float64) - position
    R = rotation_matrix(quaternion)
    normals = np.reshape(np.asarray(normals, dtype=np.float64), (-1, 3))
    common = np.concatenate(
        [
            error,
            R.T @ error,
            rotation_vector(quaternion, goal_quaternion),
            [goal_distance, normals.shape[0]],
            face_contact_flags(normals),
            extra,
        ]
    )
    goal_size = float(np.linalg.norm(scaled_twist(goal_twist, length_scale)))
    per_slot = []
    for f in fills:
        cosine = f.progress / goal_size if f.filled and goal_size > 0.0 else 0.0
        per_slot.append([float(f.filled), *f.unit_twist, cosine])
    per_slot.append([float(holding), *np.zeros(6), 0.0])  # release
    obs = np.concatenate([common, np.array(per_slot, dtype=np.float64).reshape(-1)])
    obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
    return np.clip(obs.astype(np.float32), layout.low, layout.high)
