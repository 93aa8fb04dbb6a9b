"""The experiments of docs/results.md as data: settings, seeds, variants, and their cells.

Nothing here runs anything (:mod:`agents.harness` runs the cells and keeps their records,
:mod:`agents.report` renders them). An experiment is a list of :class:`Cell`
(:func:`plan_cells` of a :class:`Config`): a MaskablePPO training run, or a rollout of one
agent on one env over explicit seeds. The action-space comparison (issue 12) trains one learner per
:data:`COMPARISON_TASKS` × :data:`SPACES` × training seed with the same budget; its AMP
cells are the table's MaskablePPO cells. The seed ranges are explicit: every training run
uses seeds :data:`TRAIN_SEEDS` (its envs reset with a few seeds next to them,
:func:`training_reset_seeds`), and every rollout cell is evaluated on :data:`N_HELDOUT`
seeds from :data:`HELDOUT_SEED0` on, far from every seed a training run uses;
:func:`check_seeds` asserts it.
"""

from __future__ import annotations

import fnmatch
import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from agents.training import EVAL_SEED_OFFSET
from amp_gym import ENV_IDS

__all__ = [
    "AGENTS",
    "AGENT_USES",
    "COMPARISON_TASKS",
    "Cell",
    "Config",
    "HELDOUT_SEED0",
    "N_HELDOUT",
    "PPO",
    "SEARCH_KWARGS",
    "SPACES",
    "SPACE_USES",
    "SUCCESS_LEVEL",
    "TARGETS",
    "TASKS",
    "TRAIN_SEEDS",
    "VARIANTS",
    "Variant",
    "cells_matching",
    "check_seeds",
    "comparison_env_id",
    "heldout_seeds",
    "plan_cells",
    "task_name",
    "training_reset_seeds",
]

#: The tasks of the report: every registered task.
TASKS = ENV_IDS
AGENTS = ("random", "greedy", "search", "maskable_ppo")
#: Seeds of the MaskablePPO training runs (one model per task and seed).
TRAIN_SEEDS = (0, 1, 2)
#: First held-out evaluation seed; episode i of every cell resets with HELDOUT_SEED0 + i.
HELDOUT_SEED0 = 100_000
#: Held-out evaluation episodes per (task, agent) cell.
N_HELDOUT = 100
#: Success rate whose first reaching (periodic evaluation) the learning curves report.
SUCCESS_LEVEL = 0.8
#: MaskablePPO training settings of the report (``train.py`` flags).
PPO: dict[str, Any] = {
    "timesteps": 50_000,  # env steps per run (issue 11 asks >= 80% within 100k)
    "n_envs": 2,  # SubprocVecEnv training envs
    "eval_freq": 2_500,  # env steps between periodic evaluations (the learning curve)
    "eval_episodes": 20,  # episodes per periodic evaluation
}
#: Search settings used for the tables (the agent's defaults unless stated here).
SEARCH_KWARGS: dict[str, Any] = {}

#: Tasks of the action-space comparison (issue 12), by task name (``"PushBox"``).
COMPARISON_TASKS = ("PushBox", "PivotBlock", "FlipBlock")
#: The comparison's action spaces: name → (env id with ``{task}`` for the task name, the
#: algorithm that learns it). Every learner gets the :data:`PPO` budget and seeds; the AMP
#: learner is the table's MaskablePPO (the same cells, trained once).
SPACES: dict[str, tuple[str, str]] = {
    "amp": ("amp_gym/{task}-v1", "maskable_ppo"),
    "handwritten": ("amp_gym/{task}HandWritten-v1", "ppo"),
    "lowlevel": ("amp_gym/{task}LowLevel-v1", "ppo"),
}
#: What each action space gives its learner (one sentence each, in the report).
SPACE_USES = {
    "amp": "AMP's slots (placement × motion) filled by the primitives AMP finds feasible in "
    "the current contacts, with the action mask; MaskablePPO.",
    "handwritten": "the same slots, each a fixed fingertip motion executed without AMP's "
    "feasibility check or mode, every slot always available (no mask); PPO.",
    "lowlevel": "fingertip velocities at a fixed control rate (a `Box` action), dense reward "
    "from the same goal distance; PPO.",
}

