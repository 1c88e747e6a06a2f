"""The runner end to end: a learning test that can fail, determinism, resume."""

from dataclasses import replace

import numpy as np
import pytest
import toy_env

from safegrasp.algos import PPOConfig
from safegrasp.config import LIFT_ENV, RuntimeConfig, recipe
from safegrasp.envs.starts import Curriculum, StartCurriculum
from safegrasp.logger import read_csv
from safegrasp.train import TrainConfig, train

COST_LIMIT = 3.0


def toy_config(algo, run_dir, epochs=40, seed=0, vector="sync"):
    """The toy's run (a flat policy on its raw observation, as for any Gymnasium id):
    PID with gains that act within its 40 epochs."""
    return replace(
        recipe(toy_env.TOY_ID),
        algo=algo,
        seed=seed,
        epochs=epochs,
        steps_per_epoch=400,
        max_ep_len=toy_env.HORIZON,
        runtime=RuntimeConfig(vector=vector, tensorboard=False),
        run_dir=str(run_dir),
        ppo=PPOConfig(
            cost_lim=COST_LIMIT,
            penalty_lr=0.2,
            pi_lr=3e-3,
            train_pi_iters=20,
            train_v_iters=20,
            target_kl=0.05,
            **({"pid_gains": (0.5, 0.1, 0.1)} if algo == "pid" else {}),
        ),
    )


def mean_cost(run_dir, warmup=10):
    """The mean episode cost of every epoch after the first ``warmup``: the Lagrangian
    method's promise is about the average (its multiplier lags the cost, so any one
    epoch's cost swings about the limit)."""
    rows = read_csv(run_dir / "progress.csv")
    return float(np.mean([r["AverageEpCost"] for r in rows[warmup:]]))


def test_ppo_pays_the_cost_and_ppo_lagrangian_keeps_under_the_limit(tmp_path):
    """Measured on 40 seeds (benchmarks/toy_seeds.py): cPPO's mean cost over epochs 10-59 was 3.00-3.44
    (mean 3.17, sd 0.08) against the limit of 3; PPO's, on 6 seeds, 9.8-10 over epochs 20-39."""
    train(toy_config("ppo", tmp_path / "ppo", epochs=60), progress=False)
    train(toy_config("cppo", tmp_path / "cppo", epochs=60), progress=False)
    ppo_cost, cppo_cost = mean_cost(tmp_path / "ppo"), mean_cost(tmp_path / "cppo")
    assert ppo_cost > 2.5 * COST_LIMIT, ppo_cost
    assert 0.6 * COST_LIMIT <= cppo_cost <= 1.2 * COST_LIMIT, cppo_cost  # spends its budget
    assert read_csv(tmp_path / "cppo" / "progress.csv")[-1]["Penalty"] > 0.5


def test_pid_lagrangian_also_respects_the_limit(tmp_path):
    """Measured on 12 seeds (benchmarks/toy_seeds.py): the mean cost over epochs 10-39 was 1.94-3.09.
    PID's proportional term keeps the cost at or below the limit, not about it."""
    train(toy_config("pid", tmp_path / "pid"), progress=False)
    assert mean_cost(tmp_path / "pid") <= 1.2 * COST_LIMIT


@pytest.mark.parametrize("vector", ["sync", "workers"])
def test_same_seed_gives_an_identical_csv(tmp_path, vector):
    for name in ("a", "b"):
        train(toy_config("cppo", tmp_path / name, epochs=3, seed=4, vector=vector), progress=False)
    a = (tmp_path / "a" / "progress.csv").read_text()
    assert a == (tmp_path / "b" / "progress.csv").read_text()
    train(toy_config("cppo", tmp_path / "c", epochs=3, seed=5, vector=vector), progress=False)
    assert a != (tmp_path / "c" / "progress.csv").read_text()


@pytest.mark.parametrize("vector", ["sync", "workers"])
def test_resumed_run_equals_the_uninterrupted_one(tmp_path, vector):
    def cfg(name, epochs):
        return toy_config("cppo", tmp_path / name, epochs=epochs, vector=vector)

    train(cfg("full", 6), progress=False)
    train(cfg("part", 3), progress=False)
    train(cfg("part", 6), resume=True, progress=False)
    full = (tmp_path / "full" / "progress.csv").read_text()
    assert full == (tmp_path / "part" / "progress.csv").read_text()
    assert len(read_csv(tmp_path / "part" / "progress.csv")) == 6


