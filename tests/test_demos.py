"""Behaviour cloning from the scripted controller before cPPO (safegrasp.demos)."""

import json
from dataclasses import replace

import numpy as np
import pytest
from test_algos import unchanged
from test_learning import _lift_config

from safegrasp.algos import PPOLagrangian
from safegrasp.config import DemosConfig
from safegrasp.demos import clone_demos, collect
from safegrasp.envs.phases import PHASES
from safegrasp.envs.starts import Curriculum
from safegrasp.logger import read_csv
from safegrasp.train import TrainConfig, train


def _config(run_dir, epochs=1, demos=2, **kw):
    """test_learning's small Lift run, flat, with ``demos`` demonstration episodes, 200
    cloning steps and one critic-only epoch (for speed)."""
    base = replace(_lift_config(run_dir, epochs, policy="flat"), max_ep_len=60)
    cloning = DemosConfig(episodes=demos, iters=200, critic_warmup=1)
    return replace(base, **{"demos": cloning, **kw})


def test_demonstrations_label_with_the_clean_action_and_execute_a_noisy_one():
    cfg = _config("unused")
    clean, noisy = collect(cfg, 1, 0.0), collect(cfg, 1, 0.5)
    np.testing.assert_array_equal(clean.obs[0], noisy.obs[0])  # the same seeded reset
    assert clean.steps == len(clean.obs) == len(clean.act) and clean.successes == 1
    assert np.all(np.abs(noisy.act) <= 1.0)
    assert not np.array_equal(clean.obs[5:], noisy.obs[5 : len(clean.obs)])  # noise moved it
    again = collect(cfg, 1, 0.5)
    np.testing.assert_array_equal(noisy.obs, again.obs)  # seeded


def test_a_run_starts_from_the_cloned_policy_and_counts_the_demo_steps(tmp_path):
    train(_config(tmp_path / "run"), progress=False)
    cloned = json.loads((tmp_path / "run" / "demos.json").read_text())
    assert cloned["rows_fitted"] == cloned["steps"] > 0  # flat: every row learns
    assert cloned["mse_after"] < 0.5 * cloned["mse_before"]
    row = read_csv(tmp_path / "run" / "progress.csv")[0]
    assert int(row["TotalEnvInteracts"]) == cloned["steps"] + 100
    assert int(row["StopIter"]) == 0  # the critic warm-up left the cloned policy


def test_a_run_with_demonstrations_resumes_without_repeating_them(tmp_path):
    # the rows the cloning term uses come back from the checkpoint
    train(_config(tmp_path / "full", epochs=3), progress=False)
    train(_config(tmp_path / "part", epochs=2), progress=False)
    train(_config(tmp_path / "part", epochs=3), resume=True, progress=False)
    full = (tmp_path / "full" / "progress.csv").read_text()
    assert full == (tmp_path / "part" / "progress.csv").read_text()
    assert "DemoError" in full.splitlines()[0]


def test_only_the_phases_that_start_fresh_are_fitted():
    cfg = _config("unused", policy="hierarchical", max_ep_len=40, demos=1)
    cfg = replace(cfg.with_env(task="place"), curriculum=Curriculum(holding=1.0))
    learner = PPOLagrangian(*_dims(cfg), cfg.algo, cfg.ppo, *cfg.experts)
    reused = [p[0].clone() for p in learner.ac.pi.mu.parameters()]  # not frozen
    out, (obs, act) = clone_demos(
        cfg, learner, cfg.normalizer(_dims(cfg)[0]), ["approach", "grasp"]
    )
    assert 0 < out["rows_fitted"] == len(obs) == len(act) <= out["steps"]
    assert set(np.round(obs[:, cfg.experts[1]]).astype(int)) <= {3, 4}  # carry, release
    assert unchanged(reused, [p[0] for p in learner.ac.pi.mu.parameters()])
    with pytest.raises(ValueError, match="reached none of the phases"):
        clone_demos(cfg, learner, None, list(PHASES))


def test_the_phases_a_run_reuses_are_not_cloned_even_when_they_learn(tmp_path):
    import torch

    from safegrasp.checkpoint import load_checkpoint

    train(_lift_config(tmp_path / "lift", 1), progress=False)
    lift = load_checkpoint(tmp_path / "lift" / "checkpoint.pt")["learner"]["ac"]
    place = _config(
        tmp_path / "place",
        policy="hierarchical",
        init_from=str(tmp_path / "lift"),  # approach, grasp and lift; not frozen
        demos=3,
        curriculum=Curriculum(holding=0.5),
    ).with_env(task="place")
    train(place, progress=False)  # cloned, then one critic-only epoch
    cloned = json.loads((tmp_path / "place" / "demos.json").read_text())
    assert 0 < cloned["rows_fitted"] < cloned["steps"]  # the carry's and release's rows
    end = load_checkpoint(tmp_path / "place" / "checkpoint.pt")["learner"]["ac"]
    assert torch.equal(end["pi.mu.weight0"][:3], lift["pi.mu.weight0"][:3])


def _dims(cfg):
    from safegrasp.envs.make import make_env

    env = make_env(cfg)
    dims = env.observation_space.shape[0], env.action_space.shape[0]
    env.close()
    return dims


def test_demonstrations_need_the_full_observation():
    message = "demos.episodes=3 needs a safegrasp env with obs_mode='full'"
    with pytest.raises(ValueError, match=message):
        replace(TrainConfig(policy="flat").with_env(obs_mode="paper"), demos=DemosConfig(3))
    bad = [{"episodes": -1}, {"episodes": 1.5}, {"iters": 0}, {"noise": -0.1}, {"weight": "1"}]
    for fields in bad:
        with pytest.raises(ValueError, match=f"demos.{next(iter(fields))}="):
            DemosConfig(**fields)
    with pytest.raises(ValueError, match="unknown demos option"):
        TrainConfig.from_dict({"demos": {"episode": 3}})
