"""MaskedPPOTorchRLModule and RLlibAgent without a running Ray: masked actions get no mass."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("ray.rllib")
torch = pytest.importorskip("torch")

import gymnasium as gym  # noqa: E402
from ray.rllib.core.columns import Columns  # noqa: E402

from agents.rllib import RLlibAgent  # noqa: E402
from agents.rllib_module import MaskedPPOTorchRLModule, split_masked_obs  # noqa: E402

pytestmark = pytest.mark.ray

N_OBS, N_ACTIONS = 5, 7


def _module() -> MaskedPPOTorchRLModule:
    space = gym.spaces.Dict(
        {
            "observations": gym.spaces.Box(-1.0, 1.0, (N_OBS,), np.float32),
            "action_mask": gym.spaces.Box(0.0, 1.0, (N_ACTIONS,), np.float32),
        }
    )
    torch.manual_seed(0)
    return MaskedPPOTorchRLModule(
        observation_space=space,
        action_space=gym.spaces.Discrete(N_ACTIONS),
        model_config={"fcnet_hiddens": [16], "vf_share_layers": False},
    )


def _batch(n: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    mask = (rng.random((n, N_ACTIONS)) < 0.4).astype(np.float32)
    mask[np.arange(n), rng.integers(N_ACTIONS, size=n)] = 1.0  # at least one valid each
    obs = rng.uniform(-1, 1, (n, N_OBS)).astype(np.float32)
    return {Columns.OBS: {"observations": torch.tensor(obs), "action_mask": torch.tensor(mask)}}


@pytest.mark.parametrize("forward", ["forward_exploration", "forward_inference", "forward_train"])
def test_every_forward_pass_gives_masked_actions_zero_probability(forward):
    module, batch = _module(), _batch(64, 1)
    mask = batch[Columns.OBS]["action_mask"].clone()
    logits = getattr(module, forward)(batch)[Columns.ACTION_DIST_INPUTS]
    probs = torch.softmax(logits, dim=-1)
    assert torch.all(probs[mask < 0.5] == 0.0)
    assert torch.allclose(probs.sum(-1), torch.ones(64))
    samples = torch.distributions.Categorical(logits=logits).sample((50,))  # (50, 64)
    assert torch.all(mask.gather(1, samples.T) == 1.0)
    assert torch.isfinite(torch.distributions.Categorical(logits=logits).entropy()).all()
    assert set(batch[Columns.OBS]) == {"observations", "action_mask"}  # input untouched


def test_values_come_from_the_observations_only():
    module, batch = _module(), _batch(8, 2)
    other_masks = _batch(8, 3)[Columns.OBS]["action_mask"]
    swapped = {Columns.OBS: {**batch[Columns.OBS], "action_mask": other_masks}}
    values = module.compute_values(batch)
    assert values.shape == (8,)
    assert torch.equal(values, module.compute_values(swapped))


def test_rejects_a_space_or_batch_without_the_mask():
    with pytest.raises(ValueError, match="DictActionMask"):
        MaskedPPOTorchRLModule(
            observation_space=gym.spaces.Box(-1.0, 1.0, (N_OBS,), np.float32),
            action_space=gym.spaces.Discrete(N_ACTIONS),
        )
    with pytest.raises(ValueError, match="DictActionMask"):
        split_masked_obs({Columns.OBS: torch.zeros(2, N_OBS)})


def test_agent_acts_with_the_masked_argmax_of_the_module():
    module = _module()
    agent = RLlibAgent(module, N_ACTIONS)
    rng = np.random.default_rng(4)
    for _ in range(20):
        batch = _batch(1, int(rng.integers(1 << 30)))
        obs = batch[Columns.OBS]["observations"][0].numpy()
        mask = batch[Columns.OBS]["action_mask"][0].numpy() > 0.5
        action = agent.act(obs, {"action_mask": mask})
        assert mask[action]
        logits = module.forward_inference(_unmasked(obs))[Columns.ACTION_DIST_INPUTS][0]
        best = int(np.flatnonzero(mask)[np.argmax(logits.detach().numpy()[mask])])
        assert action == best
    assert agent.act(np.zeros(N_OBS, np.float32), {"action_mask": np.zeros(N_ACTIONS, bool)}) == 0


def _unmasked(obs: np.ndarray) -> dict:
    return {
        Columns.OBS: {
            "observations": torch.tensor(obs[None]),
            "action_mask": torch.ones(1, N_ACTIONS),
        }
    }
