"""Flat against hierarchical cPPO on Lift and Place (issue 6's comparison).

Both use the full observation (which holds the coordinator's phase) with
running normalisation; "flat" is one network on the paper's summed reward,
"hierarchical" one network per phase, each paid its phase's reward terms.
Trains (or reuses, or resumes) ``--out/<task>-<policy>-s<seed>``, evaluates
the policy on the training object (on its mean, then with its noise), and
prints per task and policy: environment steps until training success first
averages >= 90% over 5 epochs, final training success (last 10 epochs),
evaluation success, mean episode cost (evaluation, mean policy) and retries
per episode.

    python benchmarks/hierarchy.py [--tasks lift place] [--seeds 3] [--steps 200000]
        [--config FILE]   (base TrainConfig, e.g. configs/lift_curriculum.toml; the task,
                           policy, seed, budget, full observation and normalisation are set here)
        [--lift-config FILE] [--place-config FILE]   (per task, instead of --config)
        [--reuse FILE]    (hierarchical Place starts from the same seed's run of FILE,
                           <out>/pick-<policy>-s<seed>, trained first if missing, its
                           approach and grasp frozen: TrainConfig.init_from, freeze_reused)
        [--reuse-policy flat|hierarchical]   (that pick run's policy; default hierarchical)
        [--pick-dir DIR]  (where those pick runs are; default --out)

Session 13's table (docs/results.md, "Per-phase advantages by default"), Place on the
hierarchical picks, and its last row (the cloning kept on):

    python benchmarks/hierarchy.py --lift-config configs/lift_hold.toml \
        --place-config configs/place_demos.toml --reuse configs/pick_place.toml \
        --out runs/s13/bench
    python benchmarks/hierarchy.py --tasks place --policies hierarchical \
        --place-config configs/place_dapg.toml --reuse configs/pick_place.toml \
        --out runs/s13/bench-dapg

(session 9's, "Place by frozen skill reuse", was ``--place-config
configs/place_reuse.toml``, with and without ``--reuse-policy flat``; its
hierarchical runs used the batch-wide standardisation, the default until session 13).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from safegrasp.evaluate import load_policy, run_episodes
from safegrasp.logger import read_csv
from safegrasp.metrics import fmt, summarize
from safegrasp.report.compare import ensure_run
from safegrasp.train import TrainConfig

ENV_OF = {"lift": "safegrasp/PandaLift-v0", "place": "safegrasp/PandaPlace-v0"}
WINDOW = 5


def steps_to(rows: list[dict], level: float = 0.9, window: int = WINDOW) -> int | None:
    """Environment steps at the end of the first ``window`` epochs whose mean training
    success is >= ``level``; None if never."""
    success = np.nan_to_num([r["SuccessRate"] for r in rows])
    for i in range(window - 1, len(rows)):
        if success[i - window + 1 : i + 1].mean() >= level:
            return int(rows[i]["TotalEnvInteracts"])
    return None


def config(base: TrainConfig, task: str, policy: str, seed: int, steps: int, out: Path):
    """The run of ``task`` / ``policy`` / ``seed`` on ``base``, in ``out`` (``task``
    "pick": the reuse source, on ``base``'s own env)."""
    return replace(
        base,
        env=ENV_OF.get(task, base.env),
        obs_mode="full",
        normalize_obs=True,
        policy=policy,
        seed=seed,
        epochs=steps // 1000,
        run_dir=str(out / f"{task}-{policy}-s{seed}"),
    )


def run_one(
    bases: dict[str, TrainConfig],
    task: str,
    policy: str,
    seed: int,
    steps: int,
    out: Path,
    episodes: int,
    reuse: str = "",
    pick_dir: Path | None = None,
) -> dict:
    """One run's row; ``reuse`` (flat or hierarchical), for hierarchical Place: start
    from the same seed's pick run of that policy (``bases["pick"]``, in ``pick_dir``,
    default ``out``), frozen."""
    picks = pick_dir or out
    cfg = config(bases[task], task, policy, seed, steps, picks if task == "pick" else out)
    if reuse and task == "place" and policy == "hierarchical":
        pick = config(bases["pick"], "pick", reuse, seed, steps, picks)
        source = ensure_run(pick, [pick.object], episodes, eval_seed=10_000, progress=False)
        cfg = replace(
            cfg,
            init_from=str(source),
            freeze_reused=True,
            run_dir=str(out / f"place-hierarchical-on-{reuse}-pick-s{seed}"),
        )
    run = ensure_run(cfg, [cfg.object], episodes, eval_seed=10_000, progress=False)
    rows = read_csv(run / "progress.csv")
    ev = json.loads((run / "eval.json").read_text())["objects"][cfg.object]
    actor, _ = load_policy(run)  # the same episodes, acting with the policy's noise
    noisy = summarize(run_episodes(actor, cfg, cfg.object, episodes, 10_000, stochastic=True))
    return {
        "steps_to_90": steps_to(rows),
        "train_success": float(np.nanmean([r["SuccessRate"] for r in rows[-10:]])),
        "eval_success": ev["success_rate"],
        "eval_ci": ev["success_ci95"],
        "eval_noisy_success": noisy["success_rate"],
        "eval_cost": ev["mean_episode_cost"],
        "train_cost": float(np.nanmean([r["AverageEpCost"] for r in rows[-10:]])),
        "retries": ev["retries_per_episode"],
    }


def table(results: dict) -> str:
    lines = [
        "| task | policy | seeds reaching 90% (median steps) | train success, last 10 | "
        "eval success, mean policy (per seed) | eval success, with noise | eval cost | "
        "train cost, last 10 | retries / episode |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (task, policy), runs in results.items():
        reached = [r["steps_to_90"] for r in runs if r["steps_to_90"] is not None]
        med = f"{np.median(reached) / 1000:.0f}k" if reached else "-"

        def ms(key, runs=runs):
            xs = np.array([r[key] for r in runs], dtype=float)
            return f"{np.nanmean(xs):.2f} +- {np.nanstd(xs):.2f}"

        per_seed = ", ".join(f"{r['eval_success']:.0%}" for r in runs)
        lines.append(
            f"| {task} | {policy} | {len(reached)}/{len(runs)} ({med}) | {ms('train_success')} | "
            f"{ms('eval_success')} ({per_seed}) | {ms('eval_noisy_success')} | "
            f"{ms('eval_cost')} | {ms('train_cost')} | "
            f"{fmt(float(np.mean([r['retries'] for r in runs])))} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=["lift", "place"], choices=sorted(ENV_OF))
    ap.add_argument("--policies", nargs="+", default=["flat", "hierarchical"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument(
        "--start-seed", type=int, default=0, help="first seed (to split seeds over processes)"
    )
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--episodes", type=int, default=40, help="evaluation episodes per run")
    ap.add_argument("--out", type=Path, default=Path("runs/hierarchy"))
    ap.add_argument("--config", default="", help="base TrainConfig file (default: paper's)")
    ap.add_argument("--lift-config", default="", help="Lift's TrainConfig file (default: --config)")
    ap.add_argument("--place-config", default="", help="Place's (default: --config)")
    ap.add_argument("--reuse", default="", help="hierarchical Place reuses this config's pick")
    ap.add_argument(
        "--pick-dir",
        type=Path,
        default=None,
        help="where the reused pick runs are (trained there if missing; default: --out)",
    )
    ap.add_argument(
        "--reuse-policy",
        default="hierarchical",
        choices=["flat", "hierarchical"],
        help="the pick runs' policy (a flat one starts each of the phases it covers)",
    )
    args = ap.parse_args()

    def load(path: str) -> TrainConfig:
        return TrainConfig.from_file(path) if path else TrainConfig()

    bases = {"lift": load(args.lift_config or args.config)}
    bases["place"] = load(args.place_config or args.config)
    if args.reuse:
        bases["pick"] = load(args.reuse)
    runs = [(task, policy) for task in args.tasks for policy in args.policies]
    reuse = args.reuse_policy if args.reuse else ""
    if reuse and ("place", "hierarchical") in runs:  # the source's own row first
        runs.insert(runs.index(("place", "hierarchical")), ("pick", reuse))
    results = {}
    for task, policy in runs:
        reused = reuse and task == "place" and policy == "hierarchical"
        label = f"{policy}, {reuse} pick reused, frozen" if reused else policy
        results[task, label] = [
            run_one(
                bases, task, policy, s, args.steps, args.out, args.episodes, reuse, args.pick_dir
            )
            for s in range(args.start_seed, args.start_seed + args.seeds)
        ]
        print(f"{task} {label}: {json.dumps(results[task, label])}", flush=True)
    text = table(results)
    print(text)
    if args.start_seed == 0:  # the table of a partial process is printed only
        (args.out / "hierarchy.md").write_text(text + "\n")


if __name__ == "__main__":
    main()
