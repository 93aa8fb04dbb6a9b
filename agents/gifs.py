"""Rollout GIFs of every task with the greedy policy: ``python scripts/render_gifs.py``.

Writes ``docs/images/<Task>.gif`` from ``render_mode="rgb_array"`` frames (TinyRenderer):
the greedy policy (the feasible slot with the largest ``info["slot_progress"]``) from
``reset`` until the episode ends or ``max_steps``. Each step contributes the frames the
env recorded while executing the primitive (:meth:`PrimitiveEnv.take_frames
<amp_gym.envs.base.PrimitiveEnv.take_frames>`, one every ``render_substeps`` physics
steps), captioned with the step number, the slot (placement / motion) and the executed
contact mode ``cs|ss``. The goal is the translucent green copy of the object; the
fingertips are magenta. The GIF plays at ``fps``, pauses on the first frame (start and
goal) and on the last (badged "goal reached" or "not solved").

Where greedy does not solve a task, the README's GIF is another agent's episode,
replayed (``--actions-from`` a rollout JSON; the captions name the agent)::

    amp-gym rollout --env amp_gym/RetrieveBottle-v1 --agent search --episodes 1 --json r.json
    python scripts/render_gifs.py --envs amp_gym/RetrieveBottle-v1 --actions-from r.json
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

__all__ = ["GifReport", "render_gif", "caption", "save_gif", "VIEWS", "SEEDS", "main"]

#: Camera per task for the GIFs, over the env's framing of the object and its goal: a
#: 3/4 view of each task's interesting side. ``yaw`` and ``pitch`` (degrees) replace the
#: task's; ``zoom`` scales the distance; ``raise`` (m) lifts the target (room for a
#: lift); ``chase`` (degrees) sets the yaw to the direction from the object to its goal
#: turned by that much, looking over the fingertips that push the object away.
VIEWS: dict[str, dict[str, float]] = {
    "PushBox": {"chase": 35.0, "pitch": -50.0, "zoom": 0.85},
    "PivotBlock": {"yaw": 20.0, "pitch": -25.0, "zoom": 0.8},
    "PickUpBook": {"yaw": 60.0, "pitch": -20.0, "zoom": 0.8},
    "RetrieveBottle": {"yaw": -45.0, "pitch": -25.0, "zoom": 1.25, "raise": 0.05},
    "FlipBlock": {"chase": 90.0, "pitch": -20.0, "zoom": 0.7},
    "PegOutOfHole": {"yaw": 90.0, "pitch": -20.0, "zoom": 1.1, "raise": 0.02},
    "BookFromShelf": {"yaw": 30.0, "pitch": -20.0, "zoom": 0.9},
}
#: Reset seed per task when none is given: a seed whose greedy episode succeeds on the v1
#: task (PickUpBook: seeds 0 and 3 fail, 1 and 2 succeed; 2 takes 18 steps, 1 takes 23;
#: FlipBlock: greedy flips seeds 0-2 in 10, 8 and 8 steps; PegOutOfHole: greedy solves seeds 2
#: and 4 of 0-5, 4 in 2 steps; BookFromShelf: greedy takes seeds 0 and 3 out, in 11 and 5
#: steps, and tips seed 2 off the table).
SEEDS: dict[str, int] = {
    "PushBox": 0,
    "PivotBlock": 2,
    "PickUpBook": 2,
    "RetrieveBottle": 0,
    "FlipBlock": 0,
    "PegOutOfHole": 4,
    "BookFromShelf": 3,
}
_FONT_SIZE = 12  # pixels
_SUCCESS_RGB = (25, 150, 60)  # badge of the final frame: the goal was reached ...
_FAILURE_RGB = (110, 110, 118)  # ... or not
_BAND = (20, 20, 24)  # RGB of the caption band
_BAND_ALPHA = 0.6
_PALETTE_SAMPLES = 24  # frames sampled for the GIF's shared palette ...
_BASE_COLOURS = 200  # ... of this many colours; the rest for the colours it misses:
_MISS_ERROR = 40  # a pixel is missed when its palette colour is off by more (sum over RGB)


@dataclass(frozen=True)
class GifReport:
    """What :func:`render_gif` wrote.

    Attributes:
        path: The GIF.
        seed: The reset seed.
        success: Whether the episode reached the goal.
        n_steps: Env steps taken.
        n_frames: Frames in the GIF (before merging identical ones).
        n_bytes: File size (bytes).
    """

    path: Path
    seed: int
    success: bool
    n_steps: int
    n_frames: int
    n_bytes: int


def render_gif(
    env_id: str,
    path: Path,
    seed: int | None = None,
    max_steps: int = 30,
    fps: float = 10.0,
    width: int = 400,
    height: int = 300,
    render_substeps: int = 10,
    start_pause: float = 1.0,
    final_pause: float = 2.0,
    camera: Mapping[str, float] | None = None,
    actions: Sequence[int] | None = None,
    policy: str = "greedy",
) -> GifReport:
    """Roll out a policy and write a captioned GIF of every primitive's execution.

    The policy is greedy (the filled slot of largest ``slot_progress``) unless ``actions``
    are given: then they are replayed from the reset (the env is deterministic, so an
    episode recorded by any agent -- ``amp-gym rollout --json`` keeps each episode's
    actions -- plays again as it was).

    Args:
        env_id: A registered env id.
        path: Where to write the GIF (parent directories are created).
        seed: Reset seed; None: the task's in :data:`SEEDS` (else 0).
        max_steps: At most this many env steps.
        fps: Playback frames per second.
        width: Frame width (pixels).
        height: Frame height (pixels).
        render_substeps: Physics steps (1/240 s) between recorded frames.
        start_pause: Seconds the first frame (the start and the goal) stays on screen.
        final_pause: Seconds the last frame stays on screen.
        camera: A :data:`VIEWS`-style entry; None: the task's in :data:`VIEWS`.
        actions: Slots to replay, in order; None for the greedy policy.
        policy: Name of the policy that chose ``actions`` (shown in the captions).

    Returns:
        The :class:`GifReport`.
    """
    import gymnasium as gym

    import amp_gym  # noqa: F401  (registers the env ids)
    from agents.greedy import greedy_action

    name = env_id.split("/")[-1].split("-")[0]
    seed = SEEDS.get(name, 0) if seed is None else seed
    env = gym.make(
        env_id,
        render_mode="rgb_array",
        render_width=width,
        render_height=height,
        render_substeps=render_substeps,
    )
    unwrapped: Any = env.unwrapped
    view = dict(VIEWS.get(name, {}) if camera is None else camera)
    frames: list[np.ndarray] = []
    success = False
    n_steps = 0
    try:
        _, info = env.reset(seed=seed)
        unwrapped.take_frames()
        unwrapped.render_camera = _resolve_view(view, unwrapped)
        first = cast(np.ndarray, env.render())  # render_mode "rgb_array": one RGB frame
        frames.append(caption(first, f"{name}  start", "green: goal"))
        for step in range(1, max_steps + 1):
            mask = np.asarray(info["action_mask"], dtype=bool)
            if actions is not None:
                if step > len(actions):
                    break
                action = int(actions[step - 1])
            elif not mask.any():
                break
            else:
                action = greedy_action(info, mask.size)
            _, _, terminated, truncated, info = env.step(action)
            n_steps = step
            slot = str(info["slot_names"][action]).replace("/", " / ")
            mode = f"mode {info['primitive']}" if info["primitive"] else "no-op"
            top = f"{name}  step {step}  {slot}" + ("" if actions is None else f"  ({policy})")
            shots = unwrapped.take_frames() or [env.render()]
            frames += [caption(f, top, mode) for f in shots]
            if terminated or truncated:
                success = bool(info["is_success"])
                break
    finally:
        env.close()
    badge = ("goal reached", _SUCCESS_RGB) if success else ("not solved", _FAILURE_RGB)
    frames[-1] = caption(frames[-1], None, None, badge=badge)
    durations = [1.0 / fps] * len(frames)
    durations[0] = max(durations[0], start_pause)
    durations[-1] = max(durations[-1], final_pause)
    save_gif(path, frames, durations)
    return GifReport(Path(path), seed, success, n_steps, len(frames), Path(path).stat().st_size)


def _resolve_view(view: Mapping[str, float], env: Any) -> dict[str, Any]:
    """The env's ``render_camera`` overrides for a :data:`VIEWS` entry at this episode."""
    camera = env.camera
    out: dict[str, Any] = {k: float(view[k]) for k in ("yaw", "pitch") if k in view}
    if "zoom" in view:
        out["distance"] = float(camera["distance"]) * float(view["zoom"])
    if "raise" in view:
        x, y, z = camera["target"]
        out["target"] = (x, y, z + float(view["raise"]))
    if "chase" in view:
        position = env.world.object_pose()[0]
        goal = np.asarray(env.task.goal_pose(env.world)[0], dtype=np.float64)
        dx, dy = (goal - position)[:2]
        # PyBullet's camera looks along (-sin yaw, cos yaw) in the world x-y plane.
        out["yaw"] = math.degrees(math.atan2(-dx, dy)) + float(view["chase"])
    return out


