"""The reward of every env: its terms and the pure function of one step's outcome."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["RewardTerms", "REWARD", "step_reward"]


@dataclass(frozen=True)
class RewardTerms:
    """Reward terms (documented in every env's docstring).

    Attributes:
        progress: Per metre of goal_distance reduction.
        success: Once, on the step that reaches the goal.
        step: Cost of every step.
        invalid: Extra penalty of a masked or out-of-range action.
        diverged: Penalty of a physics blow-up (the episode ends).
    """

    progress: float = 10.0
    success: float = 10.0
    step: float = 0.01
    invalid: float = 0.1
    diverged: float = 1.0


#: The terms every env uses.
REWARD = RewardTerms()


def step_reward(
    *,
    invalid: bool = False,
    diverged: bool = False,
    distance_before: float = 0.0,
    distance_after: float = 0.0,
    success: bool = False,
    terms: RewardTerms = REWARD,
) -> float:
    """The reward of one step.

    ``-step``, then: ``-invalid`` for an invalid action (a no-op); ``-diverged`` for a
    physics blow-up; otherwise ``+progress x (distance_before - distance_after)`` and
    ``+success`` when the step reached the goal.

    Args:
        invalid: The action was masked or out of range.
        diverged: The physics blew up during the step.
        distance_before: goal_distance before the step (m).
        distance_after: goal_distance after the step (m).
        success: The state after the step is a success.
        terms: The reward terms.

    Returns:
        The reward.
    """
    reward = -terms.step
    if invalid:
        return reward - terms.invalid
    if diverged:
        return reward - terms.diverged
    reward += terms.progress * (distance_before - distance_after)
    if success:
        reward += terms.success
    return reward
