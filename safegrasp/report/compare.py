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
from safegrasp.evaluate import deployed, evaluate, same_grip
from safegrasp.report.report import write_report
from safegrasp.stages import STAGES_FILE
from safegrasp.stages import run as run_stages
from safegrasp.train import CHECKPOINT, FINAL, TrainConfig, check_same_run


def ensure_run(
    cfg: TrainConfig,
    objects: list[str],
    episodes: int,
    eval_seed: int,
    progress: bool = True,
) -> Path:
    """Train (or resume) and evaluate ``cfg`` unless that is already done; return its directory."""
    run, record = cfg.path, cfg.path / STAGES_FILE
    if record.is_file():  # a recipe's run: its own config, then whatever stage is left
        saved = json.loads(record.read_text())["config"]
        check_same_run(cfg, saved, run, finished=(run / FINAL).is_file())
        run_stages(cfg, resume=True, progress=progress)
    elif (run / FINAL).is_file():
        check_same_run(cfg, load_checkpoint(run / FINAL)["config"], run, finished=True)
    else:
        run_stages(cfg, resume=(run / CHECKPOINT).is_file(), progress=progress)
    done = run / "eval.json"
    if done.is_file():
        prior = json.loads(done.read_text())
        if (
            prior.get("episodes") == episodes
            and set(prior.get("objects", {})) >= set(objects)
            and prior.get("seed") == eval_seed
            and prior.get("policy") == "mean"
            and prior.get("retry_stall") == deployed(cfg).env.retry_stall
            and same_grip(prior, deployed(cfg))
        ):
            return run
    evaluate(run, objects, episodes, eval_seed)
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
) -> Path:
    """Every ``algo`` x seeds 0..seeds-1 at ``steps`` environment steps; returns report.md."""
    base = base or TrainConfig()
    epochs = max(1, steps // base.steps_per_epoch)
    runs: dict[str, list[Path]] = {algo: [] for algo in algos}
    for seed in range(seeds):  # seed by seed: stopped early, every algorithm has as many
        for algo in algos:
            cfg = replace(
                base,
                algo=algo,
                seed=seed,
                epochs=epochs,
                run_dir=str(Path(out) / f"{algo}-s{seed}"),
            )
            runs[algo].append(ensure_run(cfg, objects, episodes, eval_seed, progress))
    return write_report(Path(out), runs, cost_limit=base.ppo.cost_lim)