def caption(
    frame: np.ndarray,
    top: str | None,
    bottom: str | None,
    badge: tuple[str, tuple[int, int, int]] | None = None,
) -> np.ndarray:
    """Draw small text on a frame: ``top`` and ``bottom`` lines on a dark translucent band.

    Args:
        frame: RGB image, shape (h, w, 3), uint8 (not modified).
        top: Text of the top line (None: keep what is there).
        bottom: Text of the bottom line, at the bottom edge (None: none).
        badge: ``(text, RGB)``: text in a box of that colour at the top right (e.g.
            ``("goal reached", (25, 150, 60))``).

    Returns:
        A new RGB image of the same shape.
    """
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default(size=_FONT_SIZE)
    image = Image.fromarray(np.asarray(frame, dtype=np.uint8))
    h, w = image.height, image.width
    pad = 3
    line = _FONT_SIZE + 2 * pad
    overlay = np.asarray(image, dtype=np.float64).copy()
    bands = ([(0, line)] if top else []) + ([(h - line, h)] if bottom else [])
    for y0, y1 in bands:
        overlay[y0:y1] = (1 - _BAND_ALPHA) * overlay[y0:y1] + _BAND_ALPHA * np.array(_BAND)
    image = Image.fromarray(np.round(overlay).astype(np.uint8))
    draw = ImageDraw.Draw(image)
    if top:
        draw.text((pad + 1, pad), top, fill=(255, 255, 255), font=font)
    if bottom:
        draw.text((pad + 1, h - line + pad), bottom, fill=(235, 235, 235), font=font)
    if badge:
        text, colour = badge
        left, upper, right, lower = draw.textbbox((0, 0), text, font=font)
        bw, bh = right - left + 2 * pad, lower - upper + 2 * pad
        box = (w - bw - pad, line + pad, w - pad, line + pad + bh)
        draw.rectangle(box, fill=tuple(colour))
        draw.text(
            (box[0] + pad - left, box[1] + pad - upper), text, fill=(255, 255, 255), font=font
        )
    return np.asarray(image)