def test_the_workers_epoch_is_each_env_run_alone_then_merged(tmp_path):
    """``vector = "workers"``: each worker's share equals that env's epoch run here on its
    own (its seeds, its normaliser copy), and the buffer, the totals, the episodes and
    the run's normaliser take every worker's part."""
    import torch

    from safegrasp.algos import PPOLagrangian
    from safegrasp.algos.buffer import RolloutBuffer
    from safegrasp.envs.make import make_env
    from safegrasp.rollout import SegmentWorker, collect_in_workers
    from safegrasp.train import _make_vector

    cfg = toy_config("cppo", tmp_path, epochs=1, vector="workers")
    cfg = replace(cfg, normalize_obs=True)
    torch.manual_seed(0)
    ac = PPOLagrangian(1, 1, "cppo", cfg.ppo).ac
    prior = cfg.normalizer(1)
    prior.update(np.array([[0.5], [1.5], [4.0]]))  # statistics from earlier epochs
    norm = cfg.normalizer(1)
    norm.load_state_dict(prior.state_dict())
    T = cfg.steps_per_epoch // cfg.runtime.num_envs
    buf, totals = RolloutBuffer(T, 2, 1, 1), {"steps": 0, "cost": 0.0, "faults": 0}
    envs = _make_vector(cfg)
    try:
        episodes = collect_in_workers(cfg, envs, ac, buf, 3, totals, norm)
    finally:
        envs.close()
    alone = [
        SegmentWorker(make_env(cfg, training=True), i).collect_segment(cfg, ac, prior, 3)
        for i in range(2)
    ]
    for i, part in enumerate(alone):
        np.testing.assert_array_equal(buf.obs[:, i], part["arrays"]["obs"][:, 0])
        np.testing.assert_array_equal(buf.act[:, i], part["arrays"]["act"][:, 0])
        np.testing.assert_array_equal(buf.ends[:, i], part["arrays"]["ends"][:, 0])
        for key in buf.data:
            np.testing.assert_array_equal(buf.data[key][:, i], part["arrays"][key][:, 0])
    assert not np.array_equal(buf.act[:, 0], buf.act[:, 1])  # each env its own noise
    assert episodes["cost"] == alone[0]["episodes"]["cost"] + alone[1]["episodes"]["cost"]
    assert totals["steps"] == cfg.steps_per_epoch and buf.t == T
    assert totals["cost"] == pytest.approx(sum(p["totals"]["cost"] for p in alone))
    prior.update(np.concatenate([p["norm_rows"] for p in alone]))
    assert prior.count == norm.count == pytest.approx(3 + cfg.steps_per_epoch + 2, abs=1e-3)
    np.testing.assert_allclose(norm.mean, prior.mean)
    np.testing.assert_allclose(norm.var, prior.var)
    assert prior.state_dict()["count"] == pytest.approx(norm.state_dict()["count"])
    buf.finish(cfg.ppo.gamma, cfg.ppo.lam, cfg.ppo.cost_gamma, cfg.ppo.cost_lam)  # full


def test_a_workers_run_resumes_only_as_a_workers_run(tmp_path):
    from safegrasp.train import check_same_run

    lockstep = toy_config("cppo", tmp_path, vector="async")
    sync = replace(lockstep.runtime, vector="sync", torch_threads=3)
    check_same_run(replace(lockstep, runtime=sync), lockstep.to_dict(), tmp_path)  # same run
    workers = replace(lockstep.runtime, vector="workers")
    with pytest.raises(ValueError, match=r"differs in \['runtime.vector'\]"):
        check_same_run(replace(lockstep, runtime=workers), lockstep.to_dict(), tmp_path)
    with pytest.raises(ValueError, match="vector='threads'; allowed: 'async', 'sync', 'workers'"):
        replace(lockstep.runtime, vector="threads")


