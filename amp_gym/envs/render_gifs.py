"""Rollout GIFs of every task with the greedy policy: ``python -m amp_gym.envs.render_gifs``.

Writes ``docs/images/<Task>.gif`` from ``render_mode="rgb_array"`` frames (TinyRenderer),
one frame per env step, the greedy policy being the filled slot with the largest
``info["slot_progress"]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

__all__ = ["render_gif", "main"]


def render_gif(env_id: str, path: Path, seed: int = 0, max_steps: int = 30, fps: int = 2) -> bool:
    """Roll out the greedy policy and write a GIF; returns whether the episode succeeded."""
    import gymnasium as gym
    import imageio.v2 as imageio

    import amp_gym  # noqa: F401  (registers the env ids)
    env = gym.make(env_id, render_mode="rgb_array", render_width=320, render_height=240)
    frames = []
    success = False
    try:
        obs, info = env.reset(seed=seed)
        frames.append(env.render())
        for _ in range(max_steps):
            action = int(np.argmax(np.where(info["action_mask"], info["slot_progress"], -np.inf)))
            obs, reward, terminated, truncated, info = env.step(action)
            frames.append(env.render())
            if terminated or truncated:
                success = bool(info["is_success"])
                break
    finally:
        env.close()
    frames += [frames[-1]] * 2  # linger on the last frame
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(path, frames, duration=1.0 / fps, loop=0)
    return success


def main() -> None:
    """Write one GIF per registered task into ``--out`` (default docs/images)."""
    from amp_gym.envs import ENV_IDS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/images")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for env_id in ENV_IDS:
        name = env_id.split("/")[1].split("-")[0]
        ok = render_gif(env_id, Path(args.out) / f"{name}.gif", seed=args.seed)
        print(f"{name}: {'success' if ok else 'not solved'} -> {args.out}/{name}.gif")


if __name__ == "__main__":
    main()
