"""The benchmark runner, `amp-gym bench --quick`, and the plots."""

from __future__ import annotations

import json

import pytest

from amp_gym.bench import BenchConfig, benchmark_scene, run_benchmark
from amp_gym.bench.plots import plot_enumeration_times, plot_mode_counts, plot_scaling
from amp_gym.bench.runner import amp_columns, summary
from amp_gym.bench.scaling import run_scaling
from amp_gym.cli import main


def test_bench_quick_writes_results_and_prints_a_table(tmp_path, capsys):
    assert main(["bench", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| scene | contacts |" in out and "box_on_table" in out
    data = json.loads((tmp_path / "bench.json").read_text())
    assert {"machine", "summary", "rows", "command"} <= set(data)
    assert data["machine"]["cores"]
    rows = {r["scene"]: r for r in data["rows"]}
    assert rows["box_on_table"]["n_cs"] == 10 and rows["box_on_table"]["n_ss_total"] == 196
    assert all(r["methods_agree"] and r["amp"]["feasible_agree"] for r in data["rows"])
    assert (tmp_path / "bench.csv").read_text().startswith("scene,")


def test_second_run_gives_the_same_counts(tmp_path):
    scenes = [("box_on_table", benchmark_scene("box_on_table"))]
    config = BenchConfig(repeats=1)
    a = run_benchmark(scenes, config, amp_columns, progress=False)[0]
    b = run_benchmark(scenes, config, amp_columns, progress=False)[0]
    assert (a.n_cs, a.n_ss_total, a.amp["n_feasible"], a.amp["amp_lp_solves"]) == (
        b.n_cs,
        b.n_ss_total,
        b.amp["n_feasible"],
        b.amp["amp_lp_solves"],
    )


def test_unknown_scene_exits_2(capsys):
    assert main(["bench", "--scenes", "box_on_tabel"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "box_on_table" in err


def test_plots_write_pngs(tmp_path):
    rows = run_benchmark(
        [("sphere_on_table", benchmark_scene("sphere_on_table"))],
        BenchConfig(repeats=1, amp=False),
        progress=False,
    )
    for fn, name in ((plot_enumeration_times, "a.png"), (plot_mode_counts, "b.png")):
        path = fn(rows, tmp_path / name)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert summary(rows)["cs_hull_ms_median"] is not None


@pytest.mark.slow
def test_scaling_gives_up_past_the_budget(tmp_path):
    result = run_scaling([2, 4], kind="corner", repeats=1, budget_s=1e-9, progress=False)
    # every method exceeds a zero budget on the first size, and is skipped afterwards
    assert all(points[1][1] is None for points in result.values())
    plot_scaling(result, tmp_path / "s.png")