#: Targets (issue 11): (task, agent) → minimum success rate on the held-out seeds.
TARGETS = {
    ("amp_gym/PushBox-v1", "search"): 0.9,
    ("amp_gym/PivotBlock-v1", "search"): 0.9,
    ("amp_gym/PickUpBook-v1", "search"): 0.9,
    ("amp_gym/RetrieveBottle-v1", "search"): 0.9,
    ("amp_gym/PushBox-v1", "maskable_ppo"): 0.8,
    ("amp_gym/PivotBlock-v1", "maskable_ppo"): 0.8,
}

#: What each agent may use, beyond the observation (one sentence each, in the report).
AGENT_USES = {
    "random": "the action mask only: uniform over the filled slots.",
    "greedy": 'the env\'s one-step ranking `info["slot_progress"]` (certificate · desired '
    "twist, the paper's ranking) and the mask; it plans nothing.",
    "search": "the env's snapshots (`save_state`/`restore_state`) as a perfect forward "
    "model: best-first search over slot sequences, simulating each candidate in the true "
    "physics of the episode (goal included) before acting.",
    "maskable_ppo": "the observation and the action mask (sb3-contrib MaskablePPO), learned "
    "from the reward on the training seeds; no snapshots, no look-ahead at test time.",
}


def heldout_seeds(n: int = N_HELDOUT) -> tuple[int, ...]:
    """The held-out evaluation seeds of a cell: ``HELDOUT_SEED0 … HELDOUT_SEED0 + n - 1``.

    Raises:
        ValueError: ``n < 1``.
    """
    if n < 1:
        raise ValueError(f"--episodes: expected a positive integer, got {n}")
    return tuple(range(HELDOUT_SEED0, HELDOUT_SEED0 + n))


@dataclass(frozen=True)
class Variant:
    """One robustness experiment: a plan made in the nominal world, then the world changed.

    Attributes:
        name: Short name.
        figure: The paper's figure.
        env_id: The task.
        nominal: Env kwargs of the nominal world, where the fixed plan is made.
        plan_slots: Slot patterns the nominal plan may use (the paper's strategy, e.g.
            ``("top*",)`` = press-pull), or ``None`` for every slot.
        worlds: ``(label, env kwargs)`` of the changed worlds.
        story: What the paper observed.
        note: How the variant stands for it in our envs (what differs from the paper).
        plan_should_fail: Whether the paper's story has the fixed plan fail in the changed
            worlds (False for the side of Fig. 19 where the pivot still completes).
        requires: Slot patterns the env must have for the variant to make sense (e.g.
            pinch placements); a variant whose env has none is skipped, with a note.
    """

    name: str
    figure: str
    env_id: str
    nominal: Mapping[str, Any]
    plan_slots: tuple[str, ...] | None
    worlds: tuple[tuple[str, Mapping[str, Any]], ...]
    story: str
    note: str = ""
    plan_should_fail: bool = True
    requires: tuple[str, ...] = ()

    @property
    def slug(self) -> str:
        """The variant's name as a file-name part."""
        table = str.maketrans({" ": "_", ",": "", "+": "p", "-": "m", "(": "", ")": ""})
        return self.name.translate(table)


