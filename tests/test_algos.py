"""The learners' maths: GAE, multipliers, the surrogate."""

import math

import numpy as np
import pytest
import torch

from safegrasp.algos import (
    ActorCritic,
    FrozenPenalty,
    Lagrange,
    PIDLagrange,
    PPOConfig,
    PPOLagrangian,
    RolloutBuffer,
    compute_gae,
    policy_loss,
)


def hand_gae(r, v, nv, ends, gamma, lam):
    out, last = [0.0] * len(r), 0.0
    for t in reversed(range(len(r))):
        delta = r[t] + gamma * nv[t] - v[t]
        last = delta + gamma * lam * (0.0 if ends[t] else 1.0) * last
        out[t] = last
    return out


def test_gae_matches_a_hand_computed_case():
    r = np.array([[1.0], [0.0], [2.0]])
    v = np.array([[0.5], [0.2], [0.1]])
    nv = np.array([[0.2], [0.1], [0.7]])  # last: bootstrap of a cut rollout
    ends = np.array([[0.0], [0.0], [1.0]])
    gamma, lam = 0.9, 0.8
    # By hand: deltas 1 + .9*.2 - .5 = .68; 0 + .09 - .2 = -.11; 2 + .63 - .1 = 2.53
    d = [0.68, -0.11, 2.53]
    a2 = d[2]
    a1 = d[1] + gamma * lam * a2
    a0 = d[0] + gamma * lam * a1
    np.testing.assert_allclose(compute_gae(r, v, nv, ends, gamma, lam)[:, 0], [a0, a1, a2])


def test_cost_gae_uses_its_own_discount():
    rng = np.random.default_rng(0)
    c, v, nv = rng.random((6, 2)), rng.random((6, 2)), rng.random((6, 2))
    ends = np.zeros((6, 2))
    ends[-1] = 1
    a = compute_gae(c, v, nv, ends, 0.99, 0.97)
    b = compute_gae(c, v, nv, ends, 0.5, 0.97)
    assert not np.allclose(a, b)
    np.testing.assert_allclose(
        a[:, 1], hand_gae(c[:, 1], v[:, 1], nv[:, 1], ends[:, 1], 0.99, 0.97)
    )


def test_truncation_bootstraps_and_termination_does_not():
    r, v = np.array([[1.0]]), np.array([[0.0]])
    ends = np.array([[1.0]])
    truncated = compute_gae(r, v, np.array([[10.0]]), ends, 0.9, 0.95)
    terminated = compute_gae(r, v, np.array([[0.0]]), ends, 0.9, 0.95)
    assert truncated[0, 0] == pytest.approx(1.0 + 0.9 * 10.0)
    assert terminated[0, 0] == pytest.approx(1.0)


def test_episode_end_cuts_the_trace():
    r = np.array([[0.0], [5.0]])
    v = np.zeros((2, 1))
    nv = np.zeros((2, 1))
    cut = compute_gae(r, v, nv, np.array([[1.0], [1.0]]), 0.9, 0.9)
    assert cut[0, 0] == 0.0  # the next episode's reward does not leak back


def test_buffer_standardises_reward_and_centres_cost_advantages():
    buf = RolloutBuffer(steps=8, num_envs=2, obs_dim=3, act_dim=1)
    rng = np.random.default_rng(1)
    for t in range(8):
        buf.store(
            rng.random((2, 3)),
            rng.random((2, 1)),
            rng.random(2),
            rng.random(2),
            rng.random(2) * 3,
            rng.random(2),
            rng.random(2),
        )
        buf.set_next(t, rng.random(2), rng.random(2), np.full(2, t == 7))
    batch = buf.finish(0.99, 0.97, 0.99, 0.97)
    assert batch["obs"].shape == (16, 3)
    assert float(batch["adv"].mean()) == pytest.approx(0.0, abs=1e-6)
    assert float(batch["adv"].std(unbiased=False)) == pytest.approx(1.0, abs=1e-3)
    assert float(batch["cadv"].mean()) == pytest.approx(0.0, abs=1e-6)
    assert float(batch["cadv"].std()) != pytest.approx(1.0, abs=1e-2)


