"""``safegrasp compare``: train what is missing, evaluate, and write the report.

Runs live in ``out/<algo>-s<seed>``. A run with ``final.pt`` is reused (if it was
trained with the same config; otherwise an error names the difference); one
with only a checkpoint is resumed; an evaluated run (``eval.json`` with the
requested episodes) is not evaluated again.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from safegrasp.checkpoint import load_checkpoint
from safegrasp.evaluate import evaluate
from safegrasp.report.report import write_report
from safegrasp.train import CHECKPOINT, FINAL, TrainConfig, check_same_run, train


def ensure_run(
    cfg: TrainConfig,
    objects: list[str],
    episodes: int,
    eval_seed: int,
    progress: bool = True,
    centre_constant: bool = False,
) -> Path:
    """Train (or resume) and evaluate ``cfg`` unless that is already done; return its directory.
    ``centre_constant``: evaluate with the normaliser's constant entries centred only."""
    run = cfg.path
    if (run / FINAL).is_file():
        check_same_run(cfg, load_checkpoint(run / FINAL)["config"], run, finished=True)
    else:
        train(cfg, resume=(run / CHECKPOINT).is_file(), progress=progress)
    done = run / "eval.json"
    if done.is_file():
        prior = json.loads(done.read_text())
        if (
            prior.get("episodes") == episodes
            and set(prior.get("objects", {})) >= set(objects)
            and prior.get("seed") == eval_seed
            and prior.get("policy") == "mean"
            and prior.get("retry_stall", cfg.retry_stall) == cfg.retry_stall  # env as trained
            and prior.get("centre_constant", False) == centre_constant
        ):
            return run
    evaluate(run, objects, episodes, eval_seed, centre_constant=centre_constant)
    return run


def compare(
    algos: list[str],
    seeds: int,
    steps: int,
    out: Path,
    objects: list[str],
    episodes: int = 40,
    eval_seed: int = 10_000,
    base: TrainConfig | None = None,
    progress: bool = True,
    centre_constant: bool = False,
) -> Path:
    """Every ``algo`` x seeds 0..seeds-1 at ``steps`` environment steps; returns report.md.
    ``centre_constant``: as :func:`ensure_run`'s."""
    base = base or TrainConfig()
    epochs = max(1, steps // base.steps_per_epoch)
    runs: dict[str, list[Path]] = {}
    for algo in algos:
        for seed in range(seeds):
            cfg = replace(
                base,
                algo=algo,
                seed=seed,
                epochs=epochs,
                run_dir=str(Path(out) / f"{algo}-s{seed}"),
            )
            runs.setdefault(algo, []).append(
                ensure_run(cfg, objects, episodes, eval_seed, progress, centre_constant)
            )
    return write_report(Path(out), runs, cost_limit=base.ppo.cost_lim)
