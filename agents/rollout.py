"""Evaluation rollouts of any agent: the library behind ``amp-gym rollout``.

:func:`run_rollouts` runs an agent (by name, model path, or an :class:`agents.Agent`) for
``n_episodes`` seeded episodes and returns a :class:`RolloutReport`: success rate with a 95%
Wilson interval, mean return and steps, time per step (agent and env separately), and the
primitives executed, counted by contact mode (``"cs|ss"``) and by slot; as JSON
(:meth:`RolloutReport.to_dict`) and as a markdown table (:meth:`RolloutReport.to_markdown`).
"""

from __future__ import annotations

import ast
import functools
import json
import math
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, Field, asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from amp_gym.errors import InvalidOption

if TYPE_CHECKING:
    import gymnasium as gym
    import numpy as np

    from agents.base import Agent

__all__ = [
    "EpisodeResult",
    "RolloutReport",
    "initial_condition",
    "fingerprint",
    "run_rollouts",
    "run_episode",
    "run_seeds",
    "make_env",
    "parse_env_kwargs",
    "wilson_interval",
    "format_table",
    "write_evaluation",
    "take_frames",
    "replay_frames",
]

_Z95 = 1.959963984540054  # two-sided 95% normal quantile
_NOOP = "(no-op)"  # primitive key of a step that executed nothing
#: Decimals kept of every number of an initial condition before it is fingerprinted:
#: 0.1 mm, 1e-4 rad, 0.1 g, 1e-4 of a friction coefficient. Two resets closer than this in
#: every drawn quantity count as the same problem.
IC_DECIMALS = 4


@dataclass(frozen=True)
class EpisodeResult:
    """One episode of a rollout.

    Attributes:
        seed: The ``env.reset`` seed.
        success: ``info["is_success"]`` at the last step.
        episode_return: Sum of rewards.
        n_steps: Steps taken.
        agent_s: Wall time spent in ``agent.act``, s.
        env_s: Wall time spent in ``env.step``, s.
        n_invalid: Steps with ``info["invalid_action"]``.
        final_goal_distance: ``info["goal_distance"]`` at the end (m), NaN if absent.
        primitives: Executed contact modes ``"cs|ss"`` → count (``"(no-op)"`` for none).
        slots: Slot names → count.
        actions: The slots taken, in order (replaying them from the same seed repeats
            the episode: the env is deterministic); empty for ``Box`` actions.
        initial_condition: :func:`fingerprint` of :func:`initial_condition` after the
            reset: equal for two episodes exactly when they start from the same problem.
    """

    seed: int
    success: bool
    episode_return: float
    n_steps: int
    agent_s: float
    env_s: float
    n_invalid: int
    final_goal_distance: float
    primitives: dict[str, int] = field(default_factory=dict)
    slots: dict[str, int] = field(default_factory=dict)
    actions: tuple[int, ...] = ()
    initial_condition: str = ""