def save_gif(
    path: str | Path, frames: Sequence[np.ndarray], durations: float | Sequence[float]
) -> Path:
    """Write frames as a looping GIF with one shared palette (no dithering: small files).

    The palette is a median cut of sampled frames plus the colours it renders worst in
    any frame (so a few pixels of a small fingertip keep their colour).

    Args:
        path: Output file (parent directories are created).
        frames: RGB images, shape (h, w, 3), uint8, all the same size.
        durations: Seconds each frame is shown (one value: every frame).

    Returns:
        The path written.
    """
    from PIL import Image

    if not frames:
        raise ValueError("save_gif: no frames")
    if isinstance(durations, (int, float)):
        durations = [float(durations)] * len(frames)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    picks = np.linspace(0, len(frames) - 1, min(len(frames), _PALETTE_SAMPLES)).astype(int)
    mosaic = Image.fromarray(np.concatenate([frames[i] for i in picks], axis=0))
    base = mosaic.quantize(colors=_BASE_COLOURS, method=Image.Quantize.MEDIANCUT)
    # a quantized (mode P) image always has a palette
    base_palette = cast(list[int], base.getpalette())
    colours = np.array(base_palette[: 3 * _BASE_COLOURS], dtype=np.uint8).reshape(-1, 3)
    misses = []
    for frame in frames:
        mapped = np.asarray(
            Image.fromarray(frame).quantize(palette=base, dither=Image.Dither.NONE).convert("RGB")
        )
        error = np.abs(mapped.astype(np.int16) - frame.astype(np.int16)).sum(axis=2)
        misses.append(frame[error > _MISS_ERROR])
    missed = np.concatenate(misses)
    if len(missed):
        extra = Image.fromarray(missed[None, :, :]).quantize(
            colors=min(255 - _BASE_COLOURS, len(missed)), method=Image.Quantize.MEDIANCUT
        )
        n_extra = min(255 - _BASE_COLOURS, len(missed))
        extra_palette = cast(list[int], extra.getpalette())
        more = np.array(extra_palette[: 3 * n_extra], dtype=np.uint8).reshape(-1, 3)
        colours = np.concatenate([colours, more])
    palette = Image.new("P", (1, 1))
    palette.putpalette(colours.reshape(-1).tolist())
    images = [
        Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames
    ]
    images[0].save(
        path,
        save_all=True,
        append_images=images[1:],
        duration=[round(1000 * d) for d in durations],
        loop=0,
        optimize=False,
    )
    return path


