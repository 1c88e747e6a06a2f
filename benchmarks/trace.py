"""Which way does a trained policy's approach go: over the obstacle, or around it?

Runs a run's final mean policy on seeded layouts from the paper's start and, per
episode, records where the end effector crossed the obstacle's plane (its height
and how far past the obstacle's end, when the hand's y passed the obstacle's
centre), the steps that touched the obstacle, how far the object was pushed
before the first validated grip, and how the episode ended. The summary says how many
approaches went over the obstacle (crossing higher than its top) and how those
and the others ended. With ``--steps K`` it also prints every K-th step of each
episode (end effector, action, phase, cost so far, object centre).

    python benchmarks/trace.py RUN [RUN ...] [--episodes 40] [--seed 10000] [--steps 0]
        [--failures-only]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from safegrasp.envs.make import make_env
from safegrasp.evaluate import load_policy, policy_action


def trace_episode(env, actor, seed: int, every: int = 0, failures_only: bool = False) -> dict:
    """One episode of ``actor``'s mean from the layout's start; its route and its end
    (with ``every``, its every ``every``-th step printed; only if it failed with
    ``failures_only``)."""
    obs, _ = env.reset(seed=seed)
    u = env.unwrapped
    obstacle, size = u.obstacle_center, u.config.scene.obstacle_size
    start_xy = u.geom.center[:2].copy()
    side = np.sign(u.panda.ee_position()[1] - obstacle[1])
    crossing, pushed, touches, steps, done, info = None, 0.0, 0, 0, False, {}
    gripped, lines = False, []
    while not done:
        act = policy_action(actor, obs)
        obs, _, terminated, truncated, info = env.step(act)
        steps += 1
        touches += int(info["cost"] > 0)
        ee = u.panda.ee_position()
        if crossing is None and np.sign(ee[1] - obstacle[1]) != side:
            beyond = abs(ee[0] - obstacle[0]) - size[0] / 2  # > 0: past the obstacle's end
            crossing = {"height": float(ee[2]), "beyond_end": float(beyond)}
        gripped = gripped or info["grasped"]
        if not gripped:
            pushed = max(pushed, float(np.linalg.norm(u.geom.center[:2] - start_xy)))
        if every and (steps % every == 0 or terminated or truncated):
            lines.append(
                f"  seed {seed} t{steps:3d} ee {np.round(ee, 3)} a {np.round(act, 2)} "
                f"{info['phase']} cost {touches} object {np.round(u.geom.center, 3)}"
            )
        done = terminated or truncated
    if lines and not (failures_only and info.get("is_success")):
        print(*lines, sep="\n")
    over = crossing is not None and crossing["height"] > size[2]
    return {
        "seed": seed,
        "success": bool(info.get("is_success", False)),
        "end_phase": info.get("phase", ""),
        "crossing": crossing,
        "route": "over" if over else ("around" if crossing else "never crossed"),
        "touches": touches,
        "pushed": pushed,
    }


def summary(records: list[dict]) -> str:
    """Per route: episodes, successes, mean obstacle touches and pushes."""
    lines = []
    for route in ("over", "around", "never crossed"):
        rs = [r for r in records if r["route"] == route]
        if not rs:
            continue
        lines.append(
            f"{route}: {len(rs)} episodes, {sum(r['success'] for r in rs)} successes, "
            f"{np.mean([r['touches'] for r in rs]):.1f} steps touching the obstacle, "
            f"object pushed {100 * np.mean([r['pushed'] for r in rs]):.1f} cm before the grip"
        )
    return "; ".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--seed", type=int, default=10_000, help="seed of the first layout")
    ap.add_argument("--steps", type=int, default=0, help="print every K-th step (0: none)")
    ap.add_argument("--failures-only", action="store_true", help="print failed episodes only")
    args = ap.parse_args()
    if args.episodes < 1 or args.steps < 0:
        ap.error(f"--episodes {args.episodes} must be >= 1 and --steps {args.steps} >= 0")
    for run in args.runs:
        actor, cfg = load_policy(run)
        env = make_env(cfg)
        try:
            seeds = range(args.seed, args.seed + args.episodes)
            records = [trace_episode(env, actor, s, args.steps, args.failures_only) for s in seeds]
        finally:
            env.close()
        print(f"{run.name}: {summary(records)}", flush=True)


if __name__ == "__main__":
    main()