@dataclass(frozen=True)
class RolloutReport:
    """Aggregate of a rollout; ``to_dict`` is the JSON of ``amp-gym rollout``.

    Attributes:
        env_id: Env id.
        agent: Agent name (or model file).
        n_episodes: Episodes run.
        seed: Seed of the first episode (episode ``i`` uses ``seed + i``).
        n_successes: Successful episodes.
        success_rate: ``n_successes / n_episodes``.
        success_ci95: Wilson 95% interval of the success rate, ``(low, high)``.
        mean_return: Mean episode return.
        std_return: Standard deviation of the episode return.
        mean_steps: Mean episode length, steps.
        time_per_step_ms: Wall time per step (agent + env), ms.
        agent_ms_per_step: Wall time of ``agent.act`` per step, ms.
        env_ms_per_step: Wall time of ``env.step`` per step (AMP + control + physics), ms.
        n_invalid_actions: Invalid (masked) actions over all episodes.
        primitives: Contact mode → count over all episodes, most used first.
        slots: Slot name → count over all episodes, most used first.
        env_kwargs: Keyword arguments the env was made with.
        gif: Path of the GIF of the first episode, if one was written.
        episodes: The episodes.
        agent_kwargs: Keyword arguments the agent was built with.
        wall_s: Wall time of the whole rollout (env creation included), s.
        provenance: :func:`amp_gym.provenance.provenance` of the code that ran it.
    """

    env_id: str
    agent: str
    n_episodes: int
    seed: int
    n_successes: int
    success_rate: float
    success_ci95: tuple[float, float]
    mean_return: float
    std_return: float
    mean_steps: float
    time_per_step_ms: float
    agent_ms_per_step: float
    env_ms_per_step: float
    n_invalid_actions: int
    primitives: dict[str, int]
    slots: dict[str, int]
    env_kwargs: dict[str, Any]
    gif: str | None
    episodes: tuple[EpisodeResult, ...]
    agent_kwargs: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def seeds(self) -> tuple[int, ...]:
        """The reset seeds of the episodes, in order."""
        return tuple(e.seed for e in self.episodes)

    @property
    def n_distinct_initial_conditions(self) -> int:
        """Number of different initial conditions among the episodes (fingerprints)."""
        return len({e.initial_condition for e in self.episodes})

    def headline(self) -> dict[str, Any]:
        """The figures a training summary quotes: success rate and interval, return, steps."""
        return {
            "success_rate": self.success_rate,
            "success_ci95": list(self.success_ci95),
            "mean_return": round(self.mean_return, 3),
            "mean_steps": self.mean_steps,
        }

    def to_dict(self, episodes: bool = True) -> dict[str, Any]:
        """JSON-ready dict (``episodes=False`` drops the per-episode list)."""
        d = asdict(self)
        d["success_ci95"] = list(self.success_ci95)
        d["env_kwargs"] = {k: _jsonable(v) for k, v in self.env_kwargs.items()}
        d["agent_kwargs"] = {k: _jsonable(v) for k, v in self.agent_kwargs.items()}
        d["n_distinct_initial_conditions"] = self.n_distinct_initial_conditions
        if not episodes:
            del d["episodes"]
        else:
            d["episodes"] = [asdict(e) for e in self.episodes]
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RolloutReport:
        """The report back from :meth:`to_dict`'s JSON (episodes included if present).

        Raises:
            InvalidOption: A field is missing.
        """
        try:
            episodes = tuple(
                EpisodeResult(**{**e, "actions": tuple(e.get("actions", ()))})
                for e in data.get("episodes", ())
            )
            values = {f.name: _field_value(data, f) for f in fields(cls) if f.name != "episodes"}
        except (KeyError, TypeError) as error:
            raise InvalidOption(f"rollout report: missing or bad field {error}") from None
        values["success_ci95"] = tuple(values["success_ci95"])
        return cls(**values, episodes=episodes)

    def to_markdown(self, max_primitives: int = 10) -> str:
        """A markdown summary: metrics, then the most used primitives and slots."""
        lo, hi = self.success_ci95
        rows = [
            ("env", f"`{self.env_id}`"),
            ("agent", f"`{self.agent}`"),
            (
                "episodes (seeds)",
                f"{self.n_episodes} ({self.seed}–{self.seed + self.n_episodes - 1})",
            ),
            ("success rate", f"{self.success_rate:.0%} (95% CI {lo:.0%}–{hi:.0%})"),
            ("mean return", f"{self.mean_return:.2f} ± {self.std_return:.2f}"),
            ("mean steps", f"{self.mean_steps:.1f}"),
            (
                "time per step",
                f"{self.time_per_step_ms:.1f} ms (agent {self.agent_ms_per_step:.1f}, "
                f"env {self.env_ms_per_step:.1f})",
            ),
            ("invalid actions", str(self.n_invalid_actions)),
        ]
        lines = ["| metric | value |", "|---|---|"]
        lines += [f"| {k} | {v} |" for k, v in rows]
        for title, counts in (("contact mode", self.primitives), ("slot", self.slots)):
            if not counts:
                continue
            total = sum(counts.values())
            lines += ["", f"| {title} | count | share |", "|---|---:|---:|"]
            for key, n in list(counts.items())[:max_primitives]:
                lines.append(f"| `{key}` | {n} | {n / total:.0%} |")
            if len(counts) > max_primitives:
                rest = sum(list(counts.values())[max_primitives:])
                lines.append(
                    f"| *{len(counts) - max_primitives} more* | {rest} | {rest / total:.0%} |"
                )
        return "\n".join(lines)


