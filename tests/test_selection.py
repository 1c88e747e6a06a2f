"""The final policy chosen among the last epochs' (safegrasp.selection)."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from test_learning import _lift_config

from safegrasp.config import recipe
from safegrasp.groups import SelectConfig
from safegrasp.selection import SELECTION, best, choose_final, snapshot_epochs, snapshot_path
from safegrasp.sim import get_spec, object_toml, read_object
from safegrasp.train import train


def test_the_candidates_are_every_tenth_of_the_last_50_epochs_with_the_last():
    assert snapshot_epochs(recipe()) == [150, 160, 170, 180, 190, 200]
    assert snapshot_epochs(replace(recipe(), epochs=150)) == [100, 110, 120, 130, 140, 150]
    assert snapshot_epochs(replace(recipe(), epochs=50)) == []  # a smoke test: the last
    assert snapshot_epochs(replace(recipe(), select=SelectConfig(last=0))) == []
    assert snapshot_epochs(recipe("safegrasp/PandaPlace-v0")) == []


def test_the_most_successful_wins_then_the_cheaper_then_the_later():
    scores = {
        10: {"success": 0.9, "cost": 0.0},
        20: {"success": 0.96, "cost": 2.0},
        30: {"success": 0.96, "cost": 1.0},
        40: {"success": 0.96, "cost": 1.0},
    }
    assert best(scores) == 40
    assert best({**scores, 50: {"success": 0.98, "cost": 9.0}}) == 50


def test_bad_selection_settings_are_clear_errors():
    for key, value, low in (("last", -1, 0), ("every", 0, 1), ("layouts", 0, 1)):
        with pytest.raises(ValueError, match=rf"select\.{key}={value} must be an integer >= {low}"):
            SelectConfig(**{key: value})


@pytest.mark.parametrize("name", ["cube", "teacup", "pill_bottle"])
def test_an_object_file_written_reads_back_as_the_object(tmp_path, name):
    spec = get_spec(name)
    (tmp_path / "o.toml").write_text(object_toml(spec))
    assert read_object(tmp_path / "o.toml") == spec


def test_a_run_keeps_its_best_snapshot_as_final_and_a_resume_keeps_the_choice(tmp_path):
    cfg = replace(
        _lift_config(tmp_path / "run", 4),
        select=SelectConfig(last=3, every=1, objects=2, layouts=1),
    )
    train(cfg, progress=False)
    run = tmp_path / "run"
    record = json.loads((run / "snapshots" / SELECTION).read_text())
    assert sorted(map(int, record["scores"])) == [1, 2, 3, 4]
    assert all(s["episodes"] == 2 for s in record["scores"].values())
    assert len(record["objects"]) == 2  # drawn from the training randomisation, as files
    assert all(read_object(p).name.startswith("validation_") for p in record["objects"])
    chosen = record["chosen"]
    assert chosen == best({int(e): s for e, s in record["scores"].items()})
    final = (run / "final.pt").read_bytes()
    assert final == snapshot_path(run, chosen).read_bytes()
    (run / "snapshots" / SELECTION).write_text(json.dumps({**record, "chosen": 2}))
    assert choose_final(cfg, run) == 2  # a recorded choice is not made again
    train(cfg, resume=True, progress=False)
    assert (run / "final.pt").read_bytes() == final