def main(argv: Sequence[str] | None = None) -> None:
    """Write one GIF per registered task into ``--out`` (default docs/images)."""
    from amp_gym.envs import ENV_IDS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/images")
    parser.add_argument("--envs", nargs="+", default=None, help="env ids (default: every task)")
    parser.add_argument(
        "--actions-from",
        default=None,
        help="replay the first episode of this `amp-gym rollout --json` file (one env) "
        "instead of the greedy policy",
    )
    parser.add_argument("--seed", type=int, default=None, help="default: SEEDS per task")
    parser.add_argument("--max-steps", type=int, default=30)
    parser.add_argument("--fps", type=float, default=10.0)
    parser.add_argument("--width", type=int, default=400)
    parser.add_argument("--height", type=int, default=300)
    args = parser.parse_args(argv)
    unknown = sorted(set(args.envs or ()) - set(ENV_IDS))
    if unknown:
        parser.error(f"--envs: unknown {unknown}; registered: {list(ENV_IDS)}")
    replay: dict[str, Any] = {}
    if args.actions_from is not None:
        try:
            rollout = json.loads(Path(args.actions_from).read_text())
            episode = rollout["episodes"][0]
            replay = {
                "actions": episode["actions"],
                "policy": rollout["agent"],
                "seed": episode["seed"],
            }
        except (OSError, ValueError, KeyError, IndexError, TypeError) as error:
            parser.error(f"--actions-from: not a rollout JSON with episodes ({error})")
        if args.envs != [rollout["env_id"]]:
            parser.error(f"--actions-from: give --envs {rollout['env_id']} (the rollout's env)")
    for env_id in args.envs or ENV_IDS:
        name = env_id.split("/")[1].split("-")[0]
        report = render_gif(
            env_id,
            Path(args.out) / f"{name}.gif",
            seed=replay.get("seed", args.seed),
            actions=replay.get("actions"),
            policy=replay.get("policy", "greedy"),
            max_steps=args.max_steps,
            fps=args.fps,
            width=args.width,
            height=args.height,
        )
        verdict = "success" if report.success else "not solved"
        print(
            f"{name} (seed {report.seed}): {verdict} in {report.n_steps} steps, "
            f"{report.n_frames} frames, {report.n_bytes / 1e6:.2f} MB -> {report.path}"
        )


if __name__ == "__main__":
    main()
