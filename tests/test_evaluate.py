"""Evaluation of a (tiny) trained run, and clear errors for bad checkpoints."""

import json
import warnings
from dataclasses import replace

import numpy as np
import pytest
import torch

from safegrasp.checkpoint import CheckpointError, load_checkpoint
from safegrasp.config import RuntimeConfig
from safegrasp.envs.phases import PHASES
from safegrasp.envs.randomize import Randomize
from safegrasp.envs.starts import Curriculum
from safegrasp.evaluate import evaluate, load_policy
from safegrasp.grasp import HOLD_STILL, LIFT_SPEED
from safegrasp.train import TrainConfig, train


def _trained(tmp_path_factory, name: str, obs_mode: str = "paper", **fields):
    """A one-epoch run of ``TrainConfig`` with ``fields`` on the cube alone (no
    randomisation, no start curriculum), in a fresh directory ``name``."""
    run = tmp_path_factory.mktemp("runs") / name
    base = {"epochs": 1, "steps_per_epoch": 100, "max_ep_len": 50, "policy": "flat"}
    runtime = RuntimeConfig(vector="sync", tensorboard=False)
    cfg = TrainConfig(**{**base, "normalize_obs": False, **fields, "run_dir": str(run)})
    cfg = replace(cfg, runtime=runtime, curriculum=Curriculum())
    train(cfg.with_env(obs_mode=obs_mode, randomize=Randomize()), progress=False)
    return run


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    return _trained(tmp_path_factory, "tiny")