_PRESS_PULL = ("top*",)  # PushBox: a fingertip on the top face (or its edges) drags the box
_PINCH = ("grasp*",)  # PushBox: two fingertips on opposite side faces (generated grasps)
_TOP_EDGE = ("top_edge*",)  # PivotBlock: the paper's pivot, a fingertip on the top near an edge
_HEAVY = (
    ("3 kg box, AMP assumes 0.5 kg", {"object_mass": 3.0, "model_mass": 0.5}),
    ("3 kg box, AMP knows", {"object_mass": 3.0}),
)
VARIANTS = (
    Variant(
        "heavy box, grasp",
        "Fig. 18",
        "amp_gym/PushBox-v1",
        {},
        _PINCH,
        _HEAVY,
        "the grasp that lifted the empty box let the filled one slip; a press-pull moved it",
        "the fixed plan is the search's plan restricted to grasp slots (two fingertips on "
        "opposite faces) for the 0.5 kg box; at the 20 N fingertip limit and fingertip "
        "friction 0.8 a pinch holds at most 2 × 0.8 × 20 N = 32 N of weight",
        requires=_PINCH,
    ),
    Variant(
        "heavy box, press-pull",
        "Fig. 18",
        "amp_gym/PushBox-v1",
        {},
        _PRESS_PULL,
        _HEAVY,
        "the grasp that lifted the empty box let the filled one slip; a press-pull moved it",
        "the press-pull half: at the 20 N fingertip limit, 0.8 N > 0.4 (mg + N) holds up to "
        "about 2 kg, so the press-pull plan of the 0.5 kg box cannot drag the 3 kg one; "
        "pushes are the other primitives of the library",
    ),
    Variant(
        "rhomboid, onto +x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": 1},
        None,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": 1}),),
        "the pivot that rotated the block failed on the rhomboid and succeeded when "
        "approached from the other side",
        "the plan is the search's pivot of the block. Our rhomboid leans 0.3 rad towards "
        "+x: onto +x it is tipped the way it leans, and its centre of mass passes over the "
        "+x bottom edge after 11° (the block's after 27°), so the block's plan tips it over "
        "as well",
        plan_should_fail=False,
    ),
    Variant(
        "rhomboid, onto -x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": -1},
        None,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": -1}),),
        "the same",
        "the same pivot, mirrored, against the rhomboid's lean: its centre of mass passes "
        "over the -x bottom edge only after 39°",
    ),
    Variant(
        "rhomboid, top-edge pivot onto +x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": 1},
        _TOP_EDGE,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": 1}),),
        "the finger on the top-right of the block pivoted it on the right edge; on the "
        "rhomboid the obtuse top-right edge let the finger slip, the acute one did not",
        "the paper's pivot as the plan (slots `top_edge*`); onto +x that is the rhomboid's "
        "acute (73°) top edge",
        plan_should_fail=False,
    ),
    Variant(
        "rhomboid, top-edge pivot onto -x",
        "Fig. 19",
        "amp_gym/PivotBlock-v1",
        {"goal_side": -1},
        _TOP_EDGE,
        (("rhomboid", {"object_shape": "rhomboid", "goal_side": -1}),),
        "the same",
        "onto -x the finger is near the obtuse (107°) top edge, the paper's failing case",
    ),
    Variant(
        "felt on the bottom",
        "Fig. 20",
        "amp_gym/PushBox-v1",
        {},
        _PRESS_PULL,
        (
            (
                "hand friction 0.3 < table 0.4, AMP assumes 0.8",
                {"fingertip_friction": 0.3, "model_fingertip_friction": 0.8},
            ),
            ("felt on the bottom: table friction 1.0 > hand 0.8", {"table_friction": 1.0}),
        ),
        "the press-pull worked while the hand contact had more friction than the table "
        "contact (felt on top) and failed with the felt on the bottom (Fig. 20 middle: a "
        "low-friction hand contact); a push, which needs no hand friction, moved the block",
        "two changed worlds. (1) The hand contact loses its friction while AMP still "
        "assumes the nominal one (`model_fingertip_friction`), so the press-pull is "
        "executed and fails in the physics. (2) High friction under the block: AMP reads "
        "the true friction, so it leaves the press-pull slots empty and the fixed plan's "
        "steps are no-ops",
    ),
)


# ----------------------------------------------------------------------------- cells


