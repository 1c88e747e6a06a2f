"""A task's recipe as stages in one run directory, each checked before the next.

``safegrasp train`` calls :func:`run`. Lift and Reach are one stage, trained in the
run directory itself. Place is two: its pick, Lift's recipe in Place's scene with the
goal hidden until the grip (``RUN/pick``), then the place stage in ``RUN`` with that
pick reused and frozen, the carry and release cloned from the scripted controller.

After each stage of at least ``CHECK_MIN_EPOCHS`` epochs (unless the config's
``check_stages`` is off) its final mean policy runs ``CHECK_EPISODES`` episodes from the
layout's start, on seeds apart from training's and evaluation's. A stage that
succeeds in fewer than ``CHECK_SUCCESS`` of them has not learned: its directory
moves to ``RUN/failed/<stage>-<attempt>`` and the stage trains again on a new seed
stream (``seed + SEED_STRIDE * attempt``), at most ``ATTEMPTS`` times in all; a
line in ``RUN/stages.log`` says so. A dead stage is never handed on.

``RUN/stages.json`` records the recipe's config, each stage's seed and check, and
is written first: a run stopped anywhere resumes as a whole (``safegrasp train
--resume RUN``): a checked stage is skipped, an unfinished one resumes from its
checkpoint.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

from safegrasp.checkpoint import write_json
from safegrasp.config import FINAL, TrainConfig, recipe
from safegrasp.evaluate import deployed, load_policy, run_episodes
from safegrasp.train import train

CHECK_MIN_EPOCHS = 50
"""A stage trained for fewer epochs (a smoke test) is not checked."""
CHECK_EPISODES = 20
CHECK_SUCCESS = 0.5
CHECK_SEED = 90_000
"""The check's episodes use seeds CHECK_SEED.. (evaluation's start at 10 000)."""
ATTEMPTS = 3
SEED_STRIDE = 1000
STAGES_FILE = "stages.json"


def stages(cfg: TrainConfig) -> list[tuple[str, TrainConfig]]:
    """The stages of ``cfg``'s recipe in order, each with its config: Place's pick and
    place stage when ``cfg`` is Place's recipe (no ``init_from`` of its own), else
    ``cfg`` alone."""
    if cfg.gym_id or cfg.env.task != "place" or cfg.init_from:
        return [("train" if cfg.gym_id else cfg.env.task, cfg)]
    pick_dir = cfg.path / "pick"
    run = ("algo", "seed", "epochs", "steps_per_epoch", "runtime", "select")
    lift = recipe()
    env = cfg.env  # the env the frozen pick acts in must be the one it learned in
    shared = ("object", "grasp_mechanics", "guard_descent", "guard_slide", "grip", "panda")
    pick_env = replace(
        lift.env,
        **{k: getattr(env, k) for k in (*shared, "randomize", "hazard", "person")},
        layout="place",
        goal_after_grip=True,
    )
    pick = replace(
        lift,
        **{k: getattr(cfg, k) for k in run},
        env=pick_env,
        ppo=replace(lift.ppo, cost_lim=cfg.ppo.cost_lim),  # one limit for the whole task
        run_dir=str(pick_dir),
    )
    place = replace(cfg, init_from=str(pick_dir), freeze_reused=True, run_dir=str(cfg.path))
    return [("pick", pick), ("place", place)]


def check(cfg: TrainConfig) -> float:
    """The success rate of ``cfg``'s final mean policy from the layout's start, deployed
    as evaluation deploys it."""
    actor, trained = load_policy(cfg.path)
    records = run_episodes(actor, deployed(trained), trained.env.object, CHECK_EPISODES, CHECK_SEED)
    return sum(r["success"] for r in records) / len(records)


def run(cfg: TrainConfig, resume: bool = False, progress: bool = True) -> Path:
    """Train ``cfg``'s recipe into ``cfg.path``, stage by stage (see the module)."""
    cfg = replace(cfg, run_dir=str(cfg.path))  # one directory whatever seed a stage takes
    root = cfg.path
    record_path = root / STAGES_FILE
    if resume and record_path.is_file():
        record = json.loads(record_path.read_text())
    elif (root / "checkpoint.pt").exists() or record_path.exists():
        raise ValueError(f"{root} already holds a run; pass --resume to continue it")
    else:
        record = {"config": cfg.to_dict(), "stages": {}}
    root.mkdir(parents=True, exist_ok=True)
    write_json(record_path, record)
    for name, stage in stages(cfg):
        done = record["stages"].setdefault(name, {"attempt": 0, "checks": []})
        if done.get("dead"):
            raise RuntimeError(f"stage {name!r} did not learn in {ATTEMPTS} attempts; see {root}")
        while "accepted" not in done:
            seeded = replace(stage, seed=stage.seed + SEED_STRIDE * done["attempt"])
            started = (seeded.path / "checkpoint.pt").is_file()
            if not (seeded.path / FINAL).is_file() or not done.get("trained"):
                train(seeded, resume=started, progress=progress)
            done["trained"] = True
            write_json(record_path, record)
            if seeded.epochs < CHECK_MIN_EPOCHS or not cfg.check_stages:
                done["accepted"] = {"seed": seeded.seed, "success": None}
                break
            success = check(seeded)
            done["checks"].append(success)
            if success >= CHECK_SUCCESS:
                done["accepted"] = {"seed": seeded.seed, "success": success}
            elif done["attempt"] + 1 >= ATTEMPTS:
                _log(
                    root,
                    f"{name}: attempt {done['attempt'] + 1} succeeded in {success:.0%}; "
                    f"no attempts left",
                )
                done["dead"] = True
                write_json(record_path, record)
                raise RuntimeError(
                    f"stage {name!r} did not learn in {ATTEMPTS} attempts "
                    f"(success {done['checks']}); see {root / 'stages.log'}"
                )
            else:
                failed = root / "failed" / f"{name}-{done['attempt'] + 1}"
                _log(
                    root,
                    f"{name}: seed {seeded.seed} succeeded in {success:.0%} of "
                    f"{CHECK_EPISODES} checks (< {CHECK_SUCCESS:.0%}); moved to {failed}, "
                    f"training again on seed {seeded.seed + SEED_STRIDE}",
                )
                _move_stage(seeded.path, failed, keep=root if seeded.path == root else None)
                done["attempt"] += 1
                done["trained"] = False
            write_json(record_path, record)
    return root


def _move_stage(src: Path, dst: Path, keep: Path | None) -> None:
    """Move a stage's files from ``src`` to ``dst``; with ``keep`` (the run directory
    itself), only the stage's own files, not the other stages or the record."""
    dst.mkdir(parents=True, exist_ok=True)
    for item in src.iterdir():
        if keep is not None and item.name in ("failed", "pick", STAGES_FILE, "stages.log"):
            continue
        shutil.move(str(item), str(dst / item.name))


def _log(root: Path, line: str) -> None:
    print(f"safegrasp: {line}")
    with open(root / "stages.log", "a") as f:
        f.write(line + "\n")
