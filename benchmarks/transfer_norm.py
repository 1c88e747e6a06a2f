"""Zero-shot transfer with the run's normaliser, and with its constant entries centred only.

An observation entry that never varied in training (on Lift with the full
observation: the training object's three sizes) ends with a running variance
of about 1e-9, so the normaliser divides any other object's size by a standard
deviation of about 1e-4: a tea box 2 cm longer than the cube arrives hundreds
of deviations off, clipped to +10, in an input the policy only ever saw at 0.
This evaluates each run's final mean policy on every object twice: with the
normaliser as saved, and as ``safegrasp eval --centre-constant`` does, each
entry whose training standard deviation is below 1e-3 only centred
(:meth:`safegrasp.algos.RunningNormalizer.centre_constant`). It prints a table
per run, then the episodes of all runs pooled per object (the paper's Figure 3
pools 40 attempts per object); ``--out`` writes every episode's record, and
``--figure`` the pooled centred success as the report's Figure 3 (beside the
paper's). Nothing is written to the run directories.

    python benchmarks/transfer_norm.py RUN [RUN ...] [--episodes 40] [--out FILE.json]
        [--figure FILE.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from safegrasp.checkpoint import write_json
from safegrasp.evaluate import PAPER_TRANSFER, load_policy, run_episodes
from safegrasp.metrics import summarize
from safegrasp.report.figures import transfer_figure
from safegrasp.sim import OBJECT_NAMES
from safegrasp.train import load_config

MODES = {"as saved": False, "centred": True}
"""Column name: ``load_policy``'s ``centre_constant``."""


def cell(records: list[dict]) -> str:
    m = summarize(records)
    lo, hi = m["success_ci95"]
    return f"{m['success_rate']:.0%} [{lo:.0%}, {hi:.0%}], cost {m['mean_episode_cost']:.2f}"


def table(title: str, records: dict[str, dict[str, list[dict]]], paper: bool = False) -> str:
    """A Markdown table: one row per object, one column per mode (and the paper's)."""
    head = "| object | as saved | constant entries centred |" + (" paper |" if paper else "")
    lines = [title, "", head, "| --- | --- | --- |" + (" --- |" if paper else "")]
    for name in OBJECT_NAMES:
        row = f"| {name} | {cell(records['as saved'][name])} | {cell(records['centred'][name])} |"
        lines.append(row + (f" {PAPER_TRANSFER[name]:.0%} |" if paper else ""))
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--seed", type=int, default=10_000, help="seed of the first layout")
    ap.add_argument("--out", type=Path, help="a JSON file for every episode's record")
    ap.add_argument("--figure", type=Path, help="a PNG of the pooled centred success")
    args = ap.parse_args()
    if args.episodes < 1:
        ap.error(f"--episodes={args.episodes} must be >= 1")
    per_run: dict[str, dict] = {}
    for run in dict.fromkeys(args.runs):  # each run once
        records: dict[str, dict[str, list[dict]]] = {}
        for mode, centre in MODES.items():
            actor, cfg = load_policy(run, centre_constant=centre)
            if actor.normalizer is None:
                break
            if not centre:
                entries = actor.normalizer.constant_entries()
            records[mode] = {
                name: run_episodes(actor, cfg, name, args.episodes, args.seed)
                for name in OBJECT_NAMES
            }
        if not records:
            print(f"{run}: no normaliser, nothing to compare")
            continue
        per_run[str(run)] = records
        title = (
            f"{run}: {args.episodes} episodes per object from seed {args.seed}, mean policy; "
            f"entries centred: {entries}"
        )
        print("\n" + table(title, records), flush=True)
    pooled = {
        mode: {
            name: [r for runs in per_run.values() for r in runs[mode][name]]
            for name in OBJECT_NAMES
        }
        for mode in MODES
    }
    if len(per_run) > 1:
        title = (
            f"All {len(per_run)} runs pooled: {len(per_run) * args.episodes} episodes per object"
        )
        print("\n" + table(title, pooled, paper=True))
    if args.out:
        write_json(args.out, {"episodes": args.episodes, "seed": args.seed, "runs": per_run})
    if args.figure and per_run:
        algos = sorted({load_config(Path(run)).algo for run in per_run})
        title = (
            f"Zero-shot transfer, {'/'.join(algos)}, {len(per_run)} runs pooled "
            f"({len(per_run) * args.episodes} episodes per object), constant entries centred"
        )
        summary = {name: summarize(rs) for name, rs in pooled["centred"].items()}
        transfer_figure(summary, PAPER_TRANSFER, args.figure, title)


if __name__ == "__main__":
    main()