@dataclass(frozen=True)
class Cell:
    """One unit of work with one record.

    Attributes:
        name: The record's path below the runs folder, without ``.json``
            (``table/PushBox/greedy``, ``train/PushBox/s0``, ``robust/<variant>/...``).
        kind: ``"train"`` (MaskablePPO) or ``"rollout"``.
        env_id: The env id.
        env_kwargs: Keyword arguments of ``gym.make``.
        agent: ``"random"``, ``"greedy"``, ``"search"``, ``"maskable_ppo"`` or ``"ppo"``
            (the model of the ``needs`` training cell) or ``"fixed plan"`` (the actions of
            the ``needs`` rollout cell, replayed); of a training cell, its algorithm.
        agent_kwargs: Keyword arguments of the agent.
        seeds: Reset seeds of the episodes (consecutive), or ``()`` for training.
        train_seed: Seed of a training run (``kind="train"``), or of the model evaluated.
        train: ``train.py`` settings (``timesteps``, ``n_envs``, ``eval_freq``,
            ``eval_episodes``) of a training cell, else empty.
        needs: Names of the cells whose records this one is made from.
        label: The agent's name in the report (``"search (top* only)"``).
        group: ``"table"``, ``"robustness"`` or ``"comparison"`` (the comparison's AMP
            cells are the table's).
        variant: The robustness variant's name, or ``""``.
        world: The variant's world label (``"nominal"`` for the plan), or ``""``.
    """

    name: str
    kind: str
    env_id: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    agent: str = ""
    agent_kwargs: Mapping[str, Any] = field(default_factory=dict)
    seeds: tuple[int, ...] = ()
    train_seed: int | None = None
    train: Mapping[str, Any] = field(default_factory=dict)
    needs: tuple[str, ...] = ()
    label: str = ""
    group: str = "table"
    variant: str = ""
    world: str = ""

    def spec(self) -> dict[str, Any]:
        """The cell as JSON data (what a record must match to stand for it)."""
        d = asdict(self)
        d["seeds"] = list(self.seeds)
        d["needs"] = list(self.needs)
        return json.loads(json.dumps(d, default=repr))


@dataclass(frozen=True)
class Config:
    """What to run: the command line of ``scripts/make_results.py`` as data.

    Attributes:
        tasks: Env ids of the task × agent table.
        agents: Agents of the table.
        n_episodes: Held-out episodes per cell.
        train_seeds: MaskablePPO training seeds.
        ppo: MaskablePPO settings (:data:`agents.experiments.PPO` keys).
        variants: Robustness variants to run (their env must be in ``tasks``).
        table: Whether to run the task × agent table (and the training it needs).
        comparison: Task names of the action-space comparison (none: no comparison).
        spaces: The comparison's action spaces (:data:`SPACES`' form).
    """

    tasks: tuple[str, ...] = TASKS
    agents: tuple[str, ...] = AGENTS
    n_episodes: int = N_HELDOUT
    train_seeds: tuple[int, ...] = TRAIN_SEEDS
    ppo: Mapping[str, Any] = field(default_factory=lambda: dict(PPO))
    variants: tuple[Variant, ...] = VARIANTS
    table: bool = True
    comparison: tuple[str, ...] = ()
    spaces: Mapping[str, tuple[str, str]] = field(default_factory=lambda: dict(SPACES))


def comparison_env_id(task: str, space: str,
                      spaces: Mapping[str, tuple[str, str]] = SPACES) -> str:  # fmt: skip
    """The env id of a task in an action space (``PushBox``, ``lowlevel``: ``…PushBoxLowLevel-v1``).

    Raises:
        ValueError: Unknown space.
    """
    if space not in spaces:
        raise ValueError(f"action space {space!r}: expected one of {', '.join(spaces)}")
    return spaces[space][0].format(task=task)


def task_name(env_id: str) -> str:
    """``"amp_gym/PushBox-v1"`` → ``"PushBox"`` (also for ``module:Id-v0`` ids)."""
    return env_id.split("/")[-1].split(":")[-1].rsplit("-v", 1)[0]


def training_reset_seeds(train_seed: int, n_envs: int) -> set[int]:
    """The seeds a training run (:func:`agents.training.train`) passes to ``env.reset``.

    SB3 seeds training env ``i`` with ``seed + i`` and the periodic-evaluation env with
    ``seed + EVAL_SEED_OFFSET``; later resets continue those envs' generators.
    """
    return set(range(train_seed, train_seed + n_envs)) | {train_seed + EVAL_SEED_OFFSET}