def initial_condition(env: gym.Env, obs: Any = None) -> dict[str, Any]:
    """What a reset drew: the problem an episode starts from, as rounded plain data.

    Call it right after ``env.reset``. In order of preference:

    1. ``env.unwrapped.initial_condition()`` when the env defines it (a mapping);
    2. an amp_gym env (``world`` and ``task``): the world layout the episode was built
       from (object shape, size, mass and friction; table and fingertip frictions; fixed
       boxes; start position and yaw), the object's settled pose, and the task's goal;
    3. any other env: the reset observation.

    Every number is rounded to :data:`IC_DECIMALS` decimals.

    Args:
        env: The env, just reset.
        obs: The reset observation (used by case 3).

    Returns:
        A JSON-ready dict.

    Raises:
        ValueError: Case 3 and no observation was given.
    """
    u = env.unwrapped
    own = getattr(u, "initial_condition", None)
    if callable(own):
        return _rounded(dict(own()))
    world, task = getattr(u, "world", None), getattr(u, "task", None)
    layout = getattr(u, "_layout", None)
    if world is not None and task is not None and layout is not None:
        from dataclasses import asdict as _asdict

        position, quaternion = world.object_pose()
        return _rounded(
            {
                "layout": _asdict(layout),
                "object_pose": [list(position), list(quaternion)],
                "goal": {k: task.goal[k] for k in sorted(task.goal)},
            }
        )
    if obs is None:
        raise ValueError("initial_condition: this env exposes no task, pass its reset obs")
    return _rounded({"obs": obs})


