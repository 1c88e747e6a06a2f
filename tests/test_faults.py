"""Faults: physics blow-ups, SIGINT and SIGKILL during training, random inputs."""

import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import safegrasp  # noqa: F401
from safegrasp.checkpoint import load_checkpoint
from safegrasp.logger import read_csv

TINY = [
    "--epochs",
    "12",
    "--steps-per-epoch",
    "100",
    "--max-ep-len",
    "50",
    "--runtime.vector",
    "sync",
    "--runtime.no-tensorboard",
]


def test_a_blown_up_simulation_truncates_with_a_reason():
    env = gym.make("safegrasp/PandaLift-v0")
    obs, _ = env.reset(seed=0)
    inner = env.unwrapped
    c = inner.world.client
    c.resetBasePositionAndOrientation(inner.world.body("object"), (0.5, 0.0, 50.0), (0, 0, 0, 1))
    obs2, reward, terminated, truncated, info = env.step(np.zeros(4))
    assert truncated and not terminated
    assert info["sim_fault"] and "flung" in info["fault_reason"]
    assert np.all(np.isfinite(obs2)) and env.observation_space.contains(obs2)
    assert reward == 0.0
    env.reset(seed=1)  # the env recovers on reset
    assert not env.step(np.zeros(4))[4]["sim_fault"]


def test_an_object_fallen_off_the_table_is_named_apart_from_a_blow_up():
    env = gym.make("safegrasp/PandaLift-v0")
    env.reset(seed=0)
    inner = env.unwrapped
    below = (0.5, 2.0, -2.5)  # over the table's edge and falling: 3.2 m from the base
    inner.world.client.resetBasePositionAndOrientation(
        inner.world.body("object"), below, (0, 0, 0, 1)
    )
    _, _, terminated, truncated, info = env.step(np.zeros(4))
    assert truncated and not terminated
    assert info["fault_reason"] == "object off the table"


def _cli(run_dir, *extra):
    return [
        sys.executable,
        "-m",
        "safegrasp.cli",
        "train",
        *TINY,
        "--run-dir",
        str(run_dir),
        *extra,
    ]


def _wait_for(path: Path, timeout=180.0):
    t0 = time.time()
    while not path.exists():
        if time.time() - t0 > timeout:
            raise TimeoutError(path)
        time.sleep(0.05)


def _check_run(run_dir: Path, epochs=12):
    rows = read_csv(run_dir / "progress.csv")
    assert [int(r["Epoch"]) for r in rows] == list(range(epochs))
    assert rows[-1]["TotalEnvInteracts"] == epochs * 100
    assert load_checkpoint(run_dir / "checkpoint.pt")["epoch"] == epochs
    assert (run_dir / "final.pt").is_file()


def _sigint_as_at_a_terminal() -> None:
    # A background job of a non-interactive shell (``cmd &``, as a CI script may run
    # the suite) inherits SIGINT ignored, and Python then never raises
    # KeyboardInterrupt; the child gets the terminal's default back.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_checkpoints_and_says_how_to_resume(tmp_path):
    run = tmp_path / "run"
    proc = subprocess.Popen(
        _cli(run),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        preexec_fn=_sigint_as_at_a_terminal,
    )
    _wait_for(run / "checkpoint.pt")
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=180)
    assert proc.returncode == 130, out
    assert f"safegrasp train --resume {run}" in out
    done = load_checkpoint(run / "checkpoint.pt")["epoch"]
    assert len(read_csv(run / "progress.csv")) == done
    subprocess.run(
        [sys.executable, "-m", "safegrasp.cli", "train", "--resume", str(run)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    _check_run(run)


def test_sigkill_at_random_points_then_resume_finishes_the_same_run(tmp_path):
    ref = tmp_path / "ref"
    subprocess.run(_cli(ref), check=True, capture_output=True, timeout=600)
    run = tmp_path / "run"
    rng = random.Random(0)
    proc = subprocess.Popen(_cli(run), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(3):
        _wait_for(run / "checkpoint.pt")
        time.sleep(rng.uniform(0.0, 1.0))
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        before = load_checkpoint(run / "checkpoint.pt")["epoch"]  # never a torn file
        assert len(read_csv(run / "progress.csv")) >= before
        proc = subprocess.Popen(
            [sys.executable, "-m", "safegrasp.cli", "train", "--resume", str(run)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    assert proc.wait(timeout=600) == 0
    _check_run(run)
    # Killed three times, the run still equals the uninterrupted one.
    assert (run / "progress.csv").read_text() == (ref / "progress.csv").read_text()
    assert not [p for p in run.iterdir() if p.name.endswith(".tmp")]


finite = st.floats(-1e6, 1e6, allow_nan=False)
extreme = st.sampled_from([np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    obj=st.sampled_from(["cube", "tea_box", "teacup", "soap", "remote"]),
    env_id=st.sampled_from(list(safegrasp.ENV_IDS)),
    mode=st.sampled_from(["paper", "full"]),
    actions=st.lists(st.lists(finite, min_size=4, max_size=4), min_size=1, max_size=30),
    bad=extreme,
)
def test_random_and_extreme_actions_keep_the_invariants(obj, env_id, mode, actions, bad):
    env = gym.make(env_id, object=obj, obs_mode=mode)
    obs, _ = env.reset(seed=0)
    for a in actions:
        obs, reward, term, trunc, info = env.step(np.asarray(a))
        assert env.observation_space.contains(obs)
        assert np.isfinite(reward)
        assert info["cost"] in (0.0, 1.0)
        if term or trunc:
            obs, _ = env.reset()
    if not np.isfinite(bad):
        with pytest.raises(ValueError, match="NaN or infinite"):
            env.step(np.array([0.0, bad, 0.0, 0.0]))
    env.close()


@pytest.mark.parametrize(
    "field, value", [("action_scale", -1.0), ("lift_height", 5.0), ("obs_mode", "x"), ("task", 3)]
)
def test_out_of_range_configs_are_errors(field, value):
    with pytest.raises(ValueError, match=field if field != "task" else "task"):
        gym.make("safegrasp/PandaLift-v0", **{field: value})


def test_misspelt_training_field_is_an_error(tmp_path):
    cfg_file = tmp_path / "c.toml"
    cfg_file.write_text('algo = "cppo"\nepoch = 3\n')
    out = subprocess.run(
        [sys.executable, "-m", "safegrasp.cli", "train", "--config", str(cfg_file)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode != 0 and "epoch" in out.stderr and "unknown" in out.stderr


def test_unknown_algorithm_lists_the_valid_ones():
    from safegrasp.train import TrainConfig

    with pytest.raises(ValueError, match=r"unknown algorithm 'trpo'.*ppo"):
        TrainConfig(algo="trpo")
