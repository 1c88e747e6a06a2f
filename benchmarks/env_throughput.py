"""Environment throughput, as ratios measured in one run (medians of repeats).

Measures, with random actions:
  * ours: ``safegrasp/PandaLift-v0`` steps/s (resets included when an episode ends);
  * panda-gym's ``PandaPickAndPlace-v3`` if it is installed (bench-only: ``make bench``
    installs it; it is no dependency of safegrasp), normalised to the same control period;
  * bare physics: the same scene's ``stepSimulation`` calls alone (no IK, no queries, arm at rest);
  * the share of our step time spent in the physics substeps while the arm moves.
Then prints ours / panda-gym and ours / bare physics.

    python benchmarks/env_throughput.py [--steps 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import safegrasp  # noqa: F401  (registers the ids)


def steps_per_second(env: gym.Env, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    low, high = env.action_space.low, env.action_space.high
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(rng.uniform(low, high).astype(np.float32))
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def physics_share(steps: int, seed: int) -> float:
    """Fraction of our env's step time spent inside the physics substeps (random actions)."""
    env = gym.make("safegrasp/PandaLift-v0")
    world = env.unwrapped.world
    spent = [0.0]
    inner = world.step

    def timed_step(after_substep=None):
        t = time.perf_counter()
        inner(after_substep)
        spent[0] += time.perf_counter() - t

    world.step = timed_step
    total = steps / steps_per_second(env, steps, seed)
    env.close()
    return spent[0] / total


def bare_physics(steps: int, seed: int) -> float:
    """Env steps/s if an env step were only its physics substeps, same scene."""
    env = gym.make("safegrasp/PandaLift-v0").unwrapped
    env.reset(seed=seed)
    world = env.world
    t0 = time.perf_counter()
    for _ in range(steps):
        world.step()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    ours_env = gym.make("safegrasp/PandaLift-v0")
    period = ours_env.unwrapped.config.physics.control_period
    try:
        import panda_gym  # noqa: F401

        pg_env = gym.make("PandaPickAndPlace-v3")
        sim = pg_env.unwrapped.sim
        pg_period = sim.timestep * sim.n_substeps
    except ImportError:
        pg_env, pg_period = None, None

    ours, bare, pg, share = [], [], [], []
    for r in range(args.repeats):  # interleaved, so drifts in machine load hit all alike
        ours.append(steps_per_second(ours_env, args.steps, r))
        bare.append(bare_physics(args.steps, r))
        share.append(physics_share(args.steps, r))
        if pg_env is not None:
            pg.append(steps_per_second(pg_env, args.steps, r))

    med = statistics.median
    print(f"control period: ours {period * 1000:.1f} ms", end="")
    print(f", panda-gym {pg_period * 1000:.1f} ms" if pg_period else "")
    print(
        f"ours (PandaLift-v0)      {med(ours):8.0f} steps/s  (repeats: {[round(x) for x in ours]})"
    )
    print(f"bare physics, same scene {med(bare):8.0f} steps/s  (arm at rest: no IK, no queries)")
    print(f"physics share of our step time (arm moving, cost checks included): {med(share):.0%}")
    print(
        f"ratio ours / bare physics: {med(ours) / med(bare):.2f}  (slowdown {med(bare) / med(ours):.2f}x)"
    )
    if pg:
        # Compare simulated seconds per wall second, so a different period is fair.
        pg_same = med(pg) * pg_period / period
        print(
            f"panda-gym PickAndPlace-v3 {med(pg):7.0f} steps/s "
            f"({pg_same:.0f} at our control period)"
        )
        print(f"ratio ours / panda-gym (same control period): {med(ours) / pg_same:.2f}")
    else:
        print("panda-gym is not installed: `pip install panda-gym` to compare (bench only)")


if __name__ == "__main__":
    main()
