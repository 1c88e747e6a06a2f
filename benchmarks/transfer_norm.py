"""Zero-shot transfer with the run's normaliser, and with its constant entries centred only.

An observation entry that never varied in training (on Lift with the full
observation: the training object's three sizes) ends with a running variance
of about 1e-9, so the normaliser divides any other object's size by a standard
deviation of a few micrometres: a tea box 2 cm longer than the cube arrives as
+800, clipped to +10, in an input the policy only ever saw at 0. This
evaluates a run's final mean policy on every object twice: with the
normaliser as saved, and with each entry whose training standard deviation is
below ``--min-std`` only centred (its scale set to 1, so the training object
still sees about 0). Nothing in the package changes; the second column is
what a normaliser with a floor on its scale would give at evaluation.

    python benchmarks/transfer_norm.py RUN [RUN ...] [--episodes 40] [--min-std 1e-3]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from safegrasp.evaluate import load_policy, run_episodes
from safegrasp.metrics import summarize
from safegrasp.sim import OBJECT_NAMES


def centre_constant_entries(norm, min_std: float) -> list[int]:
    """Give each entry of ``norm`` whose standard deviation is below ``min_std`` a scale of
    1 (``var + eps == 1``); the entries changed."""
    entries = [int(i) for i in np.flatnonzero(np.sqrt(norm.var + norm.eps) < min_std)]
    norm.var[entries] = 1.0 - norm.eps
    return entries


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--seed", type=int, default=10_000, help="seed of the first layout")
    ap.add_argument("--min-std", type=float, default=1e-3, help="below it an entry is centred only")
    args = ap.parse_args()
    if args.episodes < 1 or args.min_std <= 0:
        ap.error("--episodes must be >= 1 and --min-std > 0")
    for run in args.runs:
        actor, cfg = load_policy(run)
        if actor.normalizer is None:
            print(f"{run}: no normaliser, nothing to compare")
            continue
        rows = {}
        for mode in ("as saved", "centred"):
            if mode == "centred":
                entries = centre_constant_entries(actor.normalizer, args.min_std)
            for name in OBJECT_NAMES:
                m = summarize(run_episodes(actor, cfg, name, args.episodes, args.seed))
                lo, hi = m["success_ci95"]
                rows.setdefault(name, []).append(
                    f"{m['success_rate']:.0%} [{lo:.0%}, {hi:.0%}], cost {m['mean_episode_cost']:.2f}"
                )
        print(f"\n{run}: {args.episodes} episodes per object from seed {args.seed}, mean policy;")
        print(f"entries centred only (training std < {args.min_std:g}): {entries}\n")
        print("| object | as saved | constant entries centred |\n| --- | --- | --- |")
        for name, (saved, centred) in rows.items():
            print(f"| {name} | {saved} | {centred} |")


if __name__ == "__main__":
    main()
