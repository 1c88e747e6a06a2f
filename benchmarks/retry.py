"""Does the coordinator's retry of a stalled approach rescue a trained policy?

Evaluates each run's final mean policy on its training object twice, on the same
seeded episodes: in the env it was trained in, and with the env's
``retry_stall`` set to ``--stall`` steps (``EnvConfig.retry_stall``: an approach
stalled low beside the object is given up, the hand backs off above the grasp
point and the policy tries again). Prints success (95% CI), mean episode cost,
retries per episode, mean completion time (simulated seconds, the back-offs
included) and how the failures ended (the phase that timed out, or the fault) for both.

    python benchmarks/retry.py RUN [RUN ...] [--stall 15] [--episodes 40] [--out FILE.json]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from safegrasp.checkpoint import write_json
from safegrasp.evaluate import deployed, load_policy, run_episodes
from safegrasp.metrics import failure_text, summarize


def evaluate_both(run: Path, stall: int, episodes: int, seed: int = 10_000) -> dict:
    """Metrics of ``run``'s mean policy as trained and with ``retry_stall = stall``."""
    actor, cfg = load_policy(run)
    out = {}
    for name, k in (("as_trained", cfg.env.retry_stall), ("retry", stall)):
        records = run_episodes(actor, deployed(cfg, k), cfg.env.object, episodes, seed)
        out[name] = {"retry_stall": k, **summarize(records)}
    return out


def row(run: Path, name: str, m: dict) -> str:
    lo, hi = m["success_ci95"]
    return (
        f"| {run.name} | {m['retry_stall']} | {m['success_rate']:.0%} [{lo:.0%}, {hi:.0%}] | "
        f"{m['mean_episode_cost']:.2f} | {m['retries_per_episode']:.2f} | "
        f"{m['mean_seconds'] or float('nan'):.2f} | {failure_text(m['failures'])} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--stall", type=int, default=15, help="retry_stall steps to evaluate with")
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--out", type=Path, default=None, help="also write the metrics as JSON")
    args = ap.parse_args()
    lines = [
        "| run | retry_stall | eval success (95% CI) | eval mean cost | retries / episode | "
        "completion time of the successes, s | failures |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    results = {}
    for run in args.runs:
        results[str(run)] = evaluate_both(run, args.stall, args.episodes)
        lines += [row(run, name, m) for name, m in results[str(run)].items()]
        print(lines[-2], lines[-1], sep="\n", flush=True)
    print("\n".join(lines))
    if args.out:
        write_json(args.out, results)


if __name__ == "__main__":
    main()
