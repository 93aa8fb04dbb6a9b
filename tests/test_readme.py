"""Every command in the README, run as a new user would, does what the README says.

:func:`readme_commands` collects the commands the README shows (the lines of its ``bash``
blocks and the inline code spans that start with ``python``, ``amp-gym`` or ``pip``);
:data:`CHECKS` says how each is checked: run as written where that is cheap, with a tiny
budget where it trains, or through ``--help`` (and the README's flags checked against
it) where it is a synopsis or takes minutes. A command added to the README without a
check here fails :func:`test_every_readme_command_is_checked`. The Python blocks run as
they are, and a ``print(...)  # EXPECTED`` comment must be what they print.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text()
_BLOCK = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
_STARTS = ("python ", "amp-gym", "pip ")


def readme_commands() -> list[str]:
    """The README's commands, comments stripped, in order of appearance."""
    out = []
    for lang, body in _BLOCK.findall(README):
        if lang == "bash":
            out += [line.split("  #")[0].strip() for line in body.splitlines() if line.strip()]
    prose = _BLOCK.sub("", README)
    out += [span for span in re.findall(r"`([^`\n]+)`", prose) if span.startswith(_STARTS)]
    return list(dict.fromkeys(out))


def python_blocks() -> list[str]:
    return [body for lang, body in _BLOCK.findall(README) if lang == "python"]


def run(command: str | list[str], cwd: Path = REPO, timeout: float = 900):
    """Run a README command line (``amp-gym`` is ``python -m amp_gym``)."""
    argv = command.split() if isinstance(command, str) else list(command)
    if argv[0] == "amp-gym":
        argv = [sys.executable, "-m", "amp_gym", *argv[1:]]
    elif argv[0] == "python":
        argv = [sys.executable, *argv[1:]]
    return subprocess.run(argv, capture_output=True, text=True, cwd=cwd, timeout=timeout)


def ok(command: str | list[str], **kwargs) -> subprocess.CompletedProcess:
    proc = run(command, **kwargs)
    assert proc.returncode == 0, f"{command}: exit {proc.returncode}\n{proc.stderr[-3000:]}"
    return proc


def flags_in_help(line: str) -> None:
    """Every ``--flag`` and every ``a|b`` choice of a synopsis line is in its ``--help``."""
    words = line.split()
    sub = words[1] if len(words) > 1 and not words[1].startswith("-") else None
    text = ok(["amp-gym", *([sub] if sub else []), "--help"]).stdout
    for flag in re.findall(r"--[a-z][a-z-]*", line):
        assert re.search(rf"{flag}\b", text), f"{flag} of {line!r} is not in its --help"
    for choices in re.findall(r"(\w+(?:\|[\w.]+)+)", line):
        for choice in choices.split("|"):
            assert choice in text or choice == "PATH.zip", f"{choice} of {line!r}"


def expected_json(line: str) -> dict:
    """The ``"key": number`` pairs of a README line's ``# {...}`` comment."""
    comment = line.partition("  #")[2]
    return {k: json.loads(v) for k, v in re.findall(r'"(\w+)": (-?[\d.]+)', comment)}


def _readme_line(start: str) -> str:
    (line,) = [ln for ln in README.splitlines() if ln.startswith(start)]
    return line


def _extras() -> str:
    return (REPO / "pyproject.toml").read_text()


# --------------------------------------------------------------------------- the checks


