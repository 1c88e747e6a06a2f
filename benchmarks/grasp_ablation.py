"""Grasp Mechanics ablation: the scripted controller with all processes on, and each off.

For every catalogue object, ``--episodes`` seeded attempts (seeds 0..N-1) on
``safegrasp/PandaLift-v0``; prints a Markdown table of success rate and mean
completion steps (successful episodes). Geometry off also switches off
orientation and targeting, which read the geometry.

    python benchmarks/grasp_ablation.py [--episodes 40] [--env safegrasp/PandaLift-v0]
"""

from __future__ import annotations

import argparse
import time

from safegrasp.envs.scripted import run_scripted
from safegrasp.grasp import PROCESSES
from safegrasp.sim import OBJECT_NAMES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--env", default="safegrasp/PandaLift-v0")
    args = parser.parse_args()

    variants = [("all on", PROCESSES)] + [
        (f"no {p}", tuple(q for q in PROCESSES if q != p)) for p in PROCESSES
    ]
    t0 = time.perf_counter()
    header = "| variant | " + " | ".join(OBJECT_NAMES) + " |"
    print(
        f"{args.env}, scripted controller, {args.episodes} seeded attempts per cell: "
        "success rate (mean steps of successes)\n"
    )
    print(header)
    print("|" + " --- |" * (len(OBJECT_NAMES) + 1))
    for label, processes in variants:
        cells = []
        for name in OBJECT_NAMES:
            r = run_scripted(args.env, name, args.episodes, seed=0, grasp_mechanics=processes)
            cells.append(f"{r['success_rate']:.0%} ({r['mean_steps']:.0f})")
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