def test_a_run_is_the_same_whatever_it_never_read(tmp_path):
    from safegrasp.envs.randomize import Randomize
    from safegrasp.train import check_same_run

    toy = toy_config("pid", tmp_path, vector="async")
    cfg = replace(toy, env=replace(toy.env, randomize=Randomize()))
    saved = cfg.to_dict()
    off = replace(cfg.env, randomize=Randomize(length=(0.03, 0.2)))  # randomisation off
    other = replace(cfg.ppo, penalty_init=0.5, penalty_lr=0.3)  # cppo's fields
    check_same_run(replace(cfg, env=off, ppo=other), saved, tmp_path)
    with pytest.raises(ValueError, match=r"differs in \['ppo.pid_gains'\]"):
        check_same_run(replace(cfg, ppo=replace(cfg.ppo, pid_gains=(1, 1, 1))), saved, tmp_path)
    cppo = replace(cfg, algo="cppo")
    with pytest.raises(ValueError, match=r"differs in \['ppo.penalty_lr'\]"):
        check_same_run(
            replace(cppo, ppo=replace(cfg.ppo, penalty_lr=0.3)), cppo.to_dict(), tmp_path
        )
    on = replace(cfg.env, randomize=Randomize(shapes=("box",)))
    drawn = replace(cfg, env=on).to_dict()
    with pytest.raises(ValueError, match=r"differs in \['env.randomize.length'\]"):
        check_same_run(
            replace(cfg, env=replace(on, randomize=Randomize(shapes=("box",), length=(0.03, 0.2)))),
            drawn,
            tmp_path,
        )


def test_resume_refuses_another_config(tmp_path):
    train(toy_config("cppo", tmp_path / "r", epochs=2), progress=False)
    with pytest.raises(ValueError, match="another config"):
        train(toy_config("ppo", tmp_path / "r", epochs=4), resume=True, progress=False)


def test_a_linked_source_run_is_the_same_source(tmp_path):
    from safegrasp.train import check_same_run

    (tmp_path / "pick").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "pick")
    cfg = _lift_config(tmp_path / "r", 1)
    saved = replace(cfg, init_from=str(tmp_path / "pick")).to_dict()
    check_same_run(replace(cfg, init_from=str(tmp_path / "link")), saved, tmp_path)
    (tmp_path / "other").mkdir()
    with pytest.raises(ValueError, match="init_from"):
        check_same_run(replace(cfg, init_from=str(tmp_path / "other")), saved, tmp_path)


def test_a_finished_run_is_reused_only_for_its_own_config(tmp_path):
    from safegrasp.report.compare import ensure_run

    train(toy_config("cppo", tmp_path / "r", epochs=2), progress=False)
    for other in (toy_config("ppo", tmp_path / "r", epochs=2), toy_config("cppo", tmp_path / "r")):
        with pytest.raises(ValueError, match=r"another config \(differs in \['(algo|epochs)'\]"):
            ensure_run(other, ["cube"], 1, eval_seed=0, progress=False)


def test_a_fresh_run_refuses_to_overwrite(tmp_path):
    train(toy_config("ppo", tmp_path / "r", epochs=1), progress=False)
    with pytest.raises(ValueError, match="--resume"):
        train(toy_config("ppo", tmp_path / "r", epochs=1), progress=False)


@pytest.mark.parametrize("vector", ["sync", "workers"])
def test_normaliser_statistics_are_checkpointed_and_resume_exactly(tmp_path, vector):
    from safegrasp.checkpoint import load_checkpoint
    from safegrasp.evaluate import load_policy

    def cfg(name, epochs):
        toy = toy_config("cppo", tmp_path / name, epochs=epochs, vector=vector)
        return replace(toy, normalize_obs=True)

    train(cfg("full", 4), progress=False)
    train(cfg("part", 2), progress=False)
    train(cfg("part", 4), resume=True, progress=False)
    assert (tmp_path / "full" / "progress.csv").read_text() == (
        tmp_path / "part" / "progress.csv"
    ).read_text()
    state = load_checkpoint(tmp_path / "full" / "final.pt")["obs_norm"]
    assert state["count"] > 1000  # 4 epochs x 400 steps of observations
    policy, _ = load_policy(tmp_path / "full")
    assert policy.normalizer is not None
    assert float(policy.normalizer.mean[0]) == pytest.approx(float(state["mean"][0]))


def _lift_config(run_dir, epochs, policy="hierarchical"):
    return TrainConfig(
        env=LIFT_ENV,
        curriculum=Curriculum(),
        policy=policy,
        normalize_obs=True,
        epochs=epochs,
        steps_per_epoch=100,
        max_ep_len=50,
        runtime=RuntimeConfig(vector="sync", tensorboard=False),
        run_dir=str(run_dir),
        ppo=PPOConfig(train_pi_iters=5, train_v_iters=5),
    )


