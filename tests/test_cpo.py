"""CPO's step, checked by hand on small quadratic problems, and on the toy CMDP."""

import itertools
import math

import numpy as np
import pytest
import torch
from test_learning import COST_LIMIT, mean_cost, toy_config

from safegrasp.algos import make_learner
from safegrasp.algos.cpo import conjugate_gradient, cpo_step
from safegrasp.config import DemosConfig
from safegrasp.logger import read_csv
from safegrasp.train import TrainConfig, train

H = torch.tensor([[1.0, 0.0], [0.0, 4.0]])
DELTA = 0.02


def _step(g, b, c):
    g, b = torch.tensor(g), torch.tensor(b)
    hinv = torch.linalg.inv(H)
    return cpo_step(g, b, hinv @ g, hinv @ b, c, DELTA)


def _best_on_a_grid(g, b, c, n=801):
    """The best feasible point of the problem by brute force: a fine grid over the
    trust region (``0.5 x'Hx <= delta``) kept where ``c + b.x <= 0``."""
    radius = math.sqrt(2 * DELTA)
    xs = np.linspace(-radius, radius, n)
    best, where = -math.inf, None
    for x0, x1 in itertools.product(xs, xs / 2):
        x = np.array([x0, x1])
        if 0.5 * x @ H.numpy() @ x <= DELTA and c + np.dot(b, x) <= 0:
            value = np.dot(g, x)
            if value > best:
                best, where = value, x
    return best, where


def test_conjugate_gradient_solves_a_positive_definite_system():
    a = torch.tensor([[4.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 2.0]])
    g = torch.tensor([1.0, -2.0, 0.5])
    x = conjugate_gradient(lambda v: a @ v, g, iters=10)
    torch.testing.assert_close(a @ x, g, atol=1e-5, rtol=1e-5)


def test_a_feasible_problem_whose_constraint_does_not_bind_takes_the_trust_region_step():
    step = _step([1.0, 1.0], [1.0, 0.0], c=-1.0)  # far under the limit
    x = step.direction
    assert step.case == 3 and step.nu == 0.0
    hinv_g = torch.linalg.inv(H) @ torch.tensor([1.0, 1.0])
    torch.testing.assert_close(
        x, math.sqrt(2 * DELTA / float(torch.tensor([1.0, 1.0]) @ hinv_g)) * hinv_g
    )
    assert float(0.5 * x @ H @ x) == pytest.approx(DELTA)  # on the trust region's edge


@pytest.mark.parametrize("c", [-0.1, 0.05])
def test_a_binding_constraint_gives_the_problem_s_optimum(c):
    g, b = [1.0, 1.0], [1.0, 0.0]  # the reward pulls along both axes, the cost along x0
    step = _step(g, b, c)
    x = step.direction.numpy()
    assert step.case in (1, 2) and step.nu > 0
    assert c + np.dot(b, x) == pytest.approx(0.0, abs=1e-4)  # on the cost constraint
    assert 0.5 * x @ H.numpy() @ x == pytest.approx(DELTA, rel=1e-3)  # and the trust region
    best, _ = _best_on_a_grid(np.array(g), np.array(b), c)
    assert np.dot(g, x) == pytest.approx(best, abs=2e-3)


def test_an_infeasible_problem_takes_the_recovery_step_down_the_cost():
    c = 1.0  # so far over the limit that no point of the trust region meets it
    step = _step([1.0, 1.0], [1.0, 0.5], c)
    hinv_b = torch.linalg.inv(H) @ torch.tensor([1.0, 0.5])
    s = float(torch.tensor([1.0, 0.5]) @ hinv_b)
    assert step.case == 0
    torch.testing.assert_close(step.direction, -math.sqrt(2 * DELTA / s) * hinv_b)
    x = step.direction
    assert float(0.5 * x @ H @ x) == pytest.approx(DELTA)
    assert float(torch.tensor([1.0, 0.5]) @ x) < 0  # the cost falls


def test_an_update_keeps_the_step_within_the_trust_region():
    torch.manual_seed(0)
    learner = make_learner("cpo", 3, 2, None)
    n = 256
    obs, act = torch.randn(n, 3), torch.randn(n, 2)
    with torch.no_grad():
        logp = learner.ac.pi.log_prob(obs, act)
    batch = {"obs": obs, "act": act, "logp": logp, "adv": torch.randn(n), "cadv": torch.randn(n)}
    batch.update(ret=torch.randn(n), cret=torch.randn(n))
    info = learner.update(batch, [30.0])  # over the limit of 25
    assert info["KL"] <= learner.cfg.target_kl + 1e-6 and info["CPOCase"] in (0.0, 1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="no behaviour-cloning term"):
        learner.update(batch, [30.0], demos=(obs, act, 1.0))
    with pytest.raises(ValueError, match="CPO has no behaviour-cloning term"):
        TrainConfig(algo="cpo", demos=DemosConfig(episodes=3))


def test_cpo_keeps_the_toy_limit_and_learns(tmp_path):
    """Measured on seeds 0-2: CPO's mean cost over epochs 10-59 was 2.61-2.91 against
    the limit of 3 (PPO's: 9.8-10) and its last return 5.3-5.4, near the constrained
    optimum of 10 * sqrt(0.3) = 5.48."""
    train(toy_config("cpo", tmp_path / "cpo", epochs=60), progress=False)
    cost = mean_cost(tmp_path / "cpo")
    rows = read_csv(tmp_path / "cpo" / "progress.csv")
    assert 0.6 * COST_LIMIT <= cost <= 1.1 * COST_LIMIT, cost
    assert rows[-1]["AverageEpRet"] > 4.5, rows[-1]["AverageEpRet"]


def test_compare_puts_cpo_in_table_2(tmp_path):
    from dataclasses import replace

    from test_learning import _lift_config

    from safegrasp.report.compare import compare

    base = replace(_lift_config(tmp_path / "unused", 1), policy="flat")
    report = compare(["cpo"], 1, 100, tmp_path, ["cube"], episodes=1, base=base, progress=False)
    assert "| cpo |" in report.read_text()


def test_cpo_trains_the_hierarchical_recipe(tmp_path):
    """An expert with no rows in a batch gets a zero gradient, not an error."""
    from dataclasses import replace

    from test_learning import _lift_config

    cfg = replace(_lift_config(tmp_path / "h", 2), algo="cpo")
    assert cfg.policy == "hierarchical"
    train(cfg, progress=False)
    rows = read_csv(tmp_path / "h" / "progress.csv")
    assert len(rows) == 2 and all(np.isfinite(r["KL"]) for r in rows)