def test_advantages_can_be_standardised_within_each_group():
    buf = RolloutBuffer(steps=8, num_envs=2, obs_dim=1, act_dim=1)
    rng = np.random.default_rng(2)
    groups = np.zeros((8, 2), dtype=int)
    groups[4:] = 1  # the second half's rewards are 100 times larger
    for t in range(8):
        scale = 100.0 if t >= 4 else 1.0
        obs, act = rng.random((2, 1)), rng.random((2, 1))
        logp, rew, cost, val, cval = (rng.random(2) for _ in range(5))
        buf.store(obs, act, logp, rew * scale, cost, val, cval)
        buf.set_next(t, rng.random(2), rng.random(2), np.full(2, t in (3, 7)))  # 2 episodes
    data = {k: v.copy() for k, v in buf.data.items()}
    pooled = buf.finish(0.99, 0.97, 0.99, 0.97)
    buf.data, buf.t = data, 8
    split = buf.finish(0.99, 0.97, 0.99, 0.97, groups)
    small = torch.as_tensor(groups.reshape(-1) == 0)
    for rows in (small, ~small):
        assert float(split["adv"][rows].mean()) == pytest.approx(0.0, abs=1e-5)
        assert float(split["adv"][rows].std(unbiased=False)) == pytest.approx(1.0, abs=1e-3)
        assert float(split["cadv"][rows].mean()) == pytest.approx(0.0, abs=1e-5)
    assert float(pooled["adv"][small].std()) < 0.1  # pooled: the large rewards set the scale
    assert torch.equal(split["ret"], pooled["ret"])


def test_the_learner_groups_rows_by_expert_only_with_expert_networks():
    obs = np.array([[0.3, 0.0], [0.1, 2.0], [0.7, 1.0]], dtype=np.float32)  # column 1: expert
    tree = PPOLagrangian(2, 1, "cppo", PPOConfig(hidden_sizes=(8,)), 3, 1)
    np.testing.assert_array_equal(tree.adv_groups(obs), [0, 2, 1])
    flat = PPOLagrangian(2, 1, "cppo", PPOConfig(hidden_sizes=(8,)))
    assert flat.adv_groups(obs) is None  # one network: the whole batch, as the reference


def test_lagrange_rises_above_the_limit_falls_below_and_stays_non_negative():
    lag = Lagrange(cost_limit=25.0, penalty_init=1.0, lr=0.05)
    assert lag.penalty == pytest.approx(1.0, rel=1e-5)
    p0 = lag.penalty
    assert lag.update(40.0) > p0
    p1 = lag.penalty
    assert lag.update(0.0) < p1
    for _ in range(500):
        lag.update(0.0)
    assert 0.0 <= lag.penalty < 1e-2


def test_lagrange_state_round_trips():
    a = Lagrange(25.0, 1.0, 0.05)
    for c in (30.0, 40.0, 10.0):
        a.update(c)
    b = Lagrange(25.0, 1.0, 0.05)
    b.load_state_dict(a.state_dict())
    assert b.update(50.0) == pytest.approx(a.update(50.0))


def test_pid_terms_on_a_known_sequence():
    pid = PIDLagrange(cost_limit=10.0, kp=0.5, ki=0.1, kd=1.0, ema=0.5, maximum=100.0)
    # k=1: cost 20: error 10; I = 1.0; smoothed = 20 (first); P = .5*10 = 5; D = 0
    assert pid.update(20.0) == pytest.approx(6.0)
    assert pid.terms == pytest.approx({"p": 5.0, "i": 1.0, "d": 0.0})
    # k=2: cost 30: I = 1 + 2 = 3; smoothed = .5*20 + .5*30 = 25; P = 7.5; D = 1*(25-20) = 5
    assert pid.update(30.0) == pytest.approx(15.5)
    # k=3: cost 0: I = 3 - 1 = 2; smoothed 12.5; P = 1.25; D = max(0, -12.5) = 0
    assert pid.update(0.0) == pytest.approx(3.25)
    # Long under the limit: the integral never goes below zero and nor does the penalty.
    for _ in range(200):
        pid.update(0.0)
    assert pid.integral == 0.0 and pid.penalty == 0.0