def check_install_and_train(tmp_path):
    import train

    assert re.search(r"^rl = \[", _extras(), re.M) and "sb3-contrib" in _extras()
    # `python train.py` as written trains 20,480 env steps (20,000 in whole rollouts) ...
    ppo = train.HYPERPARAMS["maskable_ppo"]
    rollout = ppo["n_steps"] * train.DEFAULT_N_ENVS
    assert "20,480 env steps" in README
    assert -(-train.DEFAULT_TIMESTEPS // rollout) * rollout == 20_480
    # ... into runs/maskable_ppo_PushBox-v1_s0/ (the README's folder) ...
    args = train.build_parser().parse_args([])
    assert "`runs/maskable_ppo_PushBox-v1_s0/`" in README
    assert Path("runs") / f"{args.algo}_{args.env.split('/')[-1]}_s{args.seed}" == Path(
        "runs/maskable_ppo_PushBox-v1_s0"
    )
    # ... and writes the files the README lists: run it with a tiny budget.
    out = tmp_path / "run"
    tiny = "--timesteps 16 --n-envs 1 --eval-freq 16 --eval-episodes 1 --final-episodes 1"
    proc = ok(f"python train.py {tiny} -params n_steps:16 batch_size:8 n_epochs:1 -f {out}")
    summary = json.loads(proc.stdout)
    listed = proc.stderr.strip().splitlines()[-len(summary["files"]) :]
    assert [ln.split()[0] for ln in listed] == summary["files"]
    paragraph = README[README.index("`train.py` writes into") :].split("\n\n")[0]
    names = re.findall(r"`([\w./*]+\.(?:zip|npz|csv|png|md|json|gif))`", paragraph)
    assert len(names) == 9
    for name in names:
        assert list(out.glob(name)), f"README says train.py writes {name}"
    # `amp-gym rollout --agent PATH` takes the model it wrote (train.py's final evaluation
    # is that rollout: eval.json is its report).
    assert json.loads((out / "eval.json").read_text())["report"]["n_episodes"] == 1


def check_install_and_test(tmp_path):
    ci = (REPO / ".ci" / "run").read_text()
    assert 'python -m pip install -q -e ".[dev]"' in ci
    assert "\nrun fast python -m pytest -q &\n" in ci
    assert re.search(r"^dev = \[", _extras(), re.M)


def check_base_install(tmp_path):
    """``pip install -e .`` (no extras) has the math and the envs, not torch."""
    base = _extras().split("dependencies = [", 1)[1].split("]", 1)[0]
    assert all(dep in base for dep in ("numpy", "scipy", "highspy", "gymnasium", "pybullet"))
    assert "torch" not in base and "stable-baselines3" not in base
    assert '"torch>=2.3,<=2.13.0"' in _extras() and "`[rl]` pins `torch<=2.13.0`" in README


def check_slow(tmp_path):
    ci = (REPO / ".ci" / "run").read_text()
    assert "\nrun slow python -m pytest -q -m slow &\n" in ci
    assert "addopts = \"-m 'not slow'\"" in _extras()
    assert re.search(r"`python -m pytest -m slow` \(about \d+ minutes", README.replace("\n", " "))


def check_help(command: str) -> Callable:
    def check(tmp_path):
        assert ok(f"{command} --help").stdout.startswith("usage:")

    return check


def check_synopsis(line: str) -> Callable:
    return lambda tmp_path: flags_in_help(line)


def check_json_example(line: str) -> Callable:
    def check(tmp_path):
        out = json.loads(ok(line.split("  #")[0]).stdout)
        expected = expected_json(line)
        assert expected and {k: out[k] for k in expected} == expected

    return check


def check_rollout_example(tmp_path):
    out = json.loads(
        ok("amp-gym rollout --env amp_gym/PushBox-v1 --agent greedy --episodes 2").stdout
    )
    assert out["n_episodes"] == 2 and out["env_id"] == "amp_gym/PushBox-v1"


def check_scenes(tmp_path):
    ok(["python", "-m", "amp_gym.bench.scenes", str(tmp_path)])
    written = sorted(p.name for p in tmp_path.glob("*.json"))
    assert len(written) == 32 and "32 benchmark" in README
    assert written == sorted(p.name for p in (REPO / "assets" / "scenes").glob("*.json"))
    assert (tmp_path / "README.md").is_file()


def check_bench_env(tmp_path):
    table = ok("amp-gym bench-env --steps 2").stdout  # tiny budget
    assert "steps/s wall" in table and "planning errors" in table


def check_flags(line: str, n_program_words: int) -> Callable:
    """A command too long to run here: its program's ``--help`` lists each of its flags."""

    def check(tmp_path):
        words = line.split()
        text = ok([*words[:n_program_words], "--help"]).stdout
        for flag in re.findall(r"(?<!\S)(--?[a-z][a-z-]*)", " ".join(words[n_program_words:])):
            assert re.search(rf"(?<![\w-]){re.escape(flag)}\b", text), f"{flag} of {line!r}"

    return check


def check_ray_extra(tmp_path):
    assert re.search(r'^ray = \[\n    "amp-gym\[rl\]",\n    "ray\[rllib\]>=2\.54', _extras(), re.M)
    assert "amp-gym[rl,ray]" in _extras()  # [dev] has it, so CI runs the Ray tests


def check_module_help(tmp_path):
    assert ok("amp-gym --help").stdout == ok("python -m amp_gym --help").stdout


CHECKS: dict[str, Callable] = {
    "python scripts/render_gifs.py": check_help("python scripts/render_gifs.py"),
    'python -m pip install -e ".[rl]" && python train.py': check_install_and_train,
    "amp-gym rollout --agent PATH": check_synopsis("amp-gym rollout --agent PATH"),
    "python train.py --help": check_help("python train.py"),
    'python -m pip install -e ".[dev]" && python -m pytest -q': check_install_and_test,
    "python -m pytest -m slow": check_slow,
    "pip install -e .": check_base_install,
    "python -m amp_gym …": check_module_help,
    **{
        line: check_synopsis(line)
        for line in readme_commands()
        if line.startswith("amp-gym") and ("[" in line or "|" in line)
    },
    "python -m amp_gym.bench.scenes": check_scenes,
    "amp-gym modes assets/scenes/box_on_table.json": check_json_example(
        _readme_line("amp-gym modes assets/")
    ),
    "amp-gym primitives assets/scenes/box_on_table.json": check_json_example(
        _readme_line("amp-gym primitives assets/")
    ),
    "amp-gym rollout --env amp_gym/PushBox-v1 --agent greedy --episodes 2": check_rollout_example,
    "amp-gym bench-env": check_bench_env,
    "amp-gym bench": check_help("amp-gym bench"),  # its tables take minutes: docs/benchmarks.md
    'pip install -e ".[ray]"': check_ray_extra,
    **{
        line: check_flags(line, n)
        for line, n in (
            ("python -m amp_gym rollout --env amp_gym/PushBox-v1 --agent greedy --episodes 20 "
             "--workers 2", 4),
            ("python train.py --backend rllib --workers 2 -n 20000 -f runs/rllib", 2),
            ("python -m amp_gym bench --workers 2", 4),
            ("python scripts/make_results.py --workers 2", 2),
            ("python scripts/bench_ray.py", 2),
            ("python scripts/compare_checkouts.py --baseline OLD --tasks PushBox --seeds 0,1 "
             "--steps 15 --rounds 2 --cpu", 2),
            ("python scripts/compare_checkouts.py --baseline OLD --tasks PushBox --seeds 0,1 "
             "--steps 15 --rounds 2 --cpu --no-cache", 2),
        )
    },  # fmt: skip
}


def test_every_readme_command_is_checked():
    assert set(readme_commands()) == set(CHECKS)


def test_synopsis_lines_are_every_subcommand():
    from tests.test_cli import _subcommands

    synopsis = {ln.split()[1] for ln in CHECKS if ln.startswith("amp-gym") and "[" in ln}
    assert synopsis | {"rollout"} == set(_subcommands())


@pytest.mark.parametrize("command", list(CHECKS), ids=lambda c: c[:60])
def test_readme_command(command, tmp_path):
    CHECKS[command](tmp_path)


@pytest.mark.parametrize("index", range(len(python_blocks())))
def test_readme_python_block_runs_and_prints_what_it_says(index):
    block = python_blocks()[index]
    out = ok([sys.executable, "-c", block]).stdout.splitlines()
    for line in block.splitlines():
        if line.startswith("print(") and "  # " in line:
            assert line.partition("  # ")[2].strip() in out, line


def test_layout_names_every_top_level_folder_and_amp_gym_subpackage_once():
    section = README[README.index("## Layout\n") :]
    block = _BLOCK.search(section)
    assert block is not None, "the Layout section has no code block"
    named = [line.split()[0].rstrip("/") for line in block.group(2).splitlines() if line.strip()]
    tracked = subprocess.run(["git", "-C", str(REPO), "ls-files"], capture_output=True,
                             text=True, check=True).stdout.split()  # fmt: skip
    folders = {path.split("/")[0] for path in tracked if "/" in path}
    packages = {f"amp_gym/{p.parent.name}" for p in (REPO / "amp_gym").glob("*/__init__.py")}
    assert folders and packages
    missing = sorted((folders | packages) - set(named))
    assert not missing, f"README's Layout does not name {missing}"
    assert len(named) == len(set(named)), f"README's Layout names one twice: {named}"