def test_evaluate_writes_records_and_metrics(tiny_run):
    result = evaluate(tiny_run, objects=["cube", "soap"], episodes=2, seed=5)
    assert set(result["objects"]) == {"cube", "soap"}
    lines = (tiny_run / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 4
    recs = [json.loads(x) for x in lines]
    assert [r["seed"] for r in recs] == [5, 6, 5, 6]
    assert all(r["steps"] <= 50 for r in recs)
    saved = json.loads((tiny_run / "eval.json").read_text())
    assert saved["objects"]["cube"]["episodes"] == 2
    assert "| cube (train) |" in (tiny_run / "eval.md").read_text()
    # how each failure ended: the phase that ran out of time (an untrained policy's
    # episodes time out), counted per object
    assert all(r["end_phase"] in PHASES and r["fault_reason"] == "" for r in recs)
    for name, m in saved["objects"].items():
        failed = [r for r in recs if r["object"] == name and not r["success"]]
        assert sum(m["failures"].values()) == len(failed) == 2 - m["successes"]
        assert all(k.startswith("time out in ") for k in m["failures"])
    assert "How the failures ended" in (tiny_run / "eval.md").read_text()


def test_evaluation_is_reproducible(tiny_run):
    a = evaluate(tiny_run, objects=["remote"], episodes=2, seed=3)
    b = evaluate(tiny_run, objects=["remote"], episodes=2, seed=3)
    assert a == b


def test_a_later_evaluation_keeps_the_episodes_of_earlier_ones(tmp_path, tiny_run):
    import shutil

    from safegrasp.evaluate import read_records

    run = tmp_path / "copy"
    shutil.copytree(tiny_run, run)
    (run / "episodes.jsonl").unlink(missing_ok=True)
    evaluate(run, objects=["cube"], episodes=2, seed=5)
    result = evaluate(run, objects=["soap"], episodes=2, seed=5)
    assert set(result["objects"]) == {"soap"}  # eval.json: this evaluation
    recs = read_records(run / "episodes.jsonl")
    assert sorted((r["object"], r["seed"]) for r in recs) == [
        ("cube", 5),
        ("cube", 6),
        ("soap", 5),
        ("soap", 6),
    ]
    evaluate(run, objects=["soap"], episodes=2, seed=6)  # overlapping seeds: no duplicates
    recs = read_records(run / "episodes.jsonl")
    assert sorted((r["object"], r["seed"]) for r in recs if r["object"] == "soap") == [
        ("soap", 5),
        ("soap", 6),
        ("soap", 7),
    ]


def test_unknown_object_is_named(tiny_run):
    with pytest.raises(ValueError, match="banana"):
        evaluate(tiny_run, objects=["banana"], episodes=1)


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(CheckpointError, match="no final.pt or checkpoint.pt"):
        load_policy(tmp_path)


def test_truncated_checkpoint_is_a_clear_error(tiny_run, tmp_path):
    data = (tiny_run / "final.pt").read_bytes()
    (tmp_path / "final.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="truncated, corrupt"):
        load_policy(tmp_path)


def test_wrong_version_checkpoint_is_refused(tmp_path):
    torch.save({"format": 999, "config": {}}, tmp_path / "final.pt")
    with pytest.raises(CheckpointError, match="format 999"):
        load_checkpoint(tmp_path / "final.pt")


class _Exploit:
    def __reduce__(self):
        import os

        return (os.system, ("touch EXPLOITED",))


def test_checkpoint_that_would_run_code_is_refused_and_nothing_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    torch.save({"format": 1, "payload": _Exploit()}, tmp_path / "evil.pt")
    with pytest.raises(CheckpointError, match="run code on load"):
        load_checkpoint(tmp_path / "evil.pt")
    assert not (tmp_path / "EXPLOITED").exists()


def test_interrupted_evaluation_resumes_without_redoing_finished_objects(tiny_run, monkeypatch):
    import safegrasp.evaluate as ev

    evaluate(tiny_run, objects=["cube"], episodes=2, seed=7)  # as if stopped after the cube
    calls = []
    real = ev.run_episodes

    def counting(actor, cfg, name, *args, **kwargs):
        calls.append(name)
        return real(actor, cfg, name, *args, **kwargs)

    monkeypatch.setattr(ev, "run_episodes", counting)
    result = evaluate(tiny_run, objects=["cube", "teacup"], episodes=2, seed=7)
    assert calls == ["teacup"]  # the cube was not run again
    assert set(result["objects"]) == {"cube", "teacup"}
    calls.clear()
    evaluate(tiny_run, objects=["cube"], episodes=2, seed=8)  # other seeds: run again
    assert calls == ["cube"]


def test_a_sampled_video_is_reproducible_and_differs_from_the_mean(tiny_run):
    from safegrasp.render import record

    def returns(stochastic):
        _, summary = record(tiny_run, "cube", 1, seed=2, frame_skip=25, stochastic=stochastic)
        return [s["return"] for s in summary]

    sampled = returns(True)
    assert sampled == returns(True)
    assert sampled != returns(False)


def test_a_deployed_policy_retries_a_stalled_approach_and_each_setting_is_its_own_evaluation(
    tiny_run, monkeypatch, tmp_path
):
    import shutil

    import safegrasp.evaluate as ev
    from safegrasp.evaluate import DEPLOY_RETRY_STALL, read_records
    from safegrasp.report.compare import ensure_run
    from safegrasp.train import load_config

    run = tmp_path / "copy"
    shutil.copytree(tiny_run, run)
    (run / "episodes.jsonl").unlink(missing_ok=True)
    seen = []
    real = ev.run_episodes

    def recording(actor, cfg, name, *args, **kwargs):
        seen.append(cfg.env.retry_stall)
        return real(actor, cfg, name, *args, **kwargs)

    monkeypatch.setattr(ev, "run_episodes", recording)
    assert load_config(run).env.retry_stall == 0  # trained without the retry
    result = evaluate(run, objects=["cube"], episodes=2, seed=5, retry_stall=0)
    assert seen == [0] and result["retry_stall"] == 0
    assert "retry of a stalled approach: off" in (run / "eval.md").read_text()
    # The deployed default (the retry after 15 steps) is another evaluation: run, not read back.
    cfg = replace(load_config(run), run_dir=str(run))
    ensure_run(cfg, ["cube"], 2, eval_seed=5, progress=False)
    assert seen == [0, DEPLOY_RETRY_STALL] == [0, 15]
    assert json.loads((run / "eval.json").read_text())["retry_stall"] == 15
    assert "retry of a stalled approach: after 15 steps" in (run / "eval.md").read_text()
    recs = read_records(run / "episodes.jsonl")
    assert sorted(r["retry_stall"] for r in recs) == [0, 0, 15, 15]
    evaluate(run, objects=["cube"], episodes=2, seed=5)  # read back
    ensure_run(cfg, ["cube"], 2, eval_seed=5, progress=False)  # done already
    assert seen == [0, 15]
    assert "over the grasp point for up to 10 steps" in (run / "eval.md").read_text()
    assert "a held object rises at 0.35 of the full step" in (run / "eval.md").read_text()
    # Records of an evaluation without the held hand are not this one's either.
    lines = [json.dumps({**r, "hold_still": 0}) for r in read_records(run / "episodes.jsonl")]
    (run / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    evaluate(run, objects=["cube"], episodes=2, seed=5)
    assert seen == [0, 15, 15]
    # Nor those of one at the full-speed lift (a record without lift_speed lifted so).
    lines = [
        json.dumps({k: v for k, v in r.items() if k != "lift_speed"})
        for r in read_records(run / "episodes.jsonl")
    ]
    (run / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    evaluate(run, objects=["cube"], episodes=2, seed=5)
    assert seen == [0, 15, 15, 15]
    # compare does not take an eval.json of the full-speed lift for this one: it evaluates
    # again (from the matching records, so no episode runs).
    done = json.loads((run / "eval.json").read_text())
    (run / "eval.json").write_text(json.dumps({**done, "lift_speed": 1.0}))
    ensure_run(cfg, ["cube"], 2, eval_seed=5, progress=False)
    assert json.loads((run / "eval.json").read_text())["lift_speed"] == 0.35
    assert seen == [0, 15, 15, 15]


def test_the_fingers_close_only_low_enough_where_a_policy_is_deployed(tiny_run):
    from safegrasp.envs.make import make_env
    from safegrasp.evaluate import deployed
    from safegrasp.train import load_config

    trained = load_config(tiny_run)
    assert not trained.env.grip.close_height  # training: the proximity gate alone
    assert deployed(trained).env.grip.close_height
    assert deployed(trained).env.grip.hold_still == HOLD_STILL == 10
    assert (
        trained.env.grip.lift_speed == 1.0 and deployed(trained).env.grip.lift_speed == LIFT_SPEED
    )
    for cfg, gated in ((trained, False), (deployed(trained), True)):
        env = make_env(cfg, object="remote")
        env.reset(seed=0)
        above = env.unwrapped._close_above()
        env.close()
        assert (above is not None) == gated
        if gated:  # the remote is 2 cm tall, its grasp point 12 mm up: 15 mm
            assert above == pytest.approx(0.015)


def test_a_bad_stall_retry_for_evaluation_is_named(tiny_run):
    with pytest.raises(ValueError, match="retry_stall=-3"):
        evaluate(tiny_run, objects=["cube"], episodes=1, retry_stall=-3)


@pytest.fixture(scope="module")
def norm_run(tmp_path_factory):
    """A tiny run with the full observation, normalised: the object's sizes never vary."""
    # 200 steps: enough for the sizes' std to fall below 1e-3
    return _trained(
        tmp_path_factory, "norm", obs_mode="full", normalize_obs=True, steps_per_epoch=200
    )


def test_a_normalised_run_acts_with_its_constant_entries_centred(norm_run, tmp_path, monkeypatch):
    """The object's sizes never vary in training; a policy acts with them centred only
    (a scale of 1), so another object's sizes reach it as centimetres."""
    import shutil

    import safegrasp.evaluate as ev
    from safegrasp.envs.observation import index

    run = tmp_path / "norm"
    shutil.copytree(norm_run, run)
    sizes = [index("full")[f"object_size_{axis}"] for axis in "xyz"]
    saved = load_checkpoint(run / "final.pt")["obs_norm"]["var"].numpy()
    assert max(np.sqrt(saved[sizes] + 1e-8)) < 1e-3  # as trained: constant
    scales = []
    real = ev.run_episodes

    def recording(actor, *args, **kwargs):
        norm = actor.normalizer
        scales.append(np.sqrt(norm.var[sizes] + norm.eps).tolist())
        return real(actor, *args, **kwargs)

    monkeypatch.setattr(ev, "run_episodes", recording)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        evaluate(run, objects=["tea_box"], episodes=1, seed=5)
    assert scales == [[1.0, 1.0, 1.0]]


def test_the_route_trace_counts_the_same_touches_as_the_evaluation(tiny_run):
    import importlib.util
    from pathlib import Path

    from safegrasp.envs.make import make_env
    from safegrasp.evaluate import run_episodes

    path = Path(__file__).parents[1] / "benchmarks" / "trace.py"
    spec = importlib.util.spec_from_file_location("trace_benchmark", path)
    trace = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(trace)
    actor, cfg = load_policy(tiny_run)
    env = make_env(cfg, object="cube")
    try:
        records = [trace.trace_episode(env, actor, seed) for seed in (7, 8)]
    finally:
        env.close()
    evaluated = run_episodes(actor, cfg, "cube", 2, 7)
    assert [r["touches"] for r in records] == [int(e["cost"]) for e in evaluated]
    assert [r["success"] for r in records] == [e["success"] for e in evaluated]
    for r in records:
        assert r["route"] in ("over", "around", "never crossed")
        assert (r["crossing"] is None) == (r["route"] == "never crossed")
    counts = [int(part.split(": ")[1].split()[0]) for part in trace.summary(records).split("; ")]
    assert sum(counts) == len(records)  # each episode in one route's line


def test_the_transfer_benchmark_reports_the_paper_s_objects_and_the_held_out_apart(
    tiny_run, tmp_path, monkeypatch, capsys
):
    import importlib.util
    import shutil
    import sys
    from pathlib import Path

    from safegrasp.sim import HELD_OUT

    path = Path(__file__).parents[1] / "benchmarks" / "transfer.py"
    spec = importlib.util.spec_from_file_location("transfer_benchmark", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    figure = tmp_path / "fig3.png"
    argv = ["transfer.py", "--runs", str(run), "--episodes", "1", "--figure", str(figure)]
    monkeypatch.setattr(sys, "argv", argv)
    bench.main()
    out = capsys.readouterr().out
    paper, held = out.split("Held-out household objects")
    assert "| tea_box |" in paper and "| 95% |" in paper  # the paper's column
    assert all(f"| {name} |" in held for name in HELD_OUT) and "| cube |" not in held
    assert figure.stat().st_size > 0
    assert len(json.loads((run / "eval.json").read_text())["objects"]) == 5 + len(HELD_OUT)