def test_frozen_penalty_is_always_zero():
    f = FrozenPenalty()
    assert f.update(1e6) == 0.0 and f.penalty == 0.0


def test_surrogate_equals_the_formula_on_a_hand_built_batch():
    torch.manual_seed(0)
    cfg = PPOConfig(clip_ratio=0.2, ent_reg=0.01)
    ac = ActorCritic(2, 1, (8,), -0.5)
    obs = torch.randn(5, 2)
    act = torch.randn(5, 1)
    with torch.no_grad():
        logp_now = ac.pi.log_prob(obs, act)
    old = logp_now - torch.tensor([0.5, -0.5, 0.05, 0.0, 0.3])
    adv = torch.tensor([1.0, -1.0, 2.0, 0.5, -0.3])
    cadv = torch.tensor([0.2, 0.4, -0.1, 0.0, 1.0])
    batch = {"obs": obs, "act": act, "logp": old, "adv": adv, "cadv": cadv}
    penalty = 0.7
    loss, info = policy_loss(ac, batch, penalty, cfg)
    ratio = torch.exp(logp_now - old)
    surr = torch.min(ratio * adv, torch.clamp(ratio, 0.8, 1.2) * adv).mean()
    surr_c = (ratio * cadv).mean()
    ent = 0.5 + 0.5 * math.log(2 * math.pi) + (-0.5)  # Gaussian entropy with log std -0.5
    expected = -(surr + 0.01 * ent - penalty * surr_c) / (1 + penalty)
    assert float(loss.detach()) == pytest.approx(float(expected), rel=1e-5)
    assert info["Entropy"] == pytest.approx(ent, rel=1e-5)


def test_the_mean_penalty_charges_only_the_excess_over_the_action_bound():
    torch.manual_seed(0)
    ac = ActorCritic(2, 2, (8,), -0.5)
    obs = torch.randn(6, 2)
    with torch.no_grad():
        mean = ac.pi.distribution(obs).mean
        act = mean.clone()
        ac.pi.mu.bias1[0] += torch.tensor([3.0, 0.0])  # push entry 0 past the bound
        shifted = ac.pi.distribution(obs).mean
    zero = torch.zeros(6)
    batch = {"obs": obs, "act": act, "logp": zero, "adv": zero, "cadv": zero}
    off, _ = policy_loss(ac, batch, 0.0, PPOConfig(ent_reg=0.0))
    on, _ = policy_loss(ac, batch, 0.0, PPOConfig(ent_reg=0.0, mean_penalty=2.0))
    excess = torch.relu(shifted.abs() - 1.0).pow(2).sum(-1).mean()
    assert float(excess) > 1.0 and float((on - off).detach()) == pytest.approx(
        2.0 * float(excess), rel=1e-5
    )
    with pytest.raises(ValueError, match="mean_penalty=-1"):
        PPOConfig(mean_penalty=-1)


def test_bad_hyperparameters_name_the_field():
    with pytest.raises(ValueError, match="gamma=1.5"):
        PPOConfig(gamma=1.5)
    with pytest.raises(ValueError, match=r"pid_gains=\(0.1, -1.0, 0.0\) must be three gains"):
        PPOConfig(pid_gains=(0.1, -1.0, 0.0))
    with pytest.raises(ValueError, match="train_pi_iters=0"):
        PPOConfig(train_pi_iters=0)


def test_running_normaliser_matches_batch_statistics():
    from safegrasp.algos import RunningNormalizer

    rng = np.random.default_rng(0)
    data = rng.normal(3.0, 2.0, (1000, 2))
    norm = RunningNormalizer(2)
    for chunk in np.split(data, 10):
        norm.update(chunk)
    np.testing.assert_allclose(norm.mean, data.mean(0), rtol=1e-4)
    np.testing.assert_allclose(norm.var, data.var(0), rtol=1e-3)
    z = norm(data)
    assert abs(float(z.mean())) < 1e-3 and abs(float(z.std()) - 1.0) < 1e-2