def fingerprint(data: Any) -> str:
    """A short stable hash (16 hex digits) of JSON-ready ``data`` (keys sorted)."""
    import hashlib
    import json

    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def wilson_interval(n_successes: int, n_trials: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Args:
        n_successes: Successes ``k``.
        n_trials: Trials ``n`` (0 gives ``(0, 1)``).
        z: Normal quantile (1.96 for 95%).

    Returns:
        ``(low, high)`` in [0, 1].

    Raises:
        ValueError: ``n_successes`` is not in ``[0, n_trials]``.
    """
    if not 0 <= n_successes <= n_trials:
        raise ValueError(
            f"wilson_interval: need 0 <= n_successes <= n_trials, got {n_successes}, {n_trials}"
        )
    if n_trials == 0:
        return 0.0, 1.0
    n, p = float(n_trials), n_successes / n_trials
    denom = 1.0 + z * z / n
    center = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, center - half), min(1.0, center + half)


def parse_env_kwargs(items: Sequence[str] | None, flag: str = "--env-kwargs") -> dict[str, Any]:
    """``["mass:2.5", "shape:'rhomboid'"]`` → ``{"mass": 2.5, "shape": "rhomboid"}``.

    rl-baselines3-zoo's ``--env-kwargs`` syntax: ``key:value``, the value a Python literal
    (a bare word that is not a literal stays a string).

    Args:
        items: The ``key:value`` strings.
        flag: The option named in error messages.

    Raises:
        InvalidOption: An item has no ``:`` or an empty key.
    """
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, raw = item.partition(":")
        if not sep or not key:
            raise InvalidOption(f"{flag}: expected key:value, got {item!r}")
        try:
            out[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            out[key] = raw
    return out


def make_env(
    env_id: str, env_kwargs: Mapping[str, Any] | None = None, render_mode: str | None = None
) -> gym.Env:
    """``gym.make`` with amp_gym's ids registered and user errors as :class:`InvalidOption`.

    Args:
        env_id: A registered id (``amp_gym/PushBox-v1``) or ``module:Id``.
        env_kwargs: Keyword arguments for the env.
        render_mode: ``None`` or ``"rgb_array"``.

    Raises:
        InvalidOption: Unknown id (gymnasium's did-you-mean included), unknown module, or
            keyword arguments the env does not take.
    """
    import gymnasium as gym

    import amp_gym

    register = getattr(amp_gym, "register_envs", None)
    if register is not None:  # amp_gym registers on import only when gymnasium came first
        register()
    kwargs = dict(env_kwargs or {})
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    module = env_id.partition(":")[0] if ":" in env_id else None
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.Error as exc:
        raise InvalidOption(f"env: {exc}") from exc
    except ModuleNotFoundError as exc:
        if module is not None and (exc.name is None or module.startswith(exc.name)):
            raise InvalidOption(f"env: {env_id!r}: cannot import module {module!r}") from exc
        raise
    except TypeError as exc:
        if "keyword argument" in str(exc):
            raise InvalidOption(f"env {env_id!r}: {exc}") from exc
        raise


def run_episode(env: gym.Env, agent: Agent, seed: int, frames: list | None = None) -> EpisodeResult:
    """Run one episode of ``agent`` in ``env`` from ``env.reset(seed=seed)``.

    Args:
        env: The env (already made).
        agent: The agent; ``agent.reset(seed)`` is called first.
        seed: Reset seed.
        frames: When a list, the frames of the episode are appended to it (an env made
            with ``render_mode="rgb_array"``; see :func:`take_frames`).

    Returns:
        The episode's :class:`EpisodeResult`.
    """
    import numpy as np

    obs, info = env.reset(seed=seed)
    ic = fingerprint(initial_condition(env, obs))
    agent.reset(seed)
    if frames is not None:
        frames.extend(take_frames(env))
    actions: list[int] = []
    primitives: Counter[str] = Counter()
    slots: Counter[str] = Counter()
    names = info.get("slot_names")
    ret, n_steps, n_invalid, agent_s, env_s = 0.0, 0, 0, 0.0, 0.0
    done = False
    while not done:
        t0 = time.perf_counter()
        action = agent.act(obs, info)
        slot = np.ndim(action) == 0  # a slot index; else a Box action (low-level control)
        if slot:
            actions.append(int(action))
        t1 = time.perf_counter()
        obs, reward, terminated, truncated, info = env.step(action)
        t2 = time.perf_counter()
        agent_s += t1 - t0
        env_s += t2 - t1
        ret += float(reward)
        n_steps += 1
        done = bool(terminated or truncated)
        invalid = bool(info.get("invalid_action", False))
        n_invalid += invalid
        primitives[str(info.get("primitive", "")) or _NOOP] += 1
        if slot and names is not None and not invalid and 0 <= int(action) < len(names):
            slots[str(names[int(action)])] += 1
        if frames is not None:
            frames.extend(take_frames(env))
    return EpisodeResult(
        seed=seed,
        success=bool(info.get("is_success", False)),
        episode_return=ret,
        n_steps=n_steps,
        agent_s=agent_s,
        env_s=env_s,
        n_invalid=n_invalid,
        final_goal_distance=float(info.get("goal_distance", math.nan)),
        primitives=dict(primitives),
        slots=dict(slots),
        actions=tuple(actions),
        initial_condition=ic,
    )


def run_seeds(
    env_id: str,
    agent: str | Path,
    seeds: Sequence[int],
    env_kwargs: Mapping[str, Any] | None = None,
    agent_kwargs: Mapping[str, Any] | None = None,
    agent_seed: int | None = None,
) -> list[EpisodeResult]:
    """Make the env and the agent from plain arguments and run one episode per seed.

    The unit of work of a parallel rollout (one Ray task): the env, and its PyBullet
    client, is made in the calling process. Given ``agent_seed`` = the rollout's first
    seed, the episodes are those :func:`run_rollouts` runs serially for the same seeds.

    Args:
        env_id: Env id.
        agent: ``"random"``, ``"greedy"``, ``"search"`` or a model path.
        seeds: Reset seeds, one episode each.
        env_kwargs: Env keyword arguments.
        agent_kwargs: Agent constructor arguments.
        agent_seed: Seed the agent is made with (then reset to each episode's seed).

    Returns:
        The episodes, in the order of ``seeds``.
    """
    from agents import make_agent

    env = make_env(env_id, env_kwargs)
    try:
        the_agent = make_agent(agent, env, seed=agent_seed, **dict(agent_kwargs or {}))
        try:
            return [run_episode(env, the_agent, int(s)) for s in seeds]
        finally:
            the_agent.close()
    finally:
        env.close()


def take_frames(env: gym.Env) -> list[Any]:
    """The frames of the last ``reset``/``step`` of an ``rgb_array`` env.

    amp_gym envs record frames while a primitive executes (``env.unwrapped.take_frames()``);
    other envs give the one ``env.render()`` frame.
    """
    take = getattr(env.unwrapped, "take_frames", None)
    if callable(take):
        frames = list(take())
        if frames:
            return frames
    frame = cast("np.ndarray | None", env.render())  # rgb_array: one frame or None
    return [] if frame is None else [frame]


def replay_frames(env: gym.Env, seed: int, actions: Sequence[int]) -> tuple[list[Any], float]:
    """Replay an action sequence from ``env.reset(seed=seed)`` and collect its frames.

    Args:
        env: An env made with ``render_mode="rgb_array"``.
        seed: The episode's reset seed.
        actions: The episode's actions (:attr:`EpisodeResult.actions`).

    Returns:
        ``(frames, episode return)``.
    """
    env.reset(seed=seed)
    frames = take_frames(env)
    ret = 0.0
    for a in actions:
        _, reward, terminated, truncated, _ = env.step(a)
        ret += float(reward)
        frames.extend(take_frames(env))
        if terminated or truncated:
            break
    return frames, ret


def run_rollouts(
    env: str | gym.Env,
    agent: str | Path | Agent = "greedy",
    n_episodes: int = 10,
    seed: int = 0,
    env_kwargs: Mapping[str, Any] | None = None,
    agent_kwargs: Mapping[str, Any] | None = None,
    gif_path: str | Path | None = None,
    progress: bool = False,
    workers: int = 0,
    address: str | None = None,
) -> RolloutReport:
    """Run an agent for ``n_episodes`` episodes with seeds ``seed, seed + 1, ...``.

    Args:
        env: An env id (made with ``env_kwargs``, and ``render_mode="rgb_array"`` when a GIF
            is asked for) or an env instance (closed by the caller).
        agent: ``"random"``, ``"greedy"``, ``"search"``, a model path (``PATH.zip``), or an
            :class:`agents.Agent`.
        n_episodes: Number of episodes (≥ 1).
        seed: Seed of the first episode.
        env_kwargs: Env keyword arguments (only with an env id).
        agent_kwargs: Agent constructor arguments (only with a name or path).
        gif_path: Write the first episode as a GIF there (replayed in a
            ``render_mode="rgb_array"`` twin of the env, so that the timed episodes do not
            pay for rendering).
        progress: Show a tqdm bar over episodes (stderr).
        workers: Run the episodes as this many Ray tasks (:func:`run_seeds`, each making
            its own env and agent; same episodes as serially); 0 runs them here.
        address: Ray cluster for ``workers`` (else ``RAY_ADDRESS``, else a local Ray).

    Returns:
        The :class:`RolloutReport`.

    Raises:
        InvalidOption: Bad env id, agent or keyword arguments.
    """
    from agents import Agent, make_agent
    from amp_gym.provenance import provenance

    t_start = time.perf_counter()
    if n_episodes < 1:
        raise InvalidOption(f"--episodes: expected a positive integer, got {n_episodes}")
    own_env = isinstance(env, str)
    if isinstance(env, str):
        the_env = make_env(env, env_kwargs)
        env_id = str(env)
    else:
        the_env = env
        env_id = the_env.spec.id if the_env.spec is not None else type(the_env.unwrapped).__name__
    try:
        if isinstance(agent, Agent):
            the_agent, agent_name = agent, agent.name
        else:
            the_agent = make_agent(agent, the_env, seed=seed, **dict(agent_kwargs or {}))
            agent_name = str(agent) if not str(agent).endswith(".zip") else the_agent.name
        episodes = []
        if workers > 0:  # Ray tasks, each making its own env and agent from plain arguments
            if isinstance(agent, Agent) or not own_env:
                raise InvalidOption("--workers: needs an env id and an agent name or model path")
            seeds = range(seed, seed + n_episodes)
            episodes = run_seeds_on_ray(
                env_id, agent, seeds, env_kwargs, agent_kwargs, seed, workers, address
            )
        bar = _progress(n_episodes, f"{agent_name} on {env_id}") if progress else None
        for i in range(len(episodes), n_episodes):
            episodes.append(run_episode(the_env, the_agent, seed + i))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(success=f"{sum(e.success for e in episodes)}/{i + 1}")
        if bar is not None:
            bar.close()
        if not isinstance(agent, Agent):
            the_agent.close()
        if gif_path:
            _write_gif(the_env, env_id if own_env else None, env_kwargs, episodes[0], gif_path)
    finally:
        if own_env:
            the_env.close()
    report = _aggregate(
        episodes,
        env_id,
        agent_name,
        seed,
        dict(env_kwargs or {}),
        str(gif_path) if gif_path else None,
    )
    return replace(
        report,
        agent_kwargs=dict(agent_kwargs or {}),
        wall_s=time.perf_counter() - t_start,
        provenance=provenance(),
    )


def format_table(reports: Sequence[RolloutReport], by: str = "agent") -> str:
    """One markdown row per report: success (95% CI), return, steps, time per step.

    Args:
        reports: The reports.
        by: Leading column(s): ``"agent"``, ``"env"`` or ``"both"``.
    """
    head = {"agent": ["agent"], "env": ["env"], "both": ["env", "agent"]}[by]
    lines = [
        "| " + " | ".join(head) + " | success | 95% CI | mean return | mean steps | ms/step |",
        "|" + "---|" * len(head) + "---:|---:|---:|---:|---:|",
    ]
    for r in reports:
        cells = {"agent": f"{r.agent}", "env": f"`{r.env_id}`"}
        lead = " | ".join(cells[h] for h in head)
        lo, hi = r.success_ci95
        lines.append(
            f"| {lead} | {r.n_successes}/{r.n_episodes} ({r.success_rate:.0%}) | {lo:.0%}–{hi:.0%} "
            f"| {r.mean_return:.2f} | {r.mean_steps:.1f} | {r.time_per_step_ms:.0f} |"
        )
    return "\n".join(lines)


def write_evaluation(
    out: str | Path, report: RolloutReport, summary: Mapping[str, Any], title: str, how: str
) -> None:
    """Write a trained agent's held-out evaluation: ``eval.md`` (table) and ``eval.json``.

    Args:
        out: The training run's folder (it holds ``learning_curve.png``).
        report: The evaluation's report.
        summary: The run's summary (JSON-able; stored beside the report in ``eval.json``).
        title: The agent, for the heading (e.g. ``"`maskable_ppo`"``).
        how: One sentence on the training (budget, rate) ending before the seeds.
    """
    out = Path(out)
    last = report.seed + report.n_episodes - 1
    lines = [
        f"# Evaluation of {title} on `{summary['env']}`",
        "",
        f"{how}; evaluated on {report.n_episodes} held-out seeds ({report.seed}–{last}).",
        "",
        report.to_markdown(),
        "",
        "![learning curve](learning_curve.png)",
        "",
    ]
    (out / "eval.md").write_text("\n".join(lines))
    (out / "eval.json").write_text(
        json.dumps({"summary": dict(summary), "report": report.to_dict()}, indent=1) + "\n"
    )


def _write_gif(
    env: gym.Env,
    env_id: str | None,
    env_kwargs: Mapping[str, Any] | None,
    episode: EpisodeResult,
    path: str | Path,
) -> None:
    """Replay ``episode`` in an ``rgb_array`` twin of ``env`` and write it as a GIF.

    Rendering slows every step down (frames are drawn while the primitive executes), so
    the timed episodes run without it and only the GIF's episode is replayed with it.
    """
    import gymnasium as gym

    if env.render_mode == "rgb_array":
        twin, own = env, False
    elif env_id is not None:
        twin, own = make_env(env_id, env_kwargs, render_mode="rgb_array"), True
    elif env.spec is not None:
        twin, own = gym.make(env.spec, render_mode="rgb_array"), True
    else:
        raise InvalidOption("--gif: the env has no spec to make an rgb_array twin from")
    try:
        frames, ret = replay_frames(twin, episode.seed, episode.actions)
    finally:
        if own:
            twin.close()
    if abs(ret - episode.episode_return) > 1e-6 * max(1.0, abs(ret)):
        import warnings

        warnings.warn(
            f"--gif: the replayed episode (seed {episode.seed}) returned {ret:.4f}, the "
            f"rollout {episode.episode_return:.4f}: the env is not deterministic",
            stacklevel=3,
        )
    fps = env.metadata.get("render_fps", 4)
    if len(frames) > len(episode.actions) + 1:  # intermediate frames: play them faster
        fps = fps * (len(frames) / (len(episode.actions) + 1))
    import numpy as np

    from agents.gifs import save_gif

    rgb = [np.asarray(f, dtype=np.uint8)[..., :3] for f in frames if f is not None]
    save_gif(path, rgb, 1.0 / min(float(fps), 25.0))


def _aggregate(
    episodes: Sequence[EpisodeResult],
    env_id: str,
    agent: str,
    seed: int,
    env_kwargs: dict[str, Any],
    gif: str | None,
) -> RolloutReport:
    n = len(episodes)
    k = sum(e.success for e in episodes)
    returns = [e.episode_return for e in episodes]
    mean_ret = sum(returns) / n
    std_ret = math.sqrt(sum((r - mean_ret) ** 2 for r in returns) / n)
    n_steps = sum(e.n_steps for e in episodes)
    agent_s = sum(e.agent_s for e in episodes)
    env_s = sum(e.env_s for e in episodes)
    per = 1000.0 / max(n_steps, 1)
    prims: Counter[str] = Counter()
    slots: Counter[str] = Counter()
    for e in episodes:
        prims.update(e.primitives)
        slots.update(e.slots)
    return RolloutReport(
        env_id=env_id,
        agent=agent,
        n_episodes=n,
        seed=seed,
        n_successes=k,
        success_rate=k / n,
        success_ci95=wilson_interval(k, n),
        mean_return=mean_ret,
        std_return=std_ret,
        mean_steps=n_steps / n,
        time_per_step_ms=(agent_s + env_s) * per,
        agent_ms_per_step=agent_s * per,
        env_ms_per_step=env_s * per,
        n_invalid_actions=sum(e.n_invalid for e in episodes),
        primitives=_sorted_counts(prims),
        slots=_sorted_counts(slots),
        env_kwargs=env_kwargs,
        gif=gif,
        episodes=tuple(episodes),
    )


def _sorted_counts(counts: Counter[str]) -> dict[str, int]:
    return dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def _field_value(data: Mapping[str, Any], f: Field) -> Any:
    """``data[f.name]``, or the field's default when the JSON predates the field."""
    if f.name in data:
        return data[f.name]
    if f.default is not MISSING:
        return f.default
    if f.default_factory is not MISSING:
        return f.default_factory()
    raise KeyError(f.name)


def _rounded(v: Any, decimals: int = IC_DECIMALS) -> Any:
    """Plain JSON data of ``v`` with every float rounded (arrays and tuples become lists)."""
    import numpy as np

    if isinstance(v, np.ndarray):
        return _rounded(v.tolist(), decimals)
    if isinstance(v, bool | np.bool_) or v is None or isinstance(v, str):
        return v if not isinstance(v, np.bool_) else bool(v)
    if isinstance(v, int | np.integer):
        return int(v)
    if isinstance(v, float | np.floating):
        r = round(float(v), decimals)
        return 0.0 if r == 0.0 else r  # -0.0 and 0.0 are the same start
    if isinstance(v, Mapping):
        return {str(k): _rounded(x, decimals) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_rounded(x, decimals) for x in v]
    return repr(v)


def _jsonable(v: Any) -> Any:
    if isinstance(v, str | int | float | bool) or v is None:
        return v
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    return repr(v)


def _progress(total: int, desc: str) -> Any:
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="ep", leave=False)


def run_seeds_on_ray(
    env_id: str,
    agent: str | Path,
    seeds: Sequence[int],
    env_kwargs: Mapping[str, Any] | None,
    agent_kwargs: Mapping[str, Any] | None,
    agent_seed: int | None,
    workers: int,
    address: str | None = None,
) -> list[EpisodeResult]:
    """The episodes of :func:`run_seeds`, the seeds split over Ray tasks.

    The seeds are cut into ``workers`` contiguous parts, one task each; each task makes its
    own env and agent (:func:`run_seeds`), so the episodes equal the serial
    ones seed by seed. A local Ray gets ``workers`` CPUs.

    Args:
        env_id: Env id.
        agent: Agent name or model path (made absolute: local workers may run elsewhere).
        seeds: Reset seeds.
        env_kwargs: Env keyword arguments.
        agent_kwargs: Agent constructor arguments.
        agent_seed: Seed each task makes its agent with.
        workers: Tasks (≥ 1).
        address: Ray cluster (else ``RAY_ADDRESS``, else local).

    Returns:
        The episodes, in the order of ``seeds``.

    Raises:
        InvalidOption: ``workers < 1`` or an unreachable ``address``.
        DependencyNotInstalled: Ray is missing.
    """
    if workers < 1:
        raise InvalidOption(f"--workers: expected a positive integer, got {workers}")
    name = str(agent)
    if name.endswith(".zip") or Path(name).exists():
        name = str(Path(name).resolve())
    job = functools.partial(
        run_seeds,
        env_id,
        name,
        env_kwargs=dict(env_kwargs or {}),
        agent_kwargs=dict(agent_kwargs or {}),
        agent_seed=agent_seed,
    )
    from amp_gym.parallel import map_tasks, ray_session, split_evenly

    with ray_session("--workers", address, num_cpus=workers):
        parts = map_tasks(job, split_evenly(list(seeds), workers))
    return [episode for part in parts for episode in part]
