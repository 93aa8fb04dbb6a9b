"""bench-env times steps by the benchmark timer's rules: a warm-up step, GC off, lockstep."""

from __future__ import annotations

import gc
from types import SimpleNamespace

import gymnasium
import numpy as np

from amp_gym.bench import env as bench_env_module


class FakeEnv:
    """Three slots, the last the most promising; every step is logged with the GC state."""

    log: list[tuple[str, object]] = []

    def __init__(self, name: str) -> None:
        self.name = name
        self.runner = SimpleNamespace(n_fallbacks=0)
        self.timing_ms = {"amp": 1.0, "total": 2.0}
        self.n_planning_errors = 0
        self.unwrapped = self

    def _info(self) -> dict:
        return {"action_mask": np.array([True, True, True]), "slot_progress": np.array([0, 1, 2.0])}

    def reset(self, seed=None):
        FakeEnv.log.append((self.name, f"reset {seed}"))
        return None, self._info()

    def step(self, action):
        FakeEnv.log.append((self.name, ("step", action, gc.isenabled())))
        return None, 0.0, False, False, self._info()

    def close(self):
        FakeEnv.log.append((self.name, "close"))


def test_bench_env_warms_up_then_times_in_lockstep_with_gc_off(monkeypatch):
    made: list[str] = []

    def make(env_id, **options):
        made.append(options["cfg"])
        return FakeEnv(f"{options['cfg']}#{made.count(options['cfg'])}")

    monkeypatch.setattr(gymnasium, "make", make)
    FakeEnv.log = []
    configs = {"a": {"cfg": "a"}, "b": {"cfg": "b"}}
    result = bench_env_module.bench_env("fake/Env-v0", n_steps=3, seed=7, configs=configs)
    # the timed envs first, then one throwaway env per configuration for the warm-up
    assert made == ["a", "b", "a", "b"]
    warm = [e for e in FakeEnv.log if e[0].endswith("#2")]
    assert warm == [
        ("a#2", "reset 7"),
        ("a#2", ("step", 2, True)),
        ("a#2", "close"),
        ("b#2", "reset 7"),
        ("b#2", ("step", 2, True)),
        ("b#2", "close"),
    ]
    timed = [(name, e[1]) for name, e in FakeEnv.log if isinstance(e, tuple) and "#1" in name]
    assert timed == [("a#1", 2), ("b#1", 2)] * 3  # lockstep: a, b, a, b, ...
    gc_during_timed = [e[2] for n, e in FakeEnv.log if isinstance(e, tuple) and "#1" in n]
    assert gc_during_timed == [False] * 6 and gc.isenabled()
    assert result["same_trajectory"] and result["n_steps"] == 3
    for c in result["configs"].values():
        assert c["median_ms"]["amp"] == 1.0 and c["steps_per_s"] > 0