def test_experts_route_each_observation_to_its_own_networks():
    torch.manual_seed(0)
    ac = ActorCritic(3, 2, (8,), -0.5, experts=3, expert_column=2)
    assert ac.pi.router.count == 3 and ac.pi.mu.weight0.shape == (3, 8, 3)
    obs = torch.tensor([[0.1, 0.2, 0.0], [0.1, 0.2, 1.0], [0.1, 0.2, 2.0]])
    before = ac.pi.distribution(obs).mean.clone()
    with torch.no_grad():  # change expert 1 only: only the second row may move
        for p in ac.pi.mu.parameters():
            p[1].add_(1.0)
        ac.pi.log_std[1].add_(1.0)
    dist = ac.pi.distribution(obs)
    assert torch.equal(dist.mean[[0, 2]], before[[0, 2]])
    assert not torch.allclose(dist.mean[1], before[1])
    assert torch.allclose(dist.stddev[1], torch.full((2,), math.exp(0.5)))
    assert torch.allclose(dist.stddev[0], torch.full((2,), math.exp(-0.5)))
    for i in range(3):  # one expert's row alone (a rollout step) goes straight to it: the same
        assert torch.equal(ac.pi.mu(obs[i : i + 1])[0], dist.mean[i])
    # a gradient from expert 0's samples reaches expert 0 alone
    ac.v(obs[:1]).sum().backward()
    grad = ac.v.weight0.grad
    assert grad[0].abs().sum() > 0 and grad[1:].abs().sum() == 0
    with pytest.raises(ValueError, match="expert_column=7"):
        ActorCritic(3, 2, (8,), -0.5, experts=2, expert_column=7)


def test_a_table_routes_several_values_to_one_expert():
    from safegrasp.algos.networks import expert_index

    torch.manual_seed(0)
    obs = torch.tensor([[0.1, 0.2, 0.0], [0.3, -0.2, 1.0], [0.1, 0.2, 2.0], [0.5, 0.5, 7.0]])
    np.testing.assert_array_equal(expert_index(obs, 2, 2, (0, 0, 1)), [0, 0, 1, 1])
    ac = ActorCritic(3, 2, (8,), -0.5, experts=2, expert_column=2, expert_table=(0, 0, 1))
    assert ac.pi.router.count == 2 and ac.pi.log_std.shape == (2, 2)
    mean = ac.pi.distribution(obs).mean
    with torch.no_grad():
        for k, rows in ((0, [0, 1]), (1, [2, 3])):  # values 0 and 1: expert 0; 2 (and up): 1
            assert torch.allclose(ac.pi.mu(obs[rows], k), mean[rows])
            assert torch.allclose(ac.v(obs[rows], k), ac.v(obs)[rows])
    learner = PPOLagrangian(3, 2, "cppo", PPOConfig(hidden_sizes=(8,)), 2, 2, (0, 0, 1))
    np.testing.assert_array_equal(learner.adv_groups(obs.numpy()), [0, 0, 1, 1])
    with pytest.raises(ValueError, match=r"expert_table=\[0, 2\] must name each of 2"):
        ActorCritic(3, 2, (8,), -0.5, experts=2, expert_column=2, expert_table=(0, 2))


