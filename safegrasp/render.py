"""Episode videos: headless frames from the env's rgb_array render, annotated.

Each frame carries the step, the phase, the cost so far and success; the
file is a GIF (or MP4 when imageio's ffmpeg plugin is installed). Without a
run, the scripted controller acts (``policy="scripted"``) or a random one.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from PIL import Image, ImageDraw

from safegrasp.checkpoint import write_bytes
from safegrasp.envs import task_of
from safegrasp.envs.make import make_env
from safegrasp.envs.scripted import ScriptedGrasp
from safegrasp.evaluate import deployed, load_policy, policy_action


def annotate(frame: np.ndarray, text: str) -> np.ndarray:
    """``frame`` (H, W, 3 uint8) with ``text`` written in its top-left corner."""
    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img)
    draw.rectangle((0, 0, img.width, 14 * (text.count("\n") + 1) + 4), fill=(0, 0, 0))
    draw.multiline_text((4, 2), text, fill=(255, 255, 255))
    return np.asarray(img)


def record(
    run_dir: Path | None,
    object_name: str,
    episodes: int,
    seed: int,
    policy: str = "scripted",
    env_id: str = "safegrasp/PandaLift-v0",
    frame_skip: int = 2,
    stochastic: bool = False,
) -> tuple[list[np.ndarray], list[dict]]:
    """Frames of ``episodes`` seeded episodes and one summary dict per episode.

    ``stochastic``: a run's policy samples its actions (from a generator seeded
    with ``seed``) instead of acting on its mean."""

    if run_dir is not None:
        actor, cfg = load_policy(Path(run_dir))
        env = make_env(deployed(cfg), render_mode="rgb_array", object=object_name)
        label = f"{cfg.algo} policy" + (" (sampled)" if stochastic else "")
        gen = torch.Generator().manual_seed(seed) if stochastic else None

        def act(obs):
            return policy_action(actor, obs, gen)
    else:
        env = gym.make(env_id, object=object_name, obs_mode="full", render_mode="rgb_array")
        if policy not in ("scripted", "random"):
            raise ValueError(f"policy={policy!r}; allowed without a run: 'scripted', 'random'")
        scripted = ScriptedGrasp("full", task_of(env_id))
        label = f"{policy} policy"

        def act(obs):
            return scripted(obs) if policy == "scripted" else env.action_space.sample()

    frames, summaries = [], []
    try:
        for ep in range(episodes):
            obs, info = env.reset(seed=seed + ep)
            env.action_space.seed(seed + ep)
            if run_dir is None:
                scripted.reset()
            cost, ret, t, done = 0.0, 0.0, 0, False
            while not done:
                obs, reward, term, trunc, info = env.step(act(obs))
                cost += info["cost"]
                ret += float(reward)
                t += 1
                done = term or trunc
                if t % frame_skip == 0 or done:
                    text = (
                        f"{object_name} | {label} | episode {ep}\nstep {t} | phase {info['phase']}"
                        f" | cost {cost:.0f} | success {bool(info['is_success'])}"
                    )
                    frames.append(annotate(env.render(), text))
            summaries.append(
                {
                    "episode": ep,
                    "steps": t,
                    "cost": cost,
                    "return": ret,
                    "success": bool(info["is_success"]),
                }
            )
    finally:
        env.close()
    return frames, summaries


def save_video(frames: list[np.ndarray], out: Path, fps: int = 12) -> Path:
    """Write ``frames`` as a GIF or MP4 (by ``out``'s suffix), atomically."""
    import imageio.v3 as iio

    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"video file {out} must end in .gif or .mp4")
    if not frames:
        raise ValueError("no frames to write")
    if suffix == ".gif":
        data = iio.imwrite(
            "<bytes>", np.stack(frames), extension=".gif", duration=1000 / fps, loop=0
        )
    else:
        try:
            data = iio.imwrite("<bytes>", np.stack(frames), extension=".mp4", fps=fps)
        except Exception as exc:
            raise ValueError(
                f"cannot write MP4 ({exc}); install imageio[ffmpeg] or use .gif"
            ) from None
    write_bytes(out, data)
    return out