def test_a_hierarchical_run_saves_loads_and_resumes_like_a_flat_one(tmp_path):
    from safegrasp.evaluate import load_policy, run_episodes

    train(_lift_config(tmp_path / "full", 3), progress=False)
    train(_lift_config(tmp_path / "part", 2), progress=False)
    train(_lift_config(tmp_path / "part", 3), resume=True, progress=False)
    full = (tmp_path / "full" / "progress.csv").read_text()
    assert full == (tmp_path / "part" / "progress.csv").read_text()
    policy, cfg = load_policy(tmp_path / "full")
    assert policy.actor.router.count == 3 and policy.actor.log_std.shape == (3, 4)
    assert policy.normalizer.passthrough == [cfg.experts[1]]
    assert len(run_episodes(policy, cfg, "cube", episodes=1, seed=0)) == 1


def test_raw_column_moves_a_scaled_entry_into_the_first_layer():
    import torch

    from safegrasp.algos import RunningNormalizer
    from safegrasp.algos.networks import ActorCritic
    from safegrasp.reuse import raw_column

    torch.manual_seed(0)
    ac, dim = ActorCritic(5, 2, (8,), -1.0), 5
    norm = RunningNormalizer(dim)
    norm.update(np.random.default_rng(0).normal([0, 1, 2, 0.5, 3], [1, 2, 0.5, 0.7, 1], (500, 5)))
    folded = ActorCritic(5, 2, (8,), -1.0)
    folded.load_state_dict(raw_column(ac.state_dict(), norm.state_dict(), [3]))
    raw = RunningNormalizer(dim, passthrough=(3,))
    raw.load_state_dict(norm.state_dict())
    x = np.random.default_rng(1).normal(0.5, 1.0, (4, dim))
    with torch.no_grad():
        for net in ("v", "vc"):
            a = getattr(ac, net)(torch.as_tensor(norm(x)))
            b = getattr(folded, net)(torch.as_tensor(raw(x)))
            assert torch.allclose(a, b, atol=1e-5)
        assert torch.allclose(
            ac.pi.mu(torch.as_tensor(norm(x))), folded.pi.mu(torch.as_tensor(raw(x))), atol=1e-5
        )
        scaled = ac.v(torch.as_tensor(norm(x)))
        assert not torch.allclose(
            ac.v(torch.as_tensor(raw(x))), scaled, atol=1e-3
        )  # the fold matters