@pytest.mark.parametrize("experts", [1, 3])
def test_a_rollout_step_gives_what_the_distribution_and_per_row_routing_give(experts):
    """A step finds its rows' experts once (one expert for all of them: a flat policy, one
    expert's batch, one row read in Python) and takes the Gaussian's sample and
    log-likelihood without a ``Normal``; the actions drawn, their log-probabilities and
    the values are those of the distribution and of routing each row on its own, to the
    bit."""
    ac = ActorCritic(3, 2, (8,), -0.5, experts=experts, expert_column=2)
    with torch.no_grad():
        rows = torch.tensor([[-0.5, -0.4], [-1.0, 0.2], [0.1, -2.0]])
        ac.pi.log_std.copy_(rows if experts > 1 else rows[1:2])
    one = torch.randn(64, 3, generator=torch.Generator().manual_seed(2))
    one[:, 2] = 1.0  # all in expert 1
    mixed = torch.tensor([[0.1, 0.2, 1.0], [0.3, -0.2, 2.0]])
    singles = [torch.tensor([[0.3, -0.1, v]]) for v in (-2.0, 0.5, 1.5, 2.5, 9.0)]
    assert isinstance(ac.pi.router.route(one), int)
    assert isinstance(ac.pi.router.route(mixed), int) == (experts == 1)
    for obs in (one, one[:1], mixed, *singles):
        torch.manual_seed(4)
        act, logp, v, vc = ac.step(obs)
        torch.manual_seed(4)
        with torch.no_grad():
            dist = ac.pi.distribution(obs)
            assert torch.equal(act, dist.sample())
            assert torch.equal(logp, dist.log_prob(act).sum(-1))
            assert torch.equal(ac.step(obs, True)[0], dist.mean)
            per_row = ac.pi.router.index(obs)  # a tensor: each row routed on its own
            assert torch.equal(v, ac.v(obs, per_row).squeeze(-1))
            assert torch.equal(vc, ac.vc(obs, per_row).squeeze(-1))
            assert all(torch.equal(a, b) for a, b in zip(ac.values(obs), (v, vc), strict=True))


@pytest.mark.parametrize("table", [(), (0, 0, 1, 2)])
def test_one_row_s_expert_found_in_python_is_the_tensor_rule_s(table):
    """:func:`row_expert` (a rollout step's row) rounds half to even, clips and looks up
    as :func:`expert_index` does; a value that is not finite is left to the tensors."""
    from safegrasp.algos.networks import expert_index, row_expert

    values = [-3.0, -0.5, -0.4, 0.0, 0.49, 0.5, 0.51, 1.5, 2.5, 3.5, 4.0, 9.0, 1e9]
    col = torch.tensor(values)[:, None]
    expected = expert_index(col, 0, 3, table).tolist()
    assert [row_expert(v, 3, table) for v in values] == expected
    assert len(set(expected)) == 3  # every expert, and the clipping, exercised
    assert all(row_expert(v, 3, table) is None for v in (math.nan, math.inf, -math.inf))


def test_a_one_row_update_of_the_normaliser_is_the_batch_formula_to_the_bit():
    """A rollout step's one row skips numpy's mean and variance (the row, and 0) and
    leaves the statistics exactly as the parallel update's formula gives them."""
    from safegrasp.algos import RunningNormalizer

    rng = np.random.default_rng(0)
    norm = RunningNormalizer(5)
    mean, var, count = norm.mean, norm.var, norm.count
    for x in rng.normal(3.0, 2.0, size=(50, 1, 5)).astype(np.float32):
        norm.update(x)
        x = x.astype(np.float64)
        delta, total = x.mean(0) - mean, count + 1
        mean = mean + delta * 1 / total
        var = (var * count + x.var(0) * 1 + delta**2 * count * 1 / total) / total
        count = total
        assert np.array_equal(norm.mean, mean) and np.array_equal(norm.var, var)
    assert norm.var.min() > 1.0  # the statistics moved from their start


def test_normaliser_passes_the_selector_entry_through():
    from safegrasp.algos import RunningNormalizer

    norm = RunningNormalizer(2, passthrough=(1,))
    norm.update(np.array([[10.0, 0.0], [20.0, 2.0], [30.0, 4.0]]))
    z = norm(np.array([[20.0, 2.0]]))
    assert z[0, 0] == pytest.approx(0.0, abs=1e-3) and z[0, 1] == 2.0


