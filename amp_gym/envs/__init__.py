"""Gymnasium envs whose actions are AMP primitives, and their tasks.

Importing this package imports pybullet (through :mod:`amp_gym.sim`); ``import amp_gym``
only registers the ids with string entry points.
"""

from __future__ import annotations

from amp_gym import ENV_IDS
from amp_gym.envs.base import COMMON_OPTIONS, REWARD, PrimitiveEnv
from amp_gym.envs.executor import ExecutionResult, ExecutionSettings, execute_primitive
from amp_gym.envs.pick_up_book import PickUpBookEnv, PickUpBookTask
from amp_gym.envs.pivot_block import PivotBlockEnv, PivotBlockTask
from amp_gym.envs.push_box import PushBoxEnv, PushBoxTask
from amp_gym.envs.retrieve_bottle import RetrieveBottleEnv, RetrieveBottleTask
from amp_gym.envs.slots import AmpRunner, Slot, SlotFill, fill_slots, make_slots
from amp_gym.envs.task import Motion, Task

__all__ = [
    # envs
    "PrimitiveEnv",
    "PushBoxEnv",
    "PivotBlockEnv",
    "PickUpBookEnv",
    "RetrieveBottleEnv",
    # tasks
    "Task",
    "Motion",
    "PushBoxTask",
    "PivotBlockTask",
    "PickUpBookTask",
    "RetrieveBottleTask",
    # machinery
    "AmpRunner",
    "Slot",
    "SlotFill",
    "fill_slots",
    "make_slots",
    "ExecutionSettings",
    "ExecutionResult",
    "execute_primitive",
    "COMMON_OPTIONS",
    "REWARD",
    "ENV_IDS",
]
