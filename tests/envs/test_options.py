"""Env options: typed frozen dataclasses, names and values checked by resolve_options (no sim)."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from amp_gym.envs import (
    CommonOptions,
    FlipBlockTask,
    PickUpBookOptions,
    PickUpBookTask,
    PivotBlockTask,
    PushBoxOptions,
    PushBoxTask,
    RetrieveBottleTask,
    option_defaults,
)
from amp_gym.envs.options import resolve_options
from amp_gym.errors import InvalidOption

TASKS = (PushBoxTask, PivotBlockTask, PickUpBookTask, RetrieveBottleTask, FlipBlockTask)
NAN = float("nan")


def test_unknown_option_names_it_with_a_suggestion():
    with pytest.raises(
        InvalidOption,
        match=re.escape("unknown option 'table_fricton'; did you mean \"table_friction\"?"),
    ):
        resolve_options(PushBoxTask, {"table_fricton": 0.3})


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"table_friction": -1.0}, "table_friction"),
        ({"cs_method": "hul"}, 'did you mean "hull"'),
        ({"randomize": {"mas": 0.1}}, 'did you mean "mass"'),
        ({"randomize": {"mass": 1.5}}, "randomize['mass']"),
        ({"render_width": 0}, "render_width"),
        ({"goal_position_range": 0.01}, "goal_position_range"),
        ({"object_mass": 0.0}, "object_mass"),
    ],
)
def test_bad_option_values_raise_naming_the_option(options, field):
    with pytest.raises(InvalidOption, match=re.escape(field)):
        resolve_options(PushBoxTask, options)


def test_options_resolve_with_task_defaults():
    s = resolve_options(PushBoxTask, {"object_mass": 2})
    assert isinstance(s, PushBoxOptions)
    assert s.table_friction == PushBoxTask.table_friction and s.object_mass == 2.0
    assert s.translation_step == 0.025 and s.cs_method == "hull"


@pytest.mark.parametrize(
    ("options", "message"),
    [  # the exact one-line messages (those before the options became dataclasses)
        ({"table_friction": NAN}, "table_friction: expected a finite number >= 0.0, got nan"),
        ({"object_friction": "a"}, "object_friction: expected a number, got str 'a'"),
        ({"fingertip_friction": True}, "fingertip_friction: expected a number, got bool True"),
        (
            {"fingertip_friction": math.inf},
            "fingertip_friction: expected a finite number >= 0.0, got inf",
        ),
        ({"min_alignment": 1.0}, "min_alignment: expected a cosine in [0, 1), got 1.0"),
        ({"min_alignment": -0.1}, "min_alignment: expected a finite number >= 0.0, got -0.1"),
        ({"horizon": NAN}, "horizon: expected a finite number > 0.0, got nan"),
        ({"model_mass": -2}, "model_mass: expected a finite number > 0.0, got -2"),
        ({"model_fingertip_friction": "x"}, "model_fingertip_friction: expected a number, got str 'x'"),
        (
            {"ss_method": "zono"},
            "ss_method: expected one of arrangement, zonotope, brute, got 'zono'; did you mean \"zonotope\"?",
        ),
        ({"render_height": 2.0}, "render_height: expected a positive integer (pixels), got 2.0"),
        (
            {"render_substeps": -1},
            "render_substeps: expected an integer >= 0 (physics steps), got -1",
        ),
        (
            {"randomize": "yes"},
            "randomize: expected True, False or a dict {key: (low, high)}, got 'yes'",
        ),
        ({"goal_position_range": -1}, "goal_position_range: expected a positive number, got -1"),
        ({"goal_position_range": 0.01}, "goal_position_range: expected > 0.04 m, got 0.01"),
        ({"rotation_step": True}, "rotation_step: expected a positive number, got True"),
        ({"translation_step": NAN}, "translation_step: expected a positive number, got nan"),
        ({"goal_yaw_range": math.inf}, "goal_yaw_range: expected a positive number, got inf"),
        # several bad values: the first in field order (common fields, then the task's)
        (
            {"table_friction": -1, "horizon": -1},
            "table_friction: expected a finite number >= 0.0, got -1",
        ),
        (
            {"render_width": 0, "object_mass": -1},
            "object_mass: expected a finite number > 0.0, got -1",
        ),
        ({"translation_step": 0, "horizon": 0}, "horizon: expected a finite number > 0.0, got 0"),
    ],
)
def test_bad_values_give_the_documented_one_line_message(options, message):
    with pytest.raises(InvalidOption) as error:
        resolve_options(PushBoxTask, options)
    assert str(error.value) == message


@pytest.mark.parametrize(
    ("task_cls", "options", "message"),
    [
        (PivotBlockTask, {"goal_side": 0}, "goal_side: expected 1, -1 or None, got 0"),
        (
            FlipBlockTask,
            {"flip_direction": "x"},
            "flip_direction: expected one of +x, -x, +y, -y or None, got 'x'",
        ),
        (PickUpBookTask, {"lift_step": 0}, "lift_step: expected a positive number, got 0"),
        (
            PickUpBookTask,
            {"fingertip_max_force": -5},
            "fingertip_max_force: expected a finite number > 0.0, got -5",
        ),
        (
            RetrieveBottleTask,
            {"lift_height": -1},
            "lift_height: expected a positive number, got -1",
        ),
    ],
)
def test_task_options_are_checked_with_the_task(task_cls, options, message):
    with pytest.raises(InvalidOption) as error:
        resolve_options(task_cls, options)
    assert str(error.value) == message


@pytest.mark.parametrize("task_cls", TASKS)
def test_unknown_names_list_exactly_the_fields_of_the_task_options(task_cls):
    with pytest.raises(InvalidOption) as error:
        resolve_options(task_cls, {"bogus": 1})
    names = sorted(f.name for f in dataclasses.fields(task_cls.options_class))
    assert (
        str(error.value) == f"{task_cls.name}: unknown option 'bogus' (options: {', '.join(names)})"
    )
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("task_cls", TASKS)
def test_the_defaults_resolve_to_a_frozen_instance_of_the_task_options(task_cls):
    options = resolve_options(task_cls, {})
    assert type(options) is task_cls.options_class and isinstance(options, CommonOptions)
    assert options.table_friction == task_cls.table_friction  # None: the task's default
    assert options.randomize == {k: (r.low, r.high) for k, r in task_cls.variation.items()}
    assert resolve_options(task_cls, {"randomize": False}).randomize == {}
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.horizon = 1.0  # type: ignore[misc]
    # every common field is a field of the task's class, in the same order (checked first)
    common = [f.name for f in dataclasses.fields(CommonOptions)]
    assert [f.name for f in dataclasses.fields(options)][: len(common)] == common


def test_a_task_may_change_a_common_default():
    assert option_defaults(CommonOptions)["fingertip_max_force"] == 20.0
    assert option_defaults(PickUpBookOptions)["fingertip_max_force"] == 25.0
    assert resolve_options(PickUpBookTask, {}).fingertip_max_force == 25.0
    assert resolve_options(PushBoxTask, {}).fingertip_max_force == 20.0


def test_numbers_keep_the_types_the_env_reads():
    s = resolve_options(PushBoxTask, {"horizon": 1, "translation_step": 1, "table_friction": 1})
    assert type(s.horizon) is float and type(s.table_friction) is float
    assert type(s.translation_step) is int  # task step sizes are kept as given
    assert resolve_options(PivotBlockTask, {"goal_side": -1}).goal_side == -1