def test_fixed_rows_keep_their_own_statistics_through_a_checkpoint():
    from safegrasp.algos import RunningNormalizer

    source = RunningNormalizer(2, passthrough=(1,))
    source.update(np.array([[0.0, 0.0], [2.0, 1.0]]))  # mean 1, var 1
    norm = RunningNormalizer(2, passthrough=(1,))
    norm.load_state_dict(source.state_dict())
    norm.fix_rows(1, [0], source.state_dict())
    norm.update(np.array([[10.0, 2.0], [30.0, 2.0]]))  # only the running statistics move
    z = norm(np.array([[3.0, 0.0], [3.0, 2.0]]))
    assert z[0, 0] == pytest.approx(2.0, abs=1e-3)  # row of value 0: (3 - 1) / 1
    running = (3.0 - norm.mean[0]) / np.sqrt(norm.var[0] + 1e-8)
    assert z[1, 0] == pytest.approx(running, abs=1e-3) and running < 0  # the others: running
    again = RunningNormalizer(2, passthrough=(1,))
    again.load_state_dict(norm.state_dict())
    assert np.array_equal(again(np.array([[3.0, 0.0], [3.0, 2.0]])), z)


def test_centring_the_constant_entries_gives_them_a_scale_of_one_and_leaves_the_rest():
    """An entry that never varied (the training object's size) keeps its mean and gets a
    scale of 1: the training value still gives about 0, another one its difference,
    not a clipped +10; the entries that varied, and fixed rows' varied ones, stay."""
    from safegrasp.algos import RunningNormalizer

    rng = np.random.default_rng(0)
    rows = np.column_stack([rng.normal(0.0, 0.1, 500), np.full(500, 0.05), rng.normal(0, 1, 500)])
    norm = RunningNormalizer(3)
    norm.update(rows)
    norm.fix_rows(2, [0], norm.state_dict())  # the same statistics for rows of value 0
    probe = np.array([[0.1, 0.07, 3.0]])  # another object: 2 cm larger
    before = norm(probe)
    assert before[0, 1] == 10.0  # hundreds of deviations away, clipped
    assert norm.centre_constant() == [1]
    after = norm(probe)
    assert after[0, 1] == pytest.approx(0.02, abs=1e-6)
    assert norm(np.array([[0.1, 0.05, 3.0]]))[0, 1] == pytest.approx(0.0, abs=1e-6)
    assert after[0, 0] == before[0, 0]  # the entry that varied keeps its scale
    assert norm.fixed["var"][1] == 1.0 - norm.eps and norm.fixed["var"][0] < 0.1
    with pytest.raises(ValueError, match="min_std=0"):
        norm.centre_constant(0)


def test_cloning_fits_the_mean_to_the_demonstrations_and_leaves_the_rest():
    from safegrasp.algos import PPOLagrangian

    torch.manual_seed(0)
    learner = PPOLagrangian(3, 2, "cppo", PPOConfig(hidden_sizes=(16, 16)), 2, 2)
    learner.freeze_experts([0])
    obs = torch.cat([torch.randn(200, 2), torch.ones(200, 1)], 1)  # all rows: expert 1
    act = torch.tanh(obs[:, :2] @ torch.tensor([[1.0, -0.5], [0.5, 1.0]]))
    frozen = [p[0].clone() for p in learner.ac.pi.mu.parameters()]
    critic = [p.clone() for p in learner.ac.v.parameters()]
    log_std = learner.ac.pi.log_std.clone()
    before, after = learner.clone(obs, act, iters=300, lr=1e-2)
    assert after < 0.05 * before
    with torch.no_grad():
        assert ((learner.ac.pi.distribution(obs).mean - act) ** 2).sum(-1).mean() == pytest.approx(
            after
        )
    assert unchanged(frozen, [p[0] for p in learner.ac.pi.mu.parameters()])
    assert unchanged(critic, learner.ac.v.parameters())
    assert torch.equal(log_std, learner.ac.pi.log_std)
    with pytest.raises(ValueError, match="200 and 3"):
        learner.clone(obs, act[:3])


