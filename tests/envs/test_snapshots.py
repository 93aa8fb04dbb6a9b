"""The snapshot store: tokens, lookups and what clear hands back."""

from __future__ import annotations

import numpy as np
import pytest

from amp_gym.envs.snapshots import EnvSnapshot, SnapshotStore
from amp_gym.errors import InvalidOption


def _snapshot(world):
    return EnvSnapshot(
        world=world,
        n_steps=0,
        task={},
        rng={},
        fills=None,
        obs=np.zeros(3, dtype=np.float32),
        info={},
        distance=0.0,
        holding=None,
    )


def test_tokens_count_up_and_are_never_reused():
    store = SnapshotStore()
    a, b = store.add(_snapshot(7)), store.add(_snapshot(8))
    assert (a, b) == (0, 1) and store.get(b).world == 8
    assert store.pop(a).world == 7
    assert store.add(_snapshot(9)) == 2  # not the removed 0
    assert sorted(s.world for s in store.clear()) == [8, 9] and store.clear() == []


@pytest.mark.parametrize("token", [0, -1, "a", None])
def test_an_unknown_or_removed_token_is_one_line_naming_it(token):
    store = SnapshotStore()
    store.pop(store.add(_snapshot(1)))
    with pytest.raises(InvalidOption) as error:
        store.get(token)
    assert str(error.value) == (
        f"token: expected a token of save_state not removed since the last reset, got {token!r}"
    )
    with pytest.raises(InvalidOption):
        store.pop(token)
