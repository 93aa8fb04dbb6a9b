"""amp_gym.parallel without a running Ray: splitting work, and the one-line errors."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

import train
from amp_gym import cli
from amp_gym.parallel import RAY_INSTALL, split_evenly
from tests.agents.conftest import FAKE_ID, REPO_ROOT


@pytest.mark.parametrize("n_items", [0, 1, 5, 7, 12])
@pytest.mark.parametrize("n_parts", [1, 2, 3, 8])
def test_split_evenly_keeps_order_and_balances(n_items, n_parts):
    items = list(range(100, 100 + n_items))
    parts = split_evenly(items, n_parts)
    assert [x for p in parts for x in p] == items
    assert len(parts) == min(n_parts, n_items)
    assert all(parts)
    sizes = [len(p) for p in parts]
    assert not sizes or max(sizes) - min(sizes) <= 1


def test_split_evenly_rejects_no_parts():
    with pytest.raises(ValueError, match="n_parts"):
        split_evenly([1, 2], 0)


def _without_ray(monkeypatch):
    for name in [m for m in sys.modules if m == "ray" or m.startswith("ray.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err


def test_rllib_backend_without_ray_names_the_extra_in_one_line(monkeypatch, capsys, tmp_path):
    _without_ray(monkeypatch)
    argv = ["--backend", "rllib", "--env", FAKE_ID, "-n", "8", "-f", str(tmp_path / "run")]
    assert train.main(argv) == 2
    err = _one_line(capsys)
    assert "--backend rllib needs Ray" in err and RAY_INSTALL in err
    assert 'pip install "amp_gym[ray]"' in err


@pytest.mark.parametrize("command", ["rollout", "bench"])
def test_workers_without_ray_names_the_extra_in_one_line(monkeypatch, capsys, command):
    _without_ray(monkeypatch)
    if command == "rollout":
        argv = ["rollout", "--env", FAKE_ID, "--agent", "random", "--episodes", "2"]
    else:
        argv = ["bench", "--scenes", "sphere_on_table", "--no-plots", "--out", "unused"]
    extra = ["--quiet"] if command == "rollout" else []
    assert cli.main([*argv, *extra, "--workers", "2"]) == 2
    err = _one_line(capsys)
    assert "--workers needs Ray" in err and 'pip install "amp_gym[ray]"' in err


@pytest.mark.ray
@pytest.mark.parametrize("address", ["127.0.0.1:1", "ray://127.0.0.1:1"])
def test_bad_address_says_it_could_not_connect_in_one_line(address):
    pytest.importorskip("ray")
    argv = [sys.executable, "-m", "amp_gym", "rollout", "--env", FAKE_ID, "--agent", "random"]
    argv += ["--episodes", "2", "--quiet", "--workers", "1", "--address", address]
    t0 = time.perf_counter()
    proc = subprocess.run(argv, cwd=REPO_ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert f"could not connect to Ray at {address!r}" in proc.stderr
    assert proc.stdout == ""
    assert time.perf_counter() - t0 < 60  # a short probe, not Ray's minute of retries
