"""Gymnasium envs whose actions are AMP primitives, and their tasks.

Importing this package imports pybullet (through :mod:`amp_gym.sim`); ``import amp_gym``
only registers the ids with string entry points.
"""

from __future__ import annotations

from amp_gym import ENV_IDS
from amp_gym.envs.amp_runner import AmpRunner
from amp_gym.envs.base import PrimitiveEnv
from amp_gym.envs.book_from_shelf import BookFromShelfEnv, BookFromShelfOptions, BookFromShelfTask
from amp_gym.envs.executor import ExecutionResult, ExecutionSettings, execute_primitive
from amp_gym.envs.flip_block import FlipBlockEnv, FlipBlockOptions, FlipBlockTask
from amp_gym.envs.handwritten import HandWrittenEnv
from amp_gym.envs.low_level import LowLevelEnv
from amp_gym.envs.moved import moved_names
from amp_gym.envs.observation import ObservationLayout
from amp_gym.envs.options import CommonOptions, option_defaults, resolve_options
from amp_gym.envs.peg_out_of_hole import PegOutOfHoleEnv, PegOutOfHoleOptions, PegOutOfHoleTask
from amp_gym.envs.pick_up_book import PickUpBookEnv, PickUpBookOptions, PickUpBookTask
from amp_gym.envs.pivot_block import PivotBlockEnv, PivotBlockOptions, PivotBlockTask
from amp_gym.envs.push_box import PushBoxEnv, PushBoxOptions, PushBoxTask
from amp_gym.envs.retrieve_bottle import (
    RetrieveBottleEnv,
    RetrieveBottleOptions,
    RetrieveBottleTask,
)
from amp_gym.envs.reward import REWARD, RewardTerms
from amp_gym.envs.slots import Slot, SlotFill, fill_slots, make_slots
from amp_gym.envs.task import Motion, Task

__all__ = [
    # envs
    "PrimitiveEnv",
    "PushBoxEnv",
    "PivotBlockEnv",
    "PickUpBookEnv",
    "RetrieveBottleEnv",
    "FlipBlockEnv",
    "PegOutOfHoleEnv",
    "BookFromShelfEnv",
    # baselines (issue 12)
    "HandWrittenEnv",
    "LowLevelEnv",
    # tasks
    "Task",
    "Motion",
    "PushBoxTask",
    "PivotBlockTask",
    "PickUpBookTask",
    "RetrieveBottleTask",
    "FlipBlockTask",
    "PegOutOfHoleTask",
    "BookFromShelfTask",
    # options
    "CommonOptions",
    "PushBoxOptions",
    "PivotBlockOptions",
    "PickUpBookOptions",
    "RetrieveBottleOptions",
    "FlipBlockOptions",
    "PegOutOfHoleOptions",
    "BookFromShelfOptions",
    "resolve_options",
    "option_defaults",
    # machinery
    "AmpRunner",
    "Slot",
    "SlotFill",
    "fill_slots",
    "make_slots",
    "ExecutionSettings",
    "ExecutionResult",
    "execute_primitive",
    "ObservationLayout",
    "REWARD",
    "RewardTerms",
    "ENV_IDS",
]

__getattr__ = moved_names(__name__)
