"""Sweeps: grid expansion, restart, failures, and the Ray backend."""

import json

import pytest

from safegrasp.sweep import best_feasible, expand, load_sweep, run_sweep

TINY = {
    "epochs": 1,
    "steps_per_epoch": 40,
    "max_ep_len": 20,
    "runtime": {"num_envs": 1, "vector": "sync", "tensorboard": False},
    "episodes": 1,
    "objects": ["cube"],
}


def test_grid_expansion_from_a_file(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        'algos = ["ppo", "cppo", "pid"]\nseeds = [0, 1]\nepochs = 7\nppo.cost_lim = [5, 25]\n'
        '[env]\nobject = "soap"\ngrasp_mechanics = ["geometry", "validation"]\n'
    )
    specs = load_sweep(f, tmp_path / "out")
    assert len(specs) == 12
    names = {s.name for s in specs}
    assert "cppo-cost_lim=5-s1" in names and "ppo-cost_lim=25-s0" in names
    s = next(s for s in specs if s.name == "pid-cost_lim=5-s1")
    assert (s.config.algo, s.config.seed, s.config.ppo.cost_lim) == ("pid", 1, 5)
    assert s.config.epochs == 7 and s.config.env.object == "soap"
    assert s.config.env.grasp_mechanics == ("geometry", "validation")  # a value, not an axis
    assert s.config.path == tmp_path / "out" / s.name
    place = expand({"env": {"task": ["lift", "place"]}}, tmp_path)  # each from its recipe
    assert [s.config.max_ep_len for s in place] == [100, 150]


def test_list_of_lists_is_an_axis_for_list_fields(tmp_path):
    specs = expand({"algos": ["ppo"], "ppo": {"hidden_sizes": [[32], [64, 64]]}}, tmp_path)
    assert [s.config.ppo.hidden_sizes for s in specs] == [(32,), (64, 64)]


def test_unknown_key_is_named(tmp_path):
    with pytest.raises(ValueError, match="cost_limit"):
        expand({"algos": ["ppo"], "ppo": {"cost_limit": [5]}}, tmp_path)
    with pytest.raises(ValueError, match=r"unknown training option\(s\) \['cost_lim'\]"):
        expand({"algos": ["ppo"], "cost_lim": [5]}, tmp_path)  # a learner's key is in [ppo]
    # a nested table is validated as a config file's is
    with pytest.raises(ValueError, match=r"unknown env.reward option\(s\) \['precison'\]"):
        expand({"algos": ["ppo"], "env": {"reward": {"precison": 1.0}}}, tmp_path)
    moving = {"hazard": "moving", "person": {"gap": [0.2, 0.1]}}
    with pytest.raises(ValueError, match="person.gap"):
        expand({"algos": ["ppo"], "env": moving}, tmp_path)
    moving = {"hazard": "moving", "person": {"gap": [0.1, 0.2]}}
    specs = expand({"algos": ["ppo"], "env": moving}, tmp_path)
    assert specs[0].config.env.person.gap == (0.1, 0.2)


def test_restart_skips_finished_runs_and_reruns_a_half_finished_one(tmp_path):
    specs = expand({**TINY, "algos": ["ppo", "cppo"], "seeds": [0]}, tmp_path)
    first = run_sweep(specs, tmp_path, max_parallel=1, echo=lambda *_: None)
    assert [r["status"] for r in first] == ["done", "done"]
    # Half-finish one run: no eval file; the other stays finished.
    (specs[1].config.path / "eval.json").unlink()
    stamp = (specs[0].config.path / "final.pt").stat().st_mtime_ns
    again = run_sweep(specs, tmp_path, max_parallel=1, echo=lambda *_: None)
    assert again[0].get("skipped") and not again[1].get("skipped")
    assert (specs[0].config.path / "final.pt").stat().st_mtime_ns == stamp
    assert (specs[1].config.path / "eval.json").is_file()


def test_a_failing_run_is_reported_and_the_rest_finish(tmp_path):
    specs = expand({**TINY, "algos": ["ppo"], "gym_id": ["", "NoSuchEnv-v0"]}, tmp_path)
    results = run_sweep(specs, tmp_path, max_parallel=2, echo=lambda *_: None)
    by_name = {r["name"]: r for r in results}
    assert by_name["ppo-gym_id=NoSuchEnv-v0-s0"]["status"] == "failed"
    assert "NoSuchEnv" in by_name["ppo-gym_id=NoSuchEnv-v0-s0"]["error"]
    assert by_name["ppo-gym_id=-s0"]["status"] == "done"
    saved = json.loads((tmp_path / "sweep.json").read_text())
    assert len(saved["results"]) == 2


def test_best_feasible_prefers_cost_within_the_limit():
    results = [
        {
            "name": "a",
            "status": "done",
            "eval_cost": 30.0,
            "eval_success": 1.0,
            "cost_lim": 25,
            "return": 9,
        },
        {
            "name": "b",
            "status": "done",
            "eval_cost": 10.0,
            "eval_success": 0.5,
            "cost_lim": 25,
            "return": 1,
        },
        {
            "name": "c",
            "status": "done",
            "eval_cost": 20.0,
            "eval_success": 0.5,
            "cost_lim": 25,
            "return": 2,
        },
        {"name": "d", "status": "failed", "error": "x"},
    ]
    assert best_feasible(results)["name"] == "c"


def test_ray_backend_runs_a_tiny_sweep(tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'safegrasp[ray]')")
    specs = expand({**TINY, "algos": ["ppo", "cppo"], "seeds": [0]}, tmp_path)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        results = run_sweep(specs, tmp_path, backend="ray", max_parallel=2, echo=lambda *_: None)
    finally:
        ray.shutdown()
    assert [r["status"] for r in results] == ["done", "done"]
    assert all((s.config.path / "final.pt").is_file() for s in specs)