def check_seeds(config: Config) -> None:
    """Assert the held-out seeds are disjoint from every seed a training run resets with.

    Raises:
        ValueError: They overlap (naming the seeds).
    """
    held = set(heldout_seeds(config.n_episodes))
    used: set[int] = set()
    for s in config.train_seeds:
        used |= training_reset_seeds(s, int(config.ppo["n_envs"]))
    both = sorted(held & used)
    if both:
        raise ValueError(f"held-out seeds overlap training seeds: {both[:5]}")


def plan_cells(config: Config, slot_names: Callable[[str], Sequence[str]] | None = None,
               ) -> tuple[list[Cell], list[str]]:  # fmt: skip
    """The cells of an experiment, in an order where every cell comes after its needs.

    Args:
        config: What to run.
        slot_names: env id → its slot names (to skip variants whose ``requires`` slots the
            env lacks); default: made from the env.

    Returns:
        ``(cells, notes)``: ``notes`` says which variants were skipped and why.
    """
    seeds = heldout_seeds(config.n_episodes)
    cells: list[Cell] = []
    notes: list[str] = []
    if config.table or config.comparison:
        check_seeds(config)
    if config.table:
        for env_id in config.tasks:
            for agent in config.agents:
                if agent == "maskable_ppo":
                    for s in config.train_seeds:
                        cells += _learner_cells(env_id, agent, s, config.ppo, seeds)
                else:
                    cells.append(_table_cell(env_id, agent, seeds))
    if config.comparison:
        cells = _add_new(cells, _comparison_cells(config, seeds))
        notes += _unregistered({comparison_env_id(t, sp, config.spaces)
                                for t in config.comparison for sp in config.spaces})  # fmt: skip
    names = slot_names or _env_slot_names
    for v in config.variants:
        missing = _missing_slots(v, names)
        if missing:
            notes.append(f"{v.name} ({v.figure}) skipped: {missing}")
            continue
        cells.extend(_variant_cells(v, seeds))
    return cells, notes


def _table_cell(env_id: str, agent: str, seeds: tuple[int, ...]) -> Cell:
    """The (task, agent) cell of the table for an agent that needs no training."""
    kwargs = SEARCH_KWARGS if agent == "search" else {}
    return Cell(f"table/{task_name(env_id)}/{agent}", "rollout", env_id, {}, agent,
                dict(kwargs), seeds, label=agent)  # fmt: skip


def _learner_cells(env_id: str, algo: str, seed: int, ppo: Mapping[str, Any],
                   seeds: tuple[int, ...], compare: tuple[str, str] | None = None,
                   ) -> list[Cell]:  # fmt: skip
    """A training run and the held-out rollout of its model.

    The table's (``compare`` None) are ``train/<Task>/s<seed>`` and
    ``table/<Task>/<algo>_s<seed>``; a comparison learner's (``compare`` = (task name,
    space)) are ``compare/<task>/<space>/s<seed>`` and ``…/s<seed>_heldout``.
    """
    if compare is None:
        task = task_name(env_id)
        train_name, held_name = f"train/{task}/s{seed}", f"table/{task}/{algo}_s{seed}"
        group = "table"
    else:
        train_name = f"compare/{compare[0]}/{compare[1]}/s{seed}"
        held_name, group = f"{train_name}_heldout", "comparison"
    train = Cell(train_name, "train", env_id, agent=algo, train_seed=seed, train=dict(ppo),
                 label=algo, group=group)  # fmt: skip
    held = Cell(held_name, "rollout", env_id, {}, algo, {}, seeds, train_seed=seed,
                needs=(train.name,), label=algo, group=group)  # fmt: skip
    return [train, held]


