"""Zero-shot transfer: trained runs on the paper's five objects and the held-out ones.

Trains (or reuses) ``--out/<algo>-s<seed>`` for seeds F..F+N-1 with Lift's recipe
(or ``--config FILE``), evaluates each run's mean policy on ``--episodes`` seeded
layouts of every object (as ``safegrasp eval RUN --objects all held_out``; an
evaluation already on file is read back, not run again), and prints, pooled over the
runs: success with its 95% Wilson interval, the mean episode cost and the mean
completion time per object, the paper's Figure 3 beside the paper's objects, and
each run's own success. The household objects of ``safegrasp.sim.HELD_OUT`` are
reported apart: nothing trained or tuned on them. ``--figure PNG`` draws Figure 3.

    python benchmarks/transfer.py --first-seed 300 --seeds 5 --episodes 100 --out runs/bench/lift
        [--config FILE] [--algo cppo] [--figure fig3.png] [--runs RUN ...]   (existing runs instead)
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from safegrasp.config import TrainConfig, read_table
from safegrasp.evaluate import PAPER_TRANSFER, evaluate, evaluated_records
from safegrasp.metrics import fmt, summarize
from safegrasp.report.compare import ensure_run
from safegrasp.report.figures import transfer_figure
from safegrasp.sim import HELD_OUT, OBJECT_NAMES


def table(runs: list[Path], names: tuple[str, ...]) -> tuple[list[str], dict[str, dict]]:
    """The pooled rows of ``names``, and their metrics."""
    per_run = {run: {} for run in runs}
    for run in runs:
        for r in evaluated_records(run):
            per_run[run].setdefault(r["object"], []).append(r)
    pooled = {name: [r for run in runs for r in per_run[run].get(name, [])] for name in names}
    metrics = {name: summarize(rs) for name, rs in pooled.items() if rs}
    lines = [
        "| object | success (95% CI) | paper | per run | mean episode cost | mean completion (s) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, m in metrics.items():
        lo, hi = m["success_ci95"]
        each = ", ".join(
            f"{summarize(per_run[run][name])['success_rate']:.0%}"
            for run in runs
            if name in per_run[run]
        )
        paper = PAPER_TRANSFER.get(name)
        lines.append(
            f"| {name} | {m['success_rate']:.1%} [{lo:.0%}, {hi:.0%}] | "
            f"{f'{paper:.0%}' if paper else '-'} | {each} | {fmt(m['mean_episode_cost'])} | "
            f"{fmt(m['mean_seconds'])} |"
        )
    return lines, metrics


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", nargs="*", default=[], help="evaluate these run directories")
    parser.add_argument("--first-seed", type=int, default=300)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--algo", default="cppo")
    parser.add_argument("--config", default="", help="a TrainConfig file (default: the recipe)")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", default="runs/transfer")
    parser.add_argument("--figure", default="", help="write Figure 3 here (PNG)")
    args = parser.parse_args()
    objects = [*OBJECT_NAMES, *HELD_OUT]
    if args.runs:  # read back what is on file, evaluate the rest
        runs = [Path(r) for r in args.runs]
        for run in runs:
            evaluate(run, objects, args.episodes)
    else:
        base = TrainConfig.from_dict(read_table(Path(args.config)) if args.config else {})
        runs = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            cfg = replace(
                base, algo=args.algo, seed=seed, run_dir=f"{args.out}/{args.algo}-s{seed}"
            )
            runs.append(ensure_run(cfg, objects, args.episodes, eval_seed=10_000, progress=False))
    print(f"{len(runs)} runs, {args.episodes} layouts per object and run (seeds 10000..)\n")
    paper, paper_metrics = table(runs, OBJECT_NAMES)
    held, _ = table(runs, HELD_OUT)
    print("The paper's objects (none trained on by the default recipe, which draws random ones):\n")
    print("\n".join(paper))
    print("\nHeld-out household objects (never trained or tuned on):\n")
    print("\n".join(held))
    if args.figure:
        title = f"Figure 3: zero-shot transfer, {len(runs)} runs pooled"
        print(
            f"\nwritten: {transfer_figure(paper_metrics, PAPER_TRANSFER, Path(args.figure), title)}"
        )


if __name__ == "__main__":
    main()