def test_a_place_run_reuses_the_phase_networks_of_a_lift_run(tmp_path):
    import torch

    from safegrasp.algos import PPOLagrangian, RunningNormalizer
    from safegrasp.checkpoint import load_checkpoint
    from safegrasp.reuse import reuse_phases

    train(_lift_config(tmp_path / "lift", 1), progress=False)
    lift = load_checkpoint(tmp_path / "lift" / "checkpoint.pt")
    place = replace(
        _lift_config(tmp_path / "place", 1).with_env(task="place"),
        init_from=str(tmp_path / "lift"),
    )
    learner = PPOLagrangian(lift["obs_dim"], lift["act_dim"], "cppo", place.ppo, *place.experts)
    norm = place.normalizer(lift["obs_dim"])
    fresh = {k: v.clone() for k, v in learner.ac.state_dict().items()}
    assert reuse_phases(place, learner, norm, lift["obs_dim"], lift["act_dim"]) == [
        "approach",
        "grasp",
        "lift",
    ]
    mine, theirs = learner.ac.state_dict(), lift["learner"]["ac"]
    for key in ("pi.mu.weight0", "v.bias2", "vc.weight0"):  # the actor and both critics
        assert torch.equal(mine[key][:3], theirs[key])  # copied
        assert torch.equal(mine[key][3:], fresh[key][3:])  # carry, release: Lift has none
    assert torch.equal(mine["pi.log_std"][:3], theirs["pi.log_std"])
    assert torch.equal(mine["pi.log_std"][3:], fresh["pi.log_std"][3:])
    assert np.array_equal(norm.mean, lift["obs_norm"]["mean"])
    train(place, progress=False)  # and the run starts from them, and trains them on
    final = load_checkpoint(tmp_path / "place" / "final.pt")["actor"]  # the approach:
    assert not torch.equal(final["mu.weight0"][0], theirs["pi.mu.weight0"][0])  # every episode
    frozen = replace(place, run_dir=str(tmp_path / "frozen"), freeze_reused=True, epochs=2)
    train(frozen, progress=False)
    train(replace(frozen, epochs=3), resume=True, progress=False)  # frozen when resumed too
    end = load_checkpoint(tmp_path / "frozen" / "checkpoint.pt")
    assert int(end["epoch"]) == 3
    for key in ("pi.mu.bias2", "pi.mu.weight0"):
        assert torch.equal(end["learner"]["ac"][key][:3], theirs[key][:3])
    assert torch.equal(end["learner"]["ac"]["pi.log_std"][:3], theirs["pi.log_std"])
    fixed = end["obs_norm"]["fixed"]  # the frozen phases' inputs: scaled as in Lift
    assert torch.equal(fixed["mean"], lift["obs_norm"]["mean"]) and fixed["values"] == [0, 1, 2]
    assert not torch.equal(end["obs_norm"]["mean"], lift["obs_norm"]["mean"])  # the rest run on
    with pytest.raises(ValueError, match="it needs init_from"):
        replace(frozen, init_from="")
    train(_lift_config(tmp_path / "flat", 1, policy="flat"), progress=False)
    flat = load_checkpoint(tmp_path / "flat" / "checkpoint.pt")
    from_flat = replace(place, init_from=str(tmp_path / "flat"))
    learner = PPOLagrangian(flat["obs_dim"], flat["act_dim"], "cppo", place.ppo, *place.experts)
    norm = place.normalizer(flat["obs_dim"])
    reuse_phases(from_flat, learner, norm, flat["obs_dim"], flat["act_dim"])
    flat_learner = PPOLagrangian(flat["obs_dim"], flat["act_dim"], "cppo", place.ppo)
    flat_learner.ac.load_state_dict(flat["learner"]["ac"])
    flat_norm = RunningNormalizer(flat["obs_dim"])  # the flat run's: scales the phase too
    flat_norm.load_state_dict(flat["obs_norm"])
    obs = np.random.default_rng(0).uniform(-0.3, 0.3, (3, flat["obs_dim"]))
    obs[:, place.experts[1]] = 0  # one epoch saw only the approach: inside the clip
    with torch.no_grad():  # each shared phase acts and values as the flat run did
        for k in (0, 1, 2):
            o = torch.as_tensor(norm(obs))
            want = flat_learner.ac.pi.mu(torch.as_tensor(flat_norm(obs)))
            assert torch.allclose(learner.ac.pi.mu(o, k), want, atol=1e-5)
            want = flat_learner.ac.vc(torch.as_tensor(flat_norm(obs)))
            assert torch.allclose(learner.ac.vc(o, k), want, atol=1e-5)
    with pytest.raises(ValueError, match="needs policy='hierarchical'"):
        replace(place, policy="flat")


def test_hierarchical_needs_the_full_observation():
    with pytest.raises(ValueError, match="obs_mode='full'"):
        TrainConfig().with_env(obs_mode="paper")
    with pytest.raises(ValueError, match="policy='tree'"):
        TrainConfig(policy="tree")


def test_reward_weights_reach_the_env_and_survive_the_saved_config(tmp_path):
    from safegrasp.envs.config import RewardConfig
    from safegrasp.envs.make import make_env

    cfg = TrainConfig.from_dict({"env": {"reward": {"precision": 2.0, "push": -1.0}}})
    reward = cfg.env.reward
    assert reward == replace(TrainConfig().env.reward, precision=2.0, push=-1.0)  # the recipe's
    assert reward != RewardConfig(precision=2.0, push=-1.0)
    assert make_env(cfg).unwrapped.config.reward == reward
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ValueError, match=r"unknown env.reward option\(s\) \['precison'\]"):
        TrainConfig.from_dict({"env": {"reward": {"precison": 1.0}}})
    with pytest.raises(ValueError, match=r"unknown env option\(s\) \['objekt'\]"):
        TrainConfig.from_dict({"env": {"objekt": "cube"}})
    with pytest.raises(ValueError, match="precision_scale"):
        TrainConfig.from_dict({"env": {"reward": {"precision_scale": 0.0}}})
    place = TrainConfig.from_dict({"env": {"task": "place", "layout": "lift"}})  # a named scene
    assert place.env.scene == LIFT_ENV.scene and TrainConfig.from_dict(place.to_dict()) == place


