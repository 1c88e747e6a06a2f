"""A task's recipe as checked stages in one run directory (safegrasp.stages)."""

import json
from dataclasses import replace

import pytest
from test_learning import _lift_config

import safegrasp.stages as stages
from safegrasp.config import recipe
from safegrasp.evaluate import evaluate


def _tiny(run_dir, **kw):
    return replace(_lift_config(run_dir, 1), **kw)


def test_place_s_recipe_is_its_pick_then_the_place_stage_with_the_pick_frozen(tmp_path):
    place = replace(recipe("safegrasp/PandaPlace-v0"), run_dir=str(tmp_path), seed=7, epochs=9)
    (pick_name, pick), (place_name, last) = stages.stages(place)
    assert (pick_name, place_name) == ("pick", "place")
    assert pick.env_id == "safegrasp/PandaLift-v0" and pick.env.goal_after_grip
    assert pick.env.scene == last.env.scene  # Lift in Place's scene
    assert (pick.seed, pick.epochs, pick.path) == (7, 9, tmp_path / "pick")
    assert pick.env.guard_descent == last.env.guard_descent and pick.env.panda.joint_speed_limits
    assert last.init_from == str(tmp_path / "pick") and last.freeze_reused
    assert last.path == tmp_path and last.demos.episodes == 100
    assert pick.ppo.cost_lim == last.ppo.cost_lim == 25.0  # one limit, Place's, as measured
    tighter = replace(place, ppo=replace(place.ppo, cost_lim=3.0))
    assert stages.stages(tighter)[0][1].ppo.cost_lim == 3.0
    lift = replace(recipe(), run_dir=str(tmp_path))
    assert stages.stages(lift) == [("lift", lift)]  # one stage, in the run directory


def test_a_stage_that_does_not_learn_is_moved_aside_and_trained_again(tmp_path, monkeypatch):
    monkeypatch.setattr(stages, "CHECK_MIN_EPOCHS", 1)
    checks = iter([0.1, 0.9])
    seen = []

    def check(cfg):
        seen.append(cfg.seed)
        return next(checks)

    monkeypatch.setattr(stages, "check", check)
    run = tmp_path / "run"
    stages.run(_tiny(run, seed=5), progress=False)
    assert seen == [5, 5 + stages.SEED_STRIDE]  # a new seed stream for the second attempt
    record = json.loads((run / stages.STAGES_FILE).read_text())["stages"]["lift"]
    assert record["checks"] == [0.1, 0.9] and record["accepted"]["seed"] == 1005
    assert (run / "failed" / "lift-1" / "final.pt").is_file()  # the first attempt, kept
    assert (run / "final.pt").is_file()
    assert "seed 5 succeeded in 10%" in (run / "stages.log").read_text()
    evaluate(run, ["cube"], episodes=1)  # the run directory is a normal run
    stages.run(_tiny(run, seed=5), resume=True, progress=False)  # done: nothing more
    assert seen == [5, 1005]
    stages.run(_tiny(tmp_path / "as_is", check_stages=False), progress=False)  # not checked
    assert seen == [5, 1005] and (tmp_path / "as_is" / "final.pt").is_file()


def test_a_stage_that_never_learns_stops_the_recipe_with_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(stages, "CHECK_MIN_EPOCHS", 1)
    monkeypatch.setattr(stages, "ATTEMPTS", 2)
    monkeypatch.setattr(stages, "check", lambda cfg: 0.0)
    run = tmp_path / "run"
    with pytest.raises(RuntimeError, match=r"stage 'lift' did not learn in 2 attempts"):
        stages.run(_tiny(run), progress=False)
    with pytest.raises(RuntimeError, match="did not learn"):  # and on a resume, at once
        stages.run(_tiny(run), resume=True, progress=False)
    with pytest.raises(ValueError, match="already holds a run"):
        stages.run(_tiny(run), progress=False)


def test_an_interrupted_recipe_resumes_its_unfinished_stage(tmp_path):
    from safegrasp.train import train

    run = tmp_path / "run"
    cfg = replace(_lift_config(run, 2))
    full = replace(_lift_config(tmp_path / "full", 2))
    train(replace(cfg, epochs=1), progress=False)  # a stage stopped after one epoch
    (run / stages.STAGES_FILE).write_text(json.dumps({"config": cfg.to_dict(), "stages": {}}))
    stages.run(cfg, resume=True, progress=False)
    stages.run(full, progress=False)
    assert (run / "progress.csv").read_text() == (tmp_path / "full" / "progress.csv").read_text()
