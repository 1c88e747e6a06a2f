"""The final policy chosen among the last epochs' (``TrainConfig.select``).

A policy's last epoch is not its best: on Lift's recipe the 10-epoch training success
swings by 10-20 points to the end, and one seed's last epoch lifted the cube in 86% of
the evaluation layouts where its epoch 160 lifted 98%. So training keeps the policy of
every ``every``-th epoch of its last ``last`` (the last epoch's among them) in
``RUN/snapshots/epoch-E/final.pt``, and :func:`choose_final` runs each, deployed as
evaluation deploys it, on ``layouts`` seeded layouts (seeds ``LAYOUT_SEED``..) of each of
``objects`` validation objects: drawn once from the training randomisation (numpy seed
``OBJECT_SEED``; the training object alone when training draws none) and written to
``RUN/snapshots/objects/``. The most successful becomes ``RUN/final.pt``; on a tie, the
cheaper in cost, then the later. ``RUN/snapshots/selection.json`` records every score.
None of it touches an evaluation object or layout: the validation objects are training
draws, and their layouts' seeds lie apart from evaluation's (10 000..) and the stage
check's (90 000..)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from safegrasp.checkpoint import write_bytes, write_json
from safegrasp.config import FINAL, TrainConfig
from safegrasp.envs.randomize import draw_object
from safegrasp.evaluate import deployed, load_policy, run_episodes
from safegrasp.sim import object_toml

OBJECT_SEED = 31_337
LAYOUT_SEED = 80_000
SNAPSHOTS = "snapshots"
SELECTION = "selection.json"


def snapshot_epochs(cfg: TrainConfig) -> list[int]:
    """The epochs (counted from 1) whose policies are candidates, the last among them;
    none for another Gymnasium id, or a run no longer than ``last`` (a smoke test)."""
    last, every = cfg.select.last, cfg.select.every
    if cfg.gym_id or last <= 0 or cfg.epochs <= last:
        return []
    return [e for e in range(cfg.epochs - last, cfg.epochs + 1) if (cfg.epochs - e) % every == 0]


def snapshot_path(run_dir: Path, epoch: int) -> Path:
    return Path(run_dir) / SNAPSHOTS / f"epoch-{epoch:03d}" / FINAL


def validation_objects(cfg: TrainConfig, folder: Path) -> list[str]:
    """The validation objects' files (written to ``folder``), or the training object."""
    rz = cfg.env.randomize
    if not rz.active:
        return [cfg.env.object]
    rng = np.random.default_rng(OBJECT_SEED)
    paths = []
    for i in range(cfg.select.objects):
        path = folder / f"validation_{i}.toml"
        spec = draw_object(rz, rng)
        write_bytes(path, object_toml(replace(spec, name=f"validation_{i}")).encode())
        paths.append(str(path))
    return paths


def score(policy_dir: Path, objects: list[str], layouts: int) -> dict:
    """Success and mean cost of the policy in ``policy_dir`` on ``layouts`` seeded layouts
    of each of ``objects``."""
    actor, cfg = load_policy(policy_dir)
    cfg = deployed(cfg)
    records = [r for o in objects for r in run_episodes(actor, cfg, o, layouts, LAYOUT_SEED)]
    return {
        "success": float(np.mean([r["success"] for r in records])),
        "cost": float(np.mean([r["cost"] for r in records])),
        "episodes": len(records),
    }


def best(scores: dict[int, dict]) -> int:
    """The epoch of the most successful candidate; on a tie the cheaper, then the later."""
    return max(scores, key=lambda e: (scores[e]["success"], -scores[e]["cost"], e))


def choose_final(cfg: TrainConfig, run_dir: Path) -> int | None:
    """Score the run's snapshots, make the best ``RUN/final.pt``; its epoch (``None``: no
    selection configured, the last epoch's policy stays final)."""
    epochs = snapshot_epochs(cfg)
    if len(epochs) < 2:
        return None
    root = Path(run_dir) / SNAPSHOTS
    done = root / SELECTION
    if done.is_file() and (Path(run_dir) / FINAL).is_file():
        return int(json.loads(done.read_text())["chosen"])
    objects = validation_objects(cfg, root / "objects")
    layouts = cfg.select.layouts * cfg.select.objects // len(objects)  # the same episodes
    scores = {e: score(snapshot_path(run_dir, e).parent, objects, layouts) for e in epochs}
    chosen = best(scores)
    write_bytes(Path(run_dir) / FINAL, snapshot_path(run_dir, chosen).read_bytes())
    write_json(done, {"chosen": chosen, "objects": objects, "scores": scores})
    return chosen