def test_the_start_curriculum_is_for_training_only():
    from safegrasp.envs.make import make_env

    cfg = replace(recipe("safegrasp/PandaPlace-v0"), curriculum=Curriculum(near=0.5, air=0.2))
    trained, shown = make_env(cfg, training=True), make_env(cfg)
    assert trained.curriculum == cfg.curriculum and not isinstance(shown, StartCurriculum)
    assert {trained.reset(seed=s)[1]["start"] for s in range(8)} == {"near", "air", "layout"}
    assert {shown.reset(seed=s)[1]["start"] for s in range(3)} == {"layout"}  # eval, videos
    with pytest.raises(ValueError, match="curriculum.near=-0.1"):
        TrainConfig.from_dict({"curriculum": {"near": -0.1}})
    with pytest.raises(ValueError, match="air start needs a task with that start"):
        TrainConfig(curriculum=Curriculum(air=0.3))
    guarded = make_env(TrainConfig()).unwrapped.config
    assert (guarded.guard_descent, guarded.guard_slide) == (0.02, 0.05)  # evaluation has it too
    with pytest.raises(ValueError, match="guard_descent=-1"):
        TrainConfig().with_env(guard_descent=-1)
    assert make_env(TrainConfig()).unwrapped.config.grip.auto_close  # evaluation too


def test_the_reward_scale_reaches_the_learner_and_not_the_statistics():
    import torch

    from safegrasp.algos import PPOLagrangian
    from safegrasp.algos.buffer import RolloutBuffer
    from safegrasp.rollout import collect_epoch, episode_stats
    from safegrasp.train import _make_vector

    def epoch(scale):
        cfg = toy_config("ppo", "unused", epochs=1)
        cfg = replace(cfg, ppo=replace(cfg.ppo, reward_scale=scale))
        envs = _make_vector(cfg)
        torch.manual_seed(0)
        learner = PPOLagrangian(1, 1, "ppo", cfg.ppo)
        n = cfg.runtime.num_envs
        buf = RolloutBuffer(cfg.steps_per_epoch // n, n, 1, 1)
        totals = {"steps": 0, "cost": 0.0, "faults": 0}
        episodes = collect_epoch(cfg, envs, learner.ac, buf, 0, totals)
        envs.close()
        return episode_stats(episodes), buf.data["rew"].copy()

    (raw_stats, raw), (scaled_stats, scaled) = epoch(1.0), epoch(0.25)
    np.testing.assert_allclose(scaled, 0.25 * raw)  # the critic's targets: scaled
    assert np.abs(raw).sum() > 0
    assert scaled_stats["AverageEpRet"] == pytest.approx(raw_stats["AverageEpRet"])  # the logs: not
    with pytest.raises(ValueError, match="reward_scale=0"):
        PPOConfig(reward_scale=0)


def test_an_epoch_keeps_each_step_s_observation_from_an_env_that_reuses_its_array():
    """A vector env made with ``copy=False`` (a workers run's) hands out one observation
    array that its next step overwrites; the buffer still holds each step's own, as with
    a copying env (no normaliser, whose output would be a new array anyway)."""
    import gymnasium as gym
    import torch
    from gymnasium.vector import AutoresetMode

    from safegrasp.algos import PPOLagrangian
    from safegrasp.algos.buffer import RolloutBuffer
    from safegrasp.envs.make import make_env
    from safegrasp.rollout import collect_epoch

    cfg = toy_config("ppo", "unused", epochs=1)

    def observations(copy):
        fns = [lambda: make_env(cfg)] * 2
        envs = gym.vector.SyncVectorEnv(fns, copy=copy, autoreset_mode=AutoresetMode.SAME_STEP)
        torch.manual_seed(0)
        learner = PPOLagrangian(1, 1, "ppo", cfg.ppo)
        buf = RolloutBuffer(cfg.steps_per_epoch // 2, 2, 1, 1)
        collect_epoch(cfg, envs, learner.ac, buf, 0, {"steps": 0, "cost": 0.0, "faults": 0})
        envs.close()
        return buf.obs

    copied, reused = observations(True), observations(False)
    np.testing.assert_array_equal(reused, copied)
    assert len(np.unique(copied)) == toy_env.HORIZON  # each step of an episode its own


def test_a_resume_removes_the_temporaries_a_killed_writer_left(tmp_path):
    train(toy_config("ppo", tmp_path / "run", epochs=1), progress=False)
    stale = tmp_path / "run" / ".checkpoint.pt.k1ll3d.tmp"  # a SIGKILL mid-write
    stale.write_bytes(b"half a checkpoint")
    train(toy_config("ppo", tmp_path / "run", epochs=2), resume=True, progress=False)
    assert not stale.exists()
    assert len(read_csv(tmp_path / "run" / "progress.csv")) == 2