def _comparison_cells(config: Config, seeds: tuple[int, ...]) -> list[Cell]:
    """Per task: each space's learners (training seeds), then search on AMP and hand-written."""
    cells: list[Cell] = []
    for task in config.comparison:
        for space, (_, algo) in config.spaces.items():
            env_id = comparison_env_id(task, space, config.spaces)
            compare = None if space == "amp" else (task, space)  # AMP: the table's cells
            for s in config.train_seeds:
                cells += _learner_cells(env_id, algo, s, config.ppo, seeds, compare)
        cells.append(_table_cell(comparison_env_id(task, "amp", config.spaces), "search", seeds))
        if "handwritten" in config.spaces:
            env_id = comparison_env_id(task, "handwritten", config.spaces)
            cells.append(Cell(f"compare/{task}/handwritten/search", "rollout", env_id, {},
                              "search", dict(SEARCH_KWARGS), seeds, label="search",
                              group="comparison"))  # fmt: skip
    return cells


def _add_new(cells: list[Cell], more: Iterable[Cell]) -> list[Cell]:
    """``cells`` and those of ``more`` not in it yet (a cell named twice must be the same)."""
    by_name = {c.name: c for c in cells}
    out = list(cells)
    for c in more:
        if c.name not in by_name:
            by_name[c.name] = c
            out.append(c)
        elif by_name[c.name] != c:
            raise ValueError(f"cell {c.name}: planned twice with different settings")
    return out


def _unregistered(env_ids: Iterable[str]) -> list[str]:
    """A note per registered-style env id (``ns/Name-vN``) that is not registered now."""
    from gymnasium.envs.registration import registry

    import amp_gym

    amp_gym.register_envs()
    return [f"comparison: `{i}` is not registered at this commit (its cells cannot run)"
            for i in sorted(env_ids) if ":" not in i and i not in registry]  # fmt: skip


def _missing_slots(v: Variant, names: Callable[[str], Sequence[str]]) -> str:
    if not v.requires:
        return ""
    have = names(v.env_id)
    if any(fnmatch.fnmatchcase(n, p) for n in have for p in v.requires):
        return ""
    return f"`{v.env_id}` has no slot matching {', '.join(v.requires)} at this commit"


def _env_slot_names(env_id: str) -> Sequence[str]:
    from agents.rollout import make_env

    env = make_env(env_id)
    try:
        return tuple(getattr(env.unwrapped, "slot_names", ()))
    finally:
        env.close()


def _variant_cells(v: Variant, seeds: tuple[int, ...]) -> list[Cell]:
    base = f"robust/{v.slug}"
    plan_kwargs = {**SEARCH_KWARGS, "slots": list(v.plan_slots) if v.plan_slots else None}
    label = "search" + (f" ({', '.join(v.plan_slots)} only)" if v.plan_slots else "")
    nominal = Cell(f"{base}/nominal", "rollout", v.env_id, dict(v.nominal), "search",
                   plan_kwargs, seeds, label=label, group="robustness", variant=v.name,
                   world="nominal")  # fmt: skip
    cells = [nominal]
    for i, (world, kwargs) in enumerate(v.worlds):
        for agent, agent_kwargs in (("fixed plan", {}), ("greedy", {}),
                                    ("search", dict(SEARCH_KWARGS))):  # fmt: skip
            needs = (nominal.name,) if agent == "fixed plan" else ()
            cells.append(Cell(f"{base}/w{i}_{agent.replace(' ', '_')}", "rollout", v.env_id,
                              dict(kwargs), agent, agent_kwargs, seeds, needs=needs,
                              label=agent, group="robustness", variant=v.name,
                              world=world))  # fmt: skip
    return cells


def cells_matching(cells: Iterable[Cell], patterns: Sequence[str] | None) -> list[Cell]:
    """The cells whose name matches a pattern (shell wildcards), with the cells they need.

    Raises:
        ValueError: A pattern matches no cell.
    """
    cells = list(cells)
    if not patterns:
        return cells
    by_name = {c.name: c for c in cells}
    for p in patterns:
        if not any(fnmatch.fnmatchcase(c.name, p) for c in cells):
            raise ValueError(f"--only-cells: {p!r} matches no cell (see --plan)")
    chosen = {c.name for c in cells if any(fnmatch.fnmatchcase(c.name, p) for p in patterns)}
    stack = list(chosen)
    while stack:
        for need in by_name[stack.pop()].needs:
            if need not in chosen:
                chosen.add(need)
                stack.append(need)
    return [c for c in cells if c.name in chosen]
