"""The experiments of docs/results.md as data: tasks, agents, seeds, targets, robustness variants.

Nothing here runs anything (:mod:`agents.harness` runs, :mod:`agents.report` renders). The
seed ranges are explicit: MaskablePPO trains with seeds :data:`TRAIN_SEEDS` (its envs reset
with a few seeds next to them, :func:`agents.harness.training_reset_seeds`), and every
(task, agent) cell is evaluated on :data:`N_HELDOUT` seeds from :data:`HELDOUT_SEED0` on,
far from every seed a training run uses; :func:`agents.harness.check_seeds` asserts it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from amp_gym import ENV_IDS

__all__ = [
    "AGENTS",
    "AGENT_USES",
    "HELDOUT_SEED0",
    "N_HELDOUT",
    "PPO",
    "SEARCH_KWARGS",
    "SUCCESS_LEVEL",
    "TARGETS",
    "TASKS",
    "TRAIN_SEEDS",
    "VARIANTS",
    "Variant",
    "heldout_seeds",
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
    "timesteps": 100_000,  # env steps per run (issue 11: >= 80% within 100k)
    "n_envs": 2,  # SubprocVecEnv training envs
    "eval_freq": 5_000,  # env steps between periodic evaluations (the learning curve)
    "eval_episodes": 20,  # episodes per periodic evaluation
}
#: Search settings used for the tables (the agent's defaults unless stated here).
SEARCH_KWARGS: dict[str, Any] = {}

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
