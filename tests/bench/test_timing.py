"""The benchmark timer: warm-up, garbage collector off, interleaved rounds, medians."""

from __future__ import annotations

import gc
from types import SimpleNamespace

import pytest

from amp_gym.bench import timing
from amp_gym.bench.timing import (
    Sample,
    gc_paused,
    interleaved_medians_ms,
    interleaved_samples,
    measure,
    median_of,
)


class FakeClock:
    """Wall and CPU clocks (s) that only move when a timed function says so."""

    def __init__(self) -> None:
        self.wall = 0.0
        self.cpu = 0.0

    def advance(self, wall_ms: float, cpu_ms: float | None = None) -> None:
        self.wall += wall_ms / 1e3
        self.cpu += (wall_ms if cpu_ms is None else cpu_ms) / 1e3


@pytest.fixture
def clock(monkeypatch):
    fake = FakeClock()
    monkeypatch.setattr(
        timing,
        "time",
        SimpleNamespace(perf_counter=lambda: fake.wall, process_time=lambda: fake.cpu),
    )
    return fake


def scripted(clock: FakeClock, durations_ms, calls: list, key: str):
    """A function whose i-th call takes ``durations_ms[i]`` and is logged in ``calls``."""
    it = iter(durations_ms)

    def fn():
        calls.append(key)
        clock.advance(next(it))
        return key

    return fn


def test_measure_times_both_clocks_and_returns_the_value(clock):
    sample = measure(lambda: clock.advance(4.0, 1.5) or "done")
    assert sample == Sample(wall_ms=pytest.approx(4.0), cpu_ms=pytest.approx(1.5), value="done")


def test_warm_up_rounds_are_run_but_not_timed(clock):
    calls: list[str] = []
    fns = {"a": scripted(clock, [100, 100, 1, 2, 3], calls, "a")}
    samples = interleaved_samples(fns, 3, warmup=2)
    assert calls == ["a"] * 5
    assert [s.wall_ms for s in samples["a"]] == pytest.approx([1, 2, 3])
    assert [s.value for s in samples["a"]] == ["a"] * 3


def test_rounds_interleave_the_functions(clock):
    calls: list[str] = []
    fns = {k: scripted(clock, [1] * 4, calls, k) for k in ("a", "b", "c")}
    interleaved_samples(fns, 3, warmup=1)
    assert calls == ["a", "b", "c"] * 4


def test_medians_per_function_and_clock(clock):
    calls: list[str] = []
    fns = {
        "slow": scripted(clock, [0, 5, 1, 30], calls, "s"),
        "fast": scripted(clock, [0, 2, 2, 2], calls, "f"),
    }
    assert interleaved_medians_ms(fns, 3) == {
        "slow": pytest.approx(5.0),
        "fast": pytest.approx(2.0),
    }
    cpu = {"x": lambda: clock.advance(10.0, 3.0)}
    assert interleaved_medians_ms(cpu, 2, warmup=0, clock="cpu") == {"x": pytest.approx(3.0)}
    with pytest.raises(ValueError, match='clock: expected "wall" or "cpu", got \'gpu\''):
        median_of([Sample(1.0, 1.0)], "gpu")


def test_garbage_collector_is_off_while_timing_and_restored(clock):
    seen = []
    assert gc.isenabled()
    interleaved_samples({"a": lambda: seen.append(gc.isenabled())}, 2)
    assert seen == [False, False, False] and gc.isenabled()
    gc.disable()
    try:
        with gc_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # it was off before: it stays off
    finally:
        gc.enable()


def test_a_function_over_budget_drops_out(clock):
    calls: list[str] = []
    fns = {
        "explodes": scripted(clock, [1, 2, 50, 1], calls, "x"),
        "steady": scripted(clock, [1, 1, 1, 1], calls, "s"),
    }
    samples = interleaved_samples(fns, 3, budget_ms=10.0)
    assert calls == ["x", "s", "x", "s", "x", "s", "s"]
    assert [s.wall_ms for s in samples["explodes"]] == pytest.approx([2, 50])
    assert len(samples["steady"]) == 3


def test_a_warm_up_over_budget_is_the_only_sample(clock):
    calls: list[str] = []
    samples = interleaved_samples({"x": scripted(clock, [20, 1], calls, "x")}, 3, budget_ms=10.0)
    assert calls == ["x"]
    assert [s.wall_ms for s in samples["x"]] == pytest.approx([20])


def test_at_least_one_round():
    samples = interleaved_samples({"a": lambda: None}, 0, warmup=0)
    assert len(samples["a"]) == 1


def test_machine_info_names_the_versions():
    info = timing.machine_info()
    assert set(info) == {"cpu", "cores", "python", "numpy", "scipy", "highspy"}
    assert int(info["cores"]) >= 1
