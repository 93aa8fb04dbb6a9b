"""The results harness (agents.harness, agents.report, scripts/make_results.py) on the fake env."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from agents import SearchAgent, harness, report
from agents import experiments as ex
from agents.replay import ReplayAgent
from agents.rollout import make_env, run_rollouts, wilson_interval
from agents.training import TrainResult
from amp_gym.provenance import CODE_PATHS, git_state, provenance, reuse_verdict, same_code
from tests.agents.conftest import FAKE_ID, REPO_ROOT

SEEDS = (100_000, 100_001, 100_002)


def load_script():
    spec = importlib.util.spec_from_file_location(
        "make_results", REPO_ROOT / "scripts" / "make_results.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_results"] = module
    spec.loader.exec_module(module)
    return module


def _git(repo, *args):
    subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)  # fmt: skip


def _head(repo):
    return git_state(repo)["commit"]


@pytest.fixture
def repo(tmp_path):
    """A small git repository with code files, a doc and an ignored runs folder."""
    root = tmp_path / "repo"
    (root / "amp_gym").mkdir(parents=True)
    (root / "agents").mkdir()
    (root / "docs").mkdir()
    (root / "amp_gym" / "core.py").write_text("X = 1\n")
    (root / "agents" / "a.py").write_text("A = 1\n")
    (root / "train.py").write_text("T = 1\n")
    (root / "docs" / "results.md").write_text("old\n")
    (root / ".gitignore").write_text("runs/\n")
    _git(root, "init", "-q")
    _git(root, "add", "-A")
    _git(root, "commit", "-qm", "one")
    return root


def _cell(name="table/FakeReach/greedy", agent="greedy", seeds=SEEDS, **kw):
    return ex.Cell(name, "rollout", FAKE_ID, kw.pop("env_kwargs", {}), agent,
                   kw.pop("agent_kwargs", {}), tuple(seeds), label=agent, **kw)  # fmt: skip


# ----------------------------------------------------------------------------- provenance


def test_git_state_sees_code_changes_but_not_docs_or_ignored_files(repo):
    state = git_state(repo)
    assert len(state["commit"]) == 40 and state["dirty"] is False
    (repo / "docs" / "results.md").write_text("new\n")  # the report the run rewrites
    (repo / "runs").mkdir()
    (repo / "runs" / "r.json").write_text("{}")
    assert git_state(repo)["dirty"] is False
    (repo / "agents" / "new.py").write_text("")  # untracked code counts
    assert git_state(repo)["dirty_paths"] == ["agents/new.py"]
    (repo / "agents" / "new.py").unlink()
    (repo / "train.py").write_text("T = 2\n")
    assert git_state(repo)["dirty"] is True
    assert git_state(repo.parent)["commit"] is None  # not a work tree


def test_reuse_is_refused_at_another_commit_and_accepted_when_only_docs_differ(repo):
    made = provenance(repo)
    ok, why = reuse_verdict(made, provenance(repo), repo)
    assert ok and why.startswith("same commit")
    (repo / "docs" / "results.md").write_text("rendered\n")
    _git(repo, "commit", "-qam", "docs only")
    ok, why = reuse_verdict(made, provenance(repo), repo)
    assert ok and "code identical" in why and " ".join(CODE_PATHS) in why
    (repo / "amp_gym" / "core.py").write_text("X = 2\n")
    _git(repo, "commit", "-qam", "code")
    ok, why = reuse_verdict(made, provenance(repo), repo)
    assert not ok and "differ" in why and made["commit"][:12] in why
    assert "\n" not in why
    assert not same_code(made["commit"], _head(repo), repo)


def test_dirty_records_and_dirty_trees_are_never_reused(repo):
    (repo / "agents" / "a.py").write_text("A = 2\n")
    dirty = provenance(repo)
    assert dirty["dirty"] is True
    ok, why = reuse_verdict(dirty, dirty, repo)
    assert not ok and "uncommitted" in why
    clean = {**dirty, "dirty": False}
    ok, why = reuse_verdict(clean, dirty, repo)
    assert not ok and "the code now has uncommitted changes (agents/a.py)" in why
    ok, why = reuse_verdict({**clean, "commit": "0" * 40}, {**clean, "commit": _head(repo)}, repo)
    assert not ok and "not found" in why
    assert reuse_verdict({}, clean, repo) == (False, "it records no commit")


# ----------------------------------------------------------------------------- records


def test_a_record_states_commit_versions_kwargs_seeds_wall_time_and_episodes(tmp_path, repo):
    cell = _cell(env_kwargs={"p_empty": 0.1}, agent="search", agent_kwargs={"max_nodes": 8})
    records = harness.run_cells([cell], tmp_path, progress=False, repo=repo)
    rec = json.loads((tmp_path / "table/FakeReach/greedy.json").read_text())
    assert rec == {k: v for k, v in records[cell.name].items() if k != "reuse"}
    prov = rec["provenance"]
    assert prov["commit"] == _head(repo) and prov["dirty"] is False
    for pkg in ("amp_gym", "numpy", "scipy", "highspy", "pybullet", "gymnasium", "torch"):
        assert pkg in prov["versions"]
    assert rec["cell"]["env_id"] == FAKE_ID and rec["cell"]["env_kwargs"] == {"p_empty": 0.1}
    assert rec["cell"]["agent_kwargs"] == {"max_nodes": 8} and rec["cell"]["seeds"] == list(SEEDS)
    assert rec["wall_s"] > 0
    res = rec["result"]
    assert res["env_kwargs"] == {"p_empty": 0.1} and res["agent_kwargs"] == {"max_nodes": 8}
    assert [e["seed"] for e in res["episodes"]] == list(SEEDS)
    assert all(len(e["initial_condition"]) == 16 for e in res["episodes"])
    assert res["n_distinct_initial_conditions"] == 3


def test_a_second_run_skips_finished_cells_and_resumes_after_an_interruption(tmp_path, repo,
                                                                              monkeypatch):  # fmt: skip
    cells = [_cell(f"table/FakeReach/{a}", a) for a in ("random", "greedy")]
    real = harness.run_cell
    calls = []

    def interrupted(cell, *args, **kwargs):
        calls.append(cell.name)
        if cell.name.endswith("greedy"):
            raise KeyboardInterrupt
        return real(cell, *args, **kwargs)

    monkeypatch.setattr(harness, "run_cell", interrupted)
    with pytest.raises(KeyboardInterrupt):
        harness.run_cells(cells, tmp_path, reuse=True, progress=False, repo=repo)
    assert (tmp_path / "table/FakeReach/random.json").is_file()  # written as it finished
    monkeypatch.setattr(harness, "run_cell", real)
    log = []
    records = harness.run_cells(cells, tmp_path, reuse=True, progress=False, repo=repo,
                                log=log.append)  # fmt: skip
    assert log[0].startswith("reused table/FakeReach/random: same commit")
    assert records["table/FakeReach/random"]["reuse"].startswith("same commit")
    assert "run table/FakeReach/greedy" in log

    def no_run(*args, **kwargs):
        raise AssertionError("a finished cell was run again")

    monkeypatch.setattr(harness, "run_cell", no_run)
    again = harness.run_cells(cells, tmp_path, reuse=True, progress=False, repo=repo)
    assert set(again) == {c.name for c in cells}
    # without --reuse every cell runs again
    with pytest.raises(AssertionError, match="run again"):
        harness.run_cells(cells, tmp_path, reuse=False, progress=False, repo=repo)


def test_records_of_other_code_settings_or_inputs_are_refused(tmp_path, repo):
    plan = _cell("robust/v/nominal", "search", agent_kwargs={"max_nodes": 4})
    fixed = _cell("robust/v/w0_fixed_plan", "fixed plan", needs=(plan.name,))
    harness.run_cells([plan, fixed], tmp_path, progress=False, repo=repo)
    now = provenance(repo)
    assert harness.check_record(fixed, tmp_path, now, repo)[0] is not None
    rec, why = harness.check_record(_cell("robust/v/nominal", "search", seeds=SEEDS[:2]),
                                    tmp_path, now, repo)  # fmt: skip
    assert rec is None and "other settings" in why
    harness.run_cells([plan], tmp_path, progress=False, repo=repo)  # the plan is made again
    rec, why = harness.check_record(fixed, tmp_path, now, repo)
    assert rec is None and "input robust/v/nominal changed" in why
    (repo / "agents" / "a.py").write_text("A = 3\n")
    _git(repo, "commit", "-qam", "agents changed")
    rec, why = harness.check_record(plan, tmp_path, provenance(repo), repo)
    assert rec is None and why.endswith("differ") and "not reused" in why
    assert harness.check_record(_cell("nothing"), tmp_path, now, repo)[1].endswith("no record")


def test_records_of_identical_code_at_a_later_commit_are_reused(tmp_path, repo):
    cell = _cell(agent="random")
    harness.run_cells([cell], tmp_path, progress=False, repo=repo)
    old = _head(repo)
    (repo / "docs" / "results.md").write_text("regenerated\n")
    _git(repo, "commit", "-qam", "docs")
    rec, why = harness.check_record(cell, tmp_path, provenance(repo), repo)
    assert rec is not None and why.startswith(f"made at {old[:12]}, code identical to")


def test_a_record_is_marked_dirty_when_the_code_changed_while_its_cell_ran(tmp_path, repo):
    cell = _cell(agent="random", seeds=SEEDS[:1])
    start = provenance(repo)
    rec = harness.run_cell(cell, tmp_path)
    (repo / "amp_gym" / "core.py").write_text("X = 5\n")  # edited during the run
    rec = harness.write_record(rec, tmp_path, start, {}, repo)
    assert rec["provenance"]["dirty"] is True
    stored = harness.read_record(tmp_path, cell.name)
    assert stored["provenance"]["dirty_paths"] == ["(the code changed during the run)"]


def test_commits_during_a_run_count_only_when_they_change_the_code(tmp_path, repo):
    cell = _cell(agent="random", seeds=SEEDS[:1])
    start = provenance(repo)
    rec = harness.run_cell(cell, tmp_path)
    (repo / "docs" / "results.md").write_text("new\n")
    _git(repo, "commit", "-qam", "docs during the run")
    assert harness.write_record(dict(rec), tmp_path, start, {}, repo)["provenance"]["dirty"] is False
    (repo / "agents" / "a.py").write_text("A = 2\n")
    _git(repo, "commit", "-qam", "code during the run")
    assert harness.write_record(dict(rec), tmp_path, start, {}, repo)["provenance"]["dirty"] is True


def test_the_fixed_plan_replays_the_nominal_cells_actions(tmp_path, repo):
    plan = _cell("robust/v/nominal", "search", agent_kwargs={"max_nodes": 8, "slots": ["*"]})
    same = _cell("robust/v/w0_fixed_plan", "fixed plan", needs=(plan.name,))
    records = harness.run_cells([plan, same], tmp_path, progress=False, repo=repo)
    nominal = records[plan.name]["result"]["episodes"]
    replayed = records[same.name]["result"]["episodes"]
    for a, b in zip(nominal, replayed, strict=True):
        assert b["actions"][: len(a["actions"])] == a["actions"]
        assert (a["success"], a["episode_return"]) == (b["success"], b["episode_return"])
    assert records[same.name]["result"]["agent"] == "fixed plan"


def test_records_go_to_a_tracked_folder_and_only_run_folders_are_ignored():
    mr = load_script()
    assert mr.build_parser().parse_args([]).runs == str(REPO_ROOT / "results")
    assert (REPO_ROOT / "results" / "README.md").is_file()

    def ignored(path):
        done = subprocess.run(["git", "-C", str(REPO_ROOT), "check-ignore", "-q", path],
                              capture_output=True)  # fmt: skip
        return done.returncode == 0

    assert not ignored("results/table/PushBox/greedy.json")
    assert not ignored("results/models/PushBox_s0.zip")  # the evaluated model is committed
    assert ignored("results/models/PushBox_s0/monitor/0.monitor.csv")
    assert ignored("results/models/PushBox_s0/model.zip")


def test_records_committed_by_an_earlier_session_are_reused_at_identical_code(repo, monkeypatch):
    runs = repo / "results"  # a tracked records folder, as make_results.py's default
    cell = _cell(agent="random", seeds=SEEDS[:2])
    harness.run_cells([cell], runs, progress=False, repo=repo)
    assert git_state(repo)["dirty"] is False  # records are not code
    _git(repo, "add", "-A")
    _git(repo, "commit", "-qm", "records")
    made = _head(repo)
    (repo / "docs" / "results.md").write_text("rendered\n")
    _git(repo, "commit", "-qam", "report")
    _git(repo, "clean", "-qfdx")  # a wiped machine: only what is committed is there

    def no_run(*args, **kwargs):
        raise AssertionError("a committed record was run again")

    monkeypatch.setattr(harness, "run_cell", no_run)
    log = []
    [rec] = harness.run_cells([cell], runs, reuse=True, progress=False, repo=repo,
                              log=log.append).values()  # fmt: skip
    assert "code identical" in rec["reuse"] and rec["provenance"]["commit"] != made
    assert log == [f"reused {cell.name}: {rec['reuse']}"]


def test_a_training_cell_keeps_its_evaluated_model_beside_its_record(tmp_path, repo,
                                                                     monkeypatch):  # fmt: skip
    def fake_train(config):
        out = Path(config.out)
        out.mkdir(parents=True)
        (out / "model.zip").write_bytes(b"final")
        (out / "best_model.zip").write_bytes(b"best")
        return TrainResult(summary={"timesteps": 10}, config={"hyperparams": {}})

    curve = {"eval": {"timesteps": [5, 10], "success": [0.5, 1.0]},
             "train": {"timesteps": [4, 8], "success": [0, 1], "time_s": [1.0, 2.0]}}  # fmt: skip
    monkeypatch.setattr(harness, "train", fake_train)
    monkeypatch.setattr(harness, "learning_curve_data", lambda out: curve)
    cell = ex.Cell("train/FakeReach/s0", "train", FAKE_ID, train_seed=0,
                   train={"timesteps": 10, "n_envs": 1, "eval_freq": 5, "eval_episodes": 1})  # fmt: skip
    rec = harness.run_cells([cell], tmp_path, progress=False, repo=repo)[cell.name]
    assert rec["result"]["model"] == "models/FakeReach_s0.zip"
    assert harness.model_dir(cell) == Path("models/FakeReach_s0")
    assert (tmp_path / "models" / "FakeReach_s0.zip").read_bytes() == b"best"
    assert rec["result"]["to_level"]["env_steps"] == 10
    now = provenance(repo)
    assert harness.check_record(cell, tmp_path, now, repo)[0] is not None
    (tmp_path / "models" / "FakeReach_s0.zip").unlink()
    assert "model file is missing" in harness.check_record(cell, tmp_path, now, repo)[1]


def test_with_workers_the_fixed_plan_runs_in_process_and_replays_the_plan(tmp_path, repo):
    plan = _cell("robust/v/nominal", "search", agent_kwargs={"max_nodes": 8})
    fixed = _cell("robust/v/w0_fixed_plan", "fixed plan", needs=(plan.name,))
    [nominal] = harness.run_cells([plan], tmp_path, progress=False, repo=repo).values()
    serial = harness.run_cell(fixed, tmp_path, {plan.name: nominal})
    spread = harness.run_cell(fixed, tmp_path, {plan.name: nominal}, workers=2)  # no Ray needed

    def untimed(rec):
        return [{k: v for k, v in e.items() if k not in ("agent_s", "env_s")}
                for e in rec["result"]["episodes"]]  # fmt: skip

    assert untimed(spread) == untimed(serial)
    for a, b in zip(untimed(nominal), untimed(spread), strict=True):
        assert b["actions"][: len(a["actions"])] == a["actions"] and a["success"] == b["success"]


# ----------------------------------------------------------------------------- seeds, cells


def test_held_out_seeds_are_disjoint_from_every_training_seed(monkeypatch):
    seeds = ex.heldout_seeds()
    assert len(seeds) == ex.N_HELDOUT == 100 and seeds[0] == ex.HELDOUT_SEED0
    used = set()
    for s in ex.TRAIN_SEEDS:
        used |= ex.training_reset_seeds(s, ex.PPO["n_envs"])
    assert used and not used & set(seeds)
    assert {0, 1, 1000} <= used
    ex.check_seeds(ex.Config())
    monkeypatch.setattr(ex, "HELDOUT_SEED0", 1)
    with pytest.raises(ValueError, match="overlap training seeds: \\[1, 2"):
        ex.check_seeds(ex.Config())
    with pytest.raises(ValueError, match="--episodes"):
        ex.heldout_seeds(0)


def _fake_variants():
    return (
        ex.Variant("same", "Fig. A", FAKE_ID, {"p_empty": 0.1}, ("*",),
                   (("unchanged", {"p_empty": 0.1}),), "s"),
        ex.Variant("pinch", "Fig. B", FAKE_ID, {}, ("pinch*",), (("w", {"wall": True}),), "p",
                   requires=("pinch*",)),
    )  # fmt: skip


def test_plan_cells_orders_needs_first_and_skips_variants_without_their_slots():
    config = ex.Config(tasks=(FAKE_ID,), n_episodes=3, train_seeds=(0, 1),
                       variants=_fake_variants())  # fmt: skip
    cells, notes = ex.plan_cells(config)
    names = [c.name for c in cells]
    assert names[:3] == ["table/FakeReach/random", "table/FakeReach/greedy",
                         "table/FakeReach/search"]  # fmt: skip
    for c in cells:
        assert all(names.index(n) < names.index(c.name) for n in c.needs)
        if c.kind == "rollout":
            assert c.seeds == SEEDS
    assert [c.name for c in cells if c.kind == "train"] == ["train/FakeReach/s0",
                                                           "train/FakeReach/s1"]  # fmt: skip
    assert "robust/same/nominal" in names and not any("pinch" in n for n in names)
    assert notes == [f"pinch (Fig. B) skipped: `{FAKE_ID}` has no slot matching pinch* "
                     "at this commit"]  # fmt: skip
    chosen = ex.cells_matching(cells, ["*maskable_ppo_s1"])
    assert [c.name for c in chosen] == ["train/FakeReach/s1", "table/FakeReach/maskable_ppo_s1"]
    with pytest.raises(ValueError, match="matches no cell"):
        ex.cells_matching(cells, ["nope*"])


def test_the_variants_are_well_formed():
    names = [v.name for v in ex.VARIANTS]
    assert len(set(names)) == len(names) and len({v.slug for v in ex.VARIANTS}) == len(names)
    for v in ex.VARIANTS:
        assert v.env_id in ex.TASKS and v.worlds
        for _, kwargs in v.worlds:
            assert kwargs != v.nominal
    grasp = [v for v in ex.VARIANTS if v.figure == "Fig. 18"]
    assert {v.plan_slots for v in grasp} == {("grasp*",), ("top*",)}
    from fnmatch import fnmatch

    from amp_gym.envs.push_box import PushBoxTask

    groups = [g.name for g in PushBoxTask.placements]
    for v in grasp:  # every plan pattern names a real PushBox slot group
        assert all(any(fnmatch(g, pat) for g in groups) for pat in v.plan_slots), v.plan_slots
    rhomboid = [v for v in ex.VARIANTS if "rhomboid" in v.name]
    sides = {(v.nominal["goal_side"], v.plan_slots) for v in rhomboid}
    assert sides == {(1, None), (-1, None), (1, ("top_edge*",)), (-1, ("top_edge*",))}


def test_steps_to_level_is_the_first_evaluation_at_the_level():
    curve = {"timesteps": [10, 20, 30], "success": [0.5, 0.8, 0.9], "wall_s": [1.0, 2.0, 3.0]}
    assert harness.steps_to_level(curve, 0.8) == {"level": 0.8, "env_steps": 20, "wall_s": 2.0}
    assert harness.steps_to_level(curve, 0.95)["env_steps"] is None


def test_estimates_scale_a_records_wall_time(tmp_path, repo):
    cell = _cell(seeds=SEEDS[:1])
    assert harness.estimate_s(cell, tmp_path) > 0  # a guess without a record
    rec = harness.run_cells([cell], tmp_path, progress=False, repo=repo)[cell.name]
    big = _cell(seeds=range(100_000, 100_010))
    assert harness.estimate_s(big, tmp_path) == pytest.approx(10 * rec["wall_s"])


# ----------------------------------------------------------------------------- rendering


def _train_record(cell, reached):
    success = [0.2, 0.85, 0.9] if reached else [0.1, 0.2, 0.3]
    curve = {"timesteps": [100, 200, 300], "success": success, "wall_s": [60.0, 120.0, 180.0]}
    summary = {"timesteps": 300, "train_time_s": 180.0, "env_steps_per_s": 1.7}
    return {"cell": cell.spec(), "provenance": {"commit": "c" * 40}, "wall_s": 180.0,
            "result": {"summary": summary, "eval_curve": curve,
                       "to_level": harness.steps_to_level(curve, ex.SUCCESS_LEVEL)}}  # fmt: skip


def test_the_report_renders_from_records_alone(tmp_path, repo):
    config = ex.Config(tasks=(FAKE_ID,), agents=("random", "greedy", "maskable_ppo"),
                       n_episodes=3, train_seeds=(0, 1), variants=_fake_variants()[:1])  # fmt: skip
    cells, notes = ex.plan_cells(config, slot_names=lambda env_id: ())
    rollouts = [c for c in cells if c.kind == "rollout" and c.agent != "maskable_ppo"]
    records = harness.run_cells(rollouts, tmp_path, progress=False, repo=repo)
    for c in cells:
        if c.kind == "train":
            records[c.name] = _train_record(c, reached=c.train_seed == 0)
        elif c.agent == "maskable_ppo":  # the greedy cell's episodes, as if PPO had run
            records[c.name] = {**records["table/FakeReach/greedy"], "cell": c.spec()}
    out = tmp_path / "docs" / "results.md"
    text = report.render_report(cells, records, "python scripts/make_results.py --x",
                                provenance(repo), tmp_path / "docs" / "results", out, notes,
                                _fake_variants())  # fmt: skip
    assert f"at commit `{_head(repo)[:12]}`" in text
    assert "3 held-out seeds (100000–100002)" in text
    greedy = records["table/FakeReach/greedy"]["result"]
    k = greedy["n_successes"]
    lo, hi = wilson_interval(k, 3)
    row = next(line for line in text.splitlines() if line.startswith("| `FakeReach` | 0/"))
    assert f"| {k}/3 ({lo:.0%}–{hi:.0%}), 3 ICs |" in row
    assert f"seeds {k / 3:.0%}–{k / 3:.0%}); {2 * k}/6" in row  # PPO: mean, range, pooled
    for agent, sentence in ex.AGENT_USES.items():
        assert f"- **{agent}**: {sentence}" in text
    assert "| `FakeReach` | 0 | 300 | 3.0 min | 1.7 | 90% | 200 | 2.0 min |" in text
    assert "| `FakeReach` | 1 | 300 | 3.0 min | 1.7 | 30% | not reached in 300 steps | – |" in text
    assert [report.duration(s) for s in (42, 186, 4320)] == ["42 s", "3.1 min", "1.2 h"]
    assert (tmp_path / "docs" / "results" / "learning_curves.png").stat().st_size > 0
    assert "| same (Fig. A) | unchanged `p_empty:0.1` | fixed plan | " in text
    assert (tmp_path / "docs" / "results" / "robustness.png").stat().st_size > 0
    assert "search on `PushBox`" not in text  # targets of tasks not in the table


def test_robustness_summary_counts_the_plans_successes_among_planned_seeds(tmp_path, repo):
    cells, _ = ex.plan_cells(ex.Config(tasks=(FAKE_ID,), n_episodes=3, table=False,
                                       variants=_fake_variants()[:1]))  # fmt: skip
    records = harness.run_cells(cells, tmp_path, progress=False, repo=repo)
    [v] = report.robustness_summary(cells, records, _fake_variants())
    nominal, fixed = v["rows"][0], v["rows"][1]
    assert (nominal["world"], fixed["agent"]) == ("nominal", "fixed plan")
    assert fixed["of_planned"] == [nominal["n_successes"], nominal["n_successes"]]
    assert nominal["n_initial_conditions"] == 3


def _row(world, agent, k, n=20):
    return {"world": world, "agent": agent, "n_successes": k, "n_episodes": n,
            "success_ci95": list(wilson_interval(k, n))}  # fmt: skip


@pytest.mark.parametrize(
    ("fixed", "best", "word"),
    [(0, 20, "**reproduced**"), (0, 2, "no agent recovers"), (19, 20, "the fixed plan does not fail")],
)
def test_verdicts_compare_the_intervals(fixed, best, word):
    v = {"rows": [_row("nominal", "search", 20), _row("w", "fixed plan", fixed),
                  _row("w", "greedy", 0), _row("w", "search", best)]}  # fmt: skip
    [(world, text)] = report.verdicts(v)
    assert world == "w" and word in text
    assert f"fixed plan {fixed}/20 (nominal 20/20)" in text


def test_verdicts_where_the_plan_should_still_work_and_where_amp_refuses_it():
    rows = [_row("nominal", "search", 20), _row("w", "fixed plan", 20), _row("w", "search", 20)]
    [(_, text)] = report.verdicts({"rows": rows, "plan_should_fail": False})
    assert "**as in the paper**" in text
    rows[1] = {**_row("w", "fixed plan", 0), "slots": {}}
    [(_, text)] = report.verdicts({"rows": rows})
    assert "**reproduced**" in text and "the plan never executes" in text


# ----------------------------------------------------------------------------- replay agent


def test_replay_agent_replays_the_plan_of_each_seed_open_loop():
    agent = ReplayAgent({0: [3, 1], 1: [2]})
    agent.reset(0)
    assert [agent.act(None, {}) for _ in range(2)] == [3, 1]
    agent.reset(1)
    assert agent.act(None, {"action_mask": np.array([True, True, False, True])}) == 2  # masked
    agent.reset(0)
    assert agent.act(None, {}) == 3


def test_replay_agent_idles_with_a_no_op_after_the_plan(fake):
    agent = ReplayAgent({0: [3], 5: []})
    agent.reset(0)
    agent.act(None, {})
    assert agent.act(None, {"action_mask": np.array([True, True, False, True])}) == 2
    assert agent.act(None, {"action_mask": np.ones(4, dtype=bool)}) == 4  # out of range
    assert agent.act(None, {}) == -1
    idle = ReplayAgent({0: []})
    obs, info = fake.reset(seed=0)
    idle.reset(0)
    before = fake.unwrapped.goal_distance()
    for _ in range(5):
        obs, _, _, _, info = fake.step(idle.act(obs, info))
        assert info["invalid_action"]
    assert fake.unwrapped.goal_distance() == before


def test_search_then_replay_in_the_same_world_repeats_every_episode():
    env = make_env(FAKE_ID, {})
    planned = run_rollouts(env, SearchAgent(env, max_nodes=8), n_episodes=3, seed=0)
    env.close()
    plans = {e.seed: e.actions for e in planned.episodes}
    replayed = run_rollouts(FAKE_ID, ReplayAgent(plans), n_episodes=3, seed=0)
    for a, b in zip(planned.episodes, replayed.episodes, strict=True):
        assert b.actions[: len(a.actions)] == a.actions and a.success == b.success


# ----------------------------------------------------------------------------- command line


def test_plan_lists_cells_their_records_and_the_cost(tmp_path, capsys):
    mr = load_script()
    code = mr.main(["--plan", "--tasks", FAKE_ID, "--agents", "greedy", "maskable_ppo",
                    "--episodes", "3", "--train-seeds", "0", "--runs", str(tmp_path)])  # fmt: skip
    assert code == 0
    out = capsys.readouterr().out
    assert "table/FakeReach/greedy" in out and "train/FakeReach/s0" in out
    assert f"{ex.PPO['timesteps']} steps" in out and "3 ep" in out
    assert "3 cells, 3 without a valid record: about" in out


def test_render_only_refuses_missing_records_in_one_line(tmp_path, capsys):
    mr = load_script()
    code = mr.main(["--render-only", "--tasks", FAKE_ID, "--agents", "greedy", "--episodes",
                    "2", "--runs", str(tmp_path), "--out", str(tmp_path / "r.md")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("make_results: error: --render-only: 1 of 1 cells lack a valid record")


def test_valid_records_returns_the_valid_ones_and_why_the_others_are_missing(tmp_path, repo):
    done, todo = _cell(seeds=SEEDS[:1]), _cell("table/FakeReach/random", "random", SEEDS[:1])
    ran = harness.run_cells([done], tmp_path, progress=False, repo=repo)
    records, missing = harness.valid_records([done, todo], tmp_path, provenance(repo), repo)
    assert list(records) == [done.name] and missing == [f"{tmp_path}/{todo.name}.json: no record"]
    assert records[done.name]["result"] == ran[done.name]["result"]
    assert records[done.name]["reuse"].startswith("same commit")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--episodes", "0"], "--episodes: expected a positive integer, got 0"),
        (["--variants", "heavy bx"], "--variants: unknown ['heavy bx']"),
        (["--only-cells", "zzz*"], "--only-cells: 'zzz*' matches no cell"),
    ],
)
def test_bad_options_exit_2_with_one_line(tmp_path, capsys, argv, message):
    mr = load_script()
    code = mr.main([*argv, "--plan", "--tasks", FAKE_ID, "--runs", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and message in err


@pytest.mark.slow
@pytest.mark.rl
def test_make_results_end_to_end_with_training_then_render_only(tmp_path, monkeypatch):
    """The script: a tiny table with MaskablePPO; --render-only writes it again from records."""
    import amp_gym.provenance

    clean = {"commit": "a" * 40, "dirty": False, "dirty_paths": []}
    monkeypatch.setattr(amp_gym.provenance, "git_state", lambda *a, **k: dict(clean))
    monkeypatch.setattr(harness, "git_state", lambda *a, **k: dict(clean))
    mr = load_script()
    monkeypatch.setattr(mr, "_log", lambda msg: None)
    out = tmp_path / "docs" / "results.md"
    argv = ["--tasks", FAKE_ID, "--agents", "greedy", "maskable_ppo", "--episodes", "2",
            "--train-seeds", "0", "--timesteps", "256", "--n-envs", "1", "--eval-freq", "128",
            "--eval-episodes", "2", "--no-variants", "--runs", str(tmp_path / "runs"),
            "--out", str(out), "--no-progress"]  # fmt: skip
    assert mr.main(argv) == 0
    first = out.read_text()
    assert "| `FakeReach` | 0 | 256 |" in first
    assert (tmp_path / "runs" / "models" / "FakeReach_s0" / "model.zip").is_file()
    assert (tmp_path / "runs" / "models" / "FakeReach_s0.zip").is_file()  # the evaluated one
    assert (tmp_path / "docs" / "results" / "learning_curves.png").is_file()

    def no_run(*args, **kwargs):
        raise AssertionError("--render-only ran a cell")

    monkeypatch.setattr(harness, "run_cell", no_run)
    out.unlink()
    assert mr.main([*argv, "--render-only"]) == 0
    table = [line for line in first.splitlines() if line.startswith("| `FakeReach`")]
    assert table == [line for line in out.read_text().splitlines()
                     if line.startswith("| `FakeReach`")]  # fmt: skip