def test_an_update_without_the_policy_trains_only_the_critics():
    from safegrasp.algos import PPOLagrangian

    torch.manual_seed(0)
    learner = PPOLagrangian(2, 1, "cppo", PPOConfig(hidden_sizes=(8,), train_v_iters=5))
    n = 16
    batch = {
        "obs": torch.randn(n, 2),
        "act": torch.randn(n, 1),
        "adv": torch.randn(n),
        "cadv": torch.randn(n),
        "ret": torch.randn(n),
        "cret": torch.randn(n),
    }
    with torch.no_grad():
        batch["logp"] = learner.ac.pi.log_prob(batch["obs"], batch["act"])
    pi = [p.clone() for p in learner.ac.pi.parameters()]
    v = [p.clone() for p in learner.ac.v.parameters()]
    info = learner.update(batch, [30.0], policy=False)
    assert info["StopIter"] == 0
    assert unchanged(pi, learner.ac.pi.parameters())
    assert not unchanged(v, learner.ac.v.parameters())
    learner.update(batch, [30.0])
    assert not unchanged(pi, learner.ac.pi.parameters())


def _three_updates(**learner_args) -> tuple[torch.Tensor, dict, PPOLagrangian, dict]:
    """An expert learner (seed 0) after three updates on one fixed batch: its
    parameters end to end, the last update's diagnostics, the learner and the batch."""
    n = 64
    gen = torch.Generator().manual_seed(3)
    obs = torch.randn(n, 5, generator=gen)
    obs[:, -1] = torch.randint(0, 3, (n,), generator=gen).float()  # the phase column
    batch = {k: torch.randn(n, generator=gen) for k in ("adv", "cadv", "ret", "cret")}
    batch.update(obs=obs, act=torch.randn(n, 2, generator=gen))
    torch.manual_seed(0)
    config = PPOConfig(hidden_sizes=(16,))
    learner = PPOLagrangian(5, 2, "cppo", config, experts=3, **learner_args)
    with torch.no_grad():
        batch["logp"] = learner.ac.pi.log_prob(obs, batch["act"]) - 0.01
    for _ in range(3):
        info = learner.update(batch, [30.0])
    params = torch.cat([p.detach().flatten() for p in learner.ac.parameters()])
    return params, info, learner, batch


def test_the_multi_tensor_adam_updates_to_the_bit_as_the_per_tensor_one(monkeypatch):
    """The learner's optimisers take Adam's foreach step for speed; runs trained before
    (the per-tensor step, torch's CPU default) must still reproduce to the digit."""
    fast, _, learner, _ = _three_updates()
    assert all(opt.defaults["foreach"] for opt in (learner.pi_opt, *learner.critic_opts))
    per_tensor = torch.optim.Adam
    monkeypatch.setattr(
        torch.optim, "Adam", lambda params, **kw: per_tensor(params, **{**kw, "foreach": False})
    )
    slow, _, learner, _ = _three_updates()
    assert not learner.pi_opt.defaults["foreach"]
    assert torch.equal(fast, slow)


def test_the_critics_fit_beside_the_policy_to_the_bit_as_after_it(monkeypatch):
    """``concurrent`` (the default) fits each critic in a thread of its own during the
    policy's steps; the parameters and diagnostics are those of one after the other."""
    import threading

    threads = []
    fit = PPOLagrangian._fit_critic
    monkeypatch.setattr(
        PPOLagrangian,
        "_fit_critic",
        lambda self, k, batch: threads.append(threading.get_ident()) or fit(self, k, batch),
    )
    side, side_info, _, _ = _three_updates()
    assert len(threads) == 6 and threading.get_ident() not in threads
    threads.clear()
    after, after_info, _, _ = _three_updates(concurrent=False)
    assert threads == [threading.get_ident()] * 6
    assert torch.equal(side, after) and side_info == after_info


