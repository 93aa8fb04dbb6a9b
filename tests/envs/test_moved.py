"""Names that moved fail loudly on import, naming a replacement that exists."""

from __future__ import annotations

import importlib

import pytest

from amp_gym.envs.moved import MOVED

CASES = [(module, name, new) for module, table in MOVED.items() for name, new in table.items()]


@pytest.mark.parametrize(("module", "name", "new"), CASES)
def test_a_moved_name_raises_naming_its_replacement_which_imports(module, name, new):
    with pytest.raises(ImportError, match=rf"^{module}\.{name} is gone: use "):
        exec(f"from {module} import {name}", {})
    path = new.split()[0]
    home, _, attribute = path.rpartition(".")
    assert getattr(importlib.import_module(home), attribute) is not None
    assert name not in dir(importlib.import_module(module))


def test_other_missing_names_are_plain_attribute_errors():
    import amp_gym.envs.base as base

    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        base.nope  # noqa: B018
    assert not hasattr(base, "nope")
