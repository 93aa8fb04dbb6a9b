"""Ray in CI: a local Ray on 2 CPUs, RLlib masked PPO, and parallel rollouts.

One local Ray, started the project's way (:func:`amp_gym.parallel.ray_session`), serves the
whole module: the checks that it listens on localhost only and runs no dashboard, two
RLlib PPO iterations on PushBox-v1 that send no masked action, and ``rollout --workers 2``
reporting what the serial rollout reports.
"""

from __future__ import annotations

import ipaddress
import json
import os
import socket
from pathlib import Path

import pytest

from agents import rllib
from amp_gym import cli
from amp_gym.parallel import ray_session

ray = pytest.importorskip("ray")
pytestmark = [pytest.mark.ray, pytest.mark.sim]

ENV_ID = "amp_gym/PushBox-v1"
_TIMING_KEYS = {
    "agent_s", "env_s", "time_per_step_ms", "agent_ms_per_step", "env_ms_per_step", "wall_s",
    "created_utc",  # provenance: when the report was made
}
_DASHBOARD_PORT = 8265


@pytest.fixture(scope="module")
def local_ray():
    if ray.is_initialized():
        ray.shutdown()
    env = os.environ.pop("RAY_ADDRESS", None)  # the project's local Ray, not a cluster
    try:
        with ray_session("tests", num_cpus=2) as r:
            yield r
    finally:
        if env is not None:
            os.environ["RAY_ADDRESS"] = env


def _descendants(root: int) -> set[int]:
    parent = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            parent[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, todo = set(), [root]
    while todo:
        p = todo.pop()
        children = [c for c, pp in parent.items() if pp == p and c not in out]
        out.update(children)
        todo.extend(children)
    return out


def _listening_sockets() -> dict[int, tuple[str, int]]:
    """Socket inode → (address, port) of every listening TCP socket (/proc/net/tcp{,6})."""
    out = {}
    for name, family in (("tcp", socket.AF_INET), ("tcp6", socket.AF_INET6)):
        path = Path("/proc/net") / name
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A":  # TCP_LISTEN
                continue
            hex_addr, hex_port = fields[1].split(":")
            raw = bytes.fromhex(hex_addr)
            raw = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))  # per-word LE
            out[int(fields[9])] = (socket.inet_ntop(family, raw), int(hex_port, 16))
    return out


def _is_loopback(address: str) -> bool:
    ip = ipaddress.ip_address(address)
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")
def test_local_ray_listens_on_localhost_only_and_runs_no_dashboard(local_ray):
    ray.get(ray.remote(lambda: 0).remote())  # a worker process is up, with its own server
    listening = _listening_sockets()
    found: dict[str, list[tuple[str, int]]] = {}
    for pid in _descendants(os.getpid()):
        try:
            name = Path(f"/proc/{pid}/comm").read_text().strip()
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        if "dashboard/dashboard.py" in cmdline:  # Ray's usage-stats head: no web server
            assert "--minimal" in cmdline and "--disable-frontend" in cmdline, cmdline
            name = "dashboard"
        for fd in fds:
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:[") and int(link[8:-1]) in listening:
                found.setdefault(name, []).append(listening[int(link[8:-1])])
    assert "gcs_server" in found and "raylet" in found, found  # the servers were seen
    everything = [a for addrs in found.values() for a in addrs]
    assert all(_is_loopback(addr) for addr, _ in everything), found
    assert _DASHBOARD_PORT not in {port for _, port in everything}
    assert "dashboard" not in found, found
    assert ray._private.worker.global_worker.node.address_info.get("webui_url") in (None, "")


def test_rllib_masked_ppo_two_iterations_sends_no_masked_action(local_ray, tmp_path):
    import train

    batch, run = 32, tmp_path / "run"
    argv = ["--backend", "rllib", "--env", ENV_ID, "--seed", "0", "-n", str(2 * batch)]
    argv += ["--eval-freq", "0", "--final-episodes", "1", "--workers", "1", "-f", str(run)]
    argv += ["-params", f"train_batch_size_per_learner:{batch}", "minibatch_size:16"]
    argv += ["num_epochs:1", "--env-kwargs", "fingertip_friction:0.3"]  # slick: fewer slots filled
    assert train.main(argv) == 0
    summary = json.loads((run / "config.json").read_text())["summary"]
    assert summary["iterations"] == 2
    assert summary["timesteps"] >= 2 * batch
    # The env runner's DictActionMask saw every sampled step; with slick fingertips PushBox
    # masks several of its 31 slots (the release action too while nothing is held), so a
    # policy that ignored the mask would have sent masked actions within a few steps.
    assert summary["n_actions_received"] >= 2 * batch
    assert summary["n_masked_actions"] == 0
    for name in ("progress.csv", "learning_curve.png", "eval.md", "eval.json", "config.json"):
        assert (run / name).is_file(), name
    assert (run / "checkpoint" / "rllib_checkpoint.json").is_file()
    assert summary["files"] == [n for n in rllib.OUTPUT_FILES if (run / n).exists()]
    assert len((run / "progress.csv").read_text().splitlines()) == 1 + 2
    report = json.loads((run / "eval.json").read_text())["report"]
    assert report["n_invalid_actions"] == 0  # the masked evaluation agent


def _strip_timing(value):
    if isinstance(value, dict):
        return {k: _strip_timing(v) for k, v in value.items() if k not in _TIMING_KEYS}
    if isinstance(value, list):
        return [_strip_timing(v) for v in value]
    return value


def test_rollout_workers_2_reports_what_the_serial_rollout_reports(local_ray, tmp_path):
    base = ["rollout", "--env", ENV_ID, "--agent", "random", "--episodes", "3", "--seed", "4"]
    base += ["--env-kwargs", "max_episode_steps:5", "--quiet", "--json"]
    assert cli.main([*base, str(tmp_path / "serial.json")]) == 0
    assert cli.main([*base, str(tmp_path / "ray.json"), "--workers", "2"]) == 0
    serial = json.loads((tmp_path / "serial.json").read_text())
    parallel = json.loads((tmp_path / "ray.json").read_text())
    assert [e["seed"] for e in parallel["episodes"]] == [4, 5, 6]
    assert _strip_timing(parallel) == _strip_timing(serial)  # equal but for wall times
    assert len({tuple(e["actions"]) for e in serial["episodes"]}) > 1  # not one episode thrice


def test_bench_workers_2_gives_the_serial_rows_but_for_timings(local_ray, tmp_path):
    base = ["bench", "--scenes", "sphere_on_table", "parallelogram_wall_2d", "--repeats", "1"]
    base += ["--no-amp", "--no-plots"]
    assert cli.main([*base, "--out", str(tmp_path / "serial")]) == 0
    assert cli.main([*base, "--out", str(tmp_path / "ray"), "--workers", "2"]) == 0

    def rows(folder: str) -> list[dict]:
        data = json.loads((tmp_path / folder / "bench.json").read_text())
        return [{k: v for k, v in r.items() if not k.endswith("_ms")} for r in data["rows"]]

    assert [r["scene"] for r in rows("ray")] == ["sphere_on_table", "parallelogram_wall_2d"]
    assert rows("ray") == rows("serial")