def test_the_critics_own_adams_step_and_save_as_one_adam_over_both():
    """Runs trained before each critic had its own Adam fitted both on their summed
    loss with one Adam; the parameters, and the checkpoint's optimiser state, are the same."""
    _, _, learner, batch = _three_updates()
    torch.manual_seed(0)
    ac = PPOLagrangian(5, 2, "cppo", PPOConfig(hidden_sizes=(16,)), experts=3).ac
    one = torch.optim.Adam(
        [*ac.v.parameters(), *ac.vc.parameters()], lr=learner.cfg.vf_lr, foreach=True
    )
    for _ in range(3 * learner.cfg.train_v_iters):
        one.zero_grad()
        v, vc = ac.v(batch["obs"]).squeeze(-1), ac.vc(batch["obs"]).squeeze(-1)
        (((v - batch["ret"]) ** 2).mean() + ((vc - batch["cret"]) ** 2).mean()).backward()
        one.step()
    for mine, theirs in zip(
        [*learner.ac.v.parameters(), *learner.ac.vc.parameters()],
        one.param_groups[0]["params"],
        strict=True,
    ):
        assert torch.equal(mine, theirs)
    saved, want = learner.state_dict()["vf_opt"], one.state_dict()
    assert (
        saved["param_groups"] == want["param_groups"]
        and saved["state"].keys() == want["state"].keys()
    )
    for i, entry in want["state"].items():
        assert all(torch.equal(saved["state"][i][name], value) for name, value in entry.items())
    learner.load_state_dict(learner.state_dict())  # back into the two
    assert learner.state_dict()["vf_opt"]["state"].keys() == want["state"].keys()
    with pytest.raises(ValueError, match="one group of"):
        learner.load_state_dict({**learner.state_dict(), "vf_opt": learner.state_dict()["pi_opt"]})


def test_the_demonstrations_weight_pulls_every_update_towards_them():
    from safegrasp.algos import PPOLagrangian

    torch.manual_seed(0)
    obs, act = torch.randn(64, 3), torch.full((64, 2), 0.8)
    batch = {"obs": torch.randn(32, 3), "act": torch.randn(32, 2), "adv": torch.randn(32)}
    batch.update(cadv=torch.randn(32), ret=torch.randn(32), cret=torch.randn(32))
    errors = {}
    for weight in (0.0, 5.0):
        torch.manual_seed(1)
        learner = PPOLagrangian(
            3, 2, "cppo", PPOConfig(hidden_sizes=(8,), target_kl=1.0, pi_lr=3e-3)
        )
        with torch.no_grad():
            batch["logp"] = learner.ac.pi.log_prob(batch["obs"], batch["act"])
        info = learner.update(batch, [1.0], demos=(obs, act, weight))
        errors[weight] = info["DemoError"]
    assert errors[5.0] < 0.5 * errors[0.0]


def unchanged(before, params) -> bool:
    """Whether every tensor of ``params`` still equals its copy in ``before``."""
    return all(torch.equal(a, b) for a, b in zip(before, params, strict=True))


def test_a_rollout_step_sees_every_change_of_the_stacked_weights():
    """The rollout's per-expert views of the stacked weights follow the optimiser's steps,
    ``load_state_dict``, pickling (a worker's copy) and new storages (``.double()``)."""
    import pickle

    torch.manual_seed(0)
    ac = ActorCritic(3, 2, (8,), -0.5, experts=2, expert_column=2)
    x = torch.tensor([[0.1, 0.2, 1.0]])

    def fresh(net):  # with gradients on: sliced anew, no views
        return net(x, 1).detach().squeeze(-1)

    before = ac.values(x)[0]
    opt = torch.optim.Adam(ac.v.parameters(), lr=0.1)
    ac.v(x).sum().backward()
    opt.step()
    after = ac.values(x)[0]
    assert not torch.equal(before, after) and torch.equal(after, fresh(ac.v))
    other = ActorCritic(3, 2, (8,), -0.5, experts=2, expert_column=2)
    other.values(x)  # its views made before the load
    other.load_state_dict(ac.state_dict())
    copy = pickle.loads(pickle.dumps(ac))
    for net in (other, copy):
        with torch.no_grad():
            net.v.bias1.add_(1.0)
        assert torch.allclose(net.values(x)[0], after + 1.0)
        assert torch.equal(net.step(x, True)[0], fresh(net.pi.mu))
    ac.double()  # new storages
    x = x.double()
    assert (
        torch.allclose(ac.values(x)[0], after.double()) and ac.values(x)[0].dtype == torch.float64
    )
