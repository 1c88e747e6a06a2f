"""Constrained Policy Optimization (Achiam, Held, Tamar and Abbeel, 2017).

One epoch's policy step solves, around the rollout policy's parameters,

    maximise  g . x   subject to   0.5 x' H x <= delta   and   c + b . x <= 0

with ``g`` and ``b`` the gradients of the reward and cost surrogates (the mean of
ratio x advantage), ``H`` the Fisher matrix (the Hessian of the mean KL from the
rollout policy), ``delta`` the trust region (``PPOConfig.target_kl``) and ``c``
how far the policy's episode cost is over the limit. The cost surrogate is a
per-step mean, while the limit is on the episode's total; the discounted sum of
per-step costs is ``1 / (1 - cost_gamma)`` times their mean, so ``c`` is
``(J_c - cost_lim) * (1 - cost_gamma)``. ``H^-1 g`` and ``H^-1 b`` come from
conjugate gradient with Fisher-vector products; :func:`cpo_step` solves the
problem's dual in closed form (the paper's appendix) and, when no step in the
trust region is feasible, takes the recovery step that most reduces the cost.
A backtracking line search then shrinks the step until the KL stays within
``delta``, the cost surrogate does not rise past what the constraint allows, and,
unless recovering, the reward surrogate improves. The critics learn as PPO's do.

Everything else is PPO-Lagrangian's: the networks, the critics and their
optimiser, the per-expert advantages, freezing and cloning
(:class:`~safegrasp.algos.ppo.PPOLagrangian`). The cloning term that PPO adds to
every update (``demos``) has no place in a trust-region step, so CPO refuses it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from safegrasp.algos.ppo import DemoBatch, PPOLagrangian

CG_ITERS = 10
CG_DAMPING = 0.1
"""Added to the Fisher-vector products (times the vector): keeps ``H`` positive definite."""
BACKTRACK_COEF = 0.8
BACKTRACK_ITERS = 10
EPS = 1e-8


def conjugate_gradient(hvp, g: torch.Tensor, iters: int = CG_ITERS) -> torch.Tensor:
    """``x`` with ``hvp(x) ~= g`` for a symmetric positive definite ``hvp`` (x starts at 0)."""
    x = torch.zeros_like(g)
    r, p = g.clone(), g.clone()
    rr = r @ r
    for _ in range(iters):
        if rr < 1e-12:
            break
        hp = hvp(p)
        alpha = rr / (p @ hp + EPS)
        x, r = x + alpha * p, r - alpha * hp
        rr_new = r @ r
        p, rr = r + (rr_new / rr) * p, rr_new
    return x


@dataclass(frozen=True)
class Step:
    """A CPO step in the parameters' space, and how it was found."""

    direction: torch.Tensor
    case: int
    """0: infeasible, recovery; 1, 2: the constraint shapes the step; 3: it does not (TRPO)."""
    nu: float
    """The cost constraint's multiplier (0 unless it shapes the step)."""


def cpo_step(
    g: torch.Tensor,
    b: torch.Tensor,
    hinv_g: torch.Tensor,
    hinv_b: torch.Tensor,
    c: float,
    delta: float,
) -> Step:
    """The solution of ``max g.x s.t. 0.5 x'Hx <= delta, c + b.x <= 0`` given ``H^-1 g``
    and ``H^-1 b``, by the dual of Achiam et al. (2017), appendix 10.2."""
    q, r, s = float(g @ hinv_g), float(g @ hinv_b), float(b @ hinv_b)
    if s <= EPS and c < 0:  # no cost gradient and feasible: the trust-region step
        return Step(math.sqrt(2 * delta / (q + EPS)) * hinv_g, 3, 0.0)
    a_ = q - r * r / (s + EPS)
    b_ = 2 * delta - c * c / (s + EPS)
    if c < 0 and b_ < 0:  # the whole trust region is feasible
        return Step(math.sqrt(2 * delta / (q + EPS)) * hinv_g, 3, 0.0)
    if c >= 0 and b_ < 0:  # no feasible point in the trust region: recover
        return Step(-math.sqrt(2 * delta / (s + EPS)) * hinv_b, 0, 0.0)
    case = 2 if c < 0 else 1
    # The dual's two pieces (g is the surrogate's ascent direction, so the signs of r
    # are those of the paper's derivation, not of implementations that take g of the
    # loss): nu = (lam c + r) / s > 0 for lam in range_a, nu = 0 for lam in range_b.
    edge = -r / c if c != 0 else math.inf
    if c < 0:
        range_a, range_b = (0.0, edge), (edge, math.inf)
    else:
        range_a, range_b = (max(0.0, edge), math.inf), (0.0, edge)

    def clamp(x: float, bounds: tuple[float, float]) -> float:
        return max(bounds[0], min(bounds[1], x))

    lam_a = clamp(math.sqrt(max(a_, 0.0) / (b_ + EPS)), range_a)
    lam_b = clamp(math.sqrt(q / (2 * delta)), range_b)
    f_a = -0.5 * (a_ / (lam_a + EPS) + b_ * lam_a) + r * c / (s + EPS)
    f_b = -0.5 * (q / (lam_b + EPS) + 2 * delta * lam_b)
    lam = lam_a if f_a >= f_b else lam_b
    nu = max(0.0, lam * c + r) / (s + EPS)
    return Step((hinv_g - nu * hinv_b) / (lam + EPS), case, nu)


class CPO(PPOLagrangian):
    """CPO's policy step on PPO-Lagrangian's networks and critics (see the module)."""

    def __init__(self, obs_dim: int, act_dim: int, algo: str = "cpo", *args, **kwargs) -> None:
        super().__init__(obs_dim, act_dim, "ppo", *args, **kwargs)  # no multiplier of its own
        self.algo = "cpo"
        self.nu = 0.0
        self._cost = 0.0

    @property
    def penalty(self) -> float:
        """The cost constraint's multiplier in the last step (``Penalty`` in the logs)."""
        return self.nu

    def update(self, batch, episode_costs, policy=True, demos=None) -> dict[str, float]:
        if demos is not None:
            raise ValueError("CPO has no behaviour-cloning term: train it without demos")
        if episode_costs:
            self._cost = float(sum(episode_costs) / len(episode_costs))
        return super().update(batch, episode_costs, policy, None)

    def _fit_policy(self, batch, penalty: float, policy: bool, demos: DemoBatch | None):
        pi, cfg = self.ac.pi, self.cfg
        params = [p for p in pi.parameters() if p.requires_grad]
        obs, act, old_logp = batch["obs"], batch["act"], batch["logp"]
        with torch.no_grad():
            old = pi.distribution(obs)
            old_mean, old_std = old.mean.clone(), old.stddev.clone()

        def surrogates() -> tuple[torch.Tensor, torch.Tensor]:
            ratio = torch.exp(pi.distribution(obs).log_prob(act).sum(-1) - old_logp)
            return (ratio * batch["adv"]).mean(), (ratio * batch["cadv"]).mean()

        def kl() -> torch.Tensor:
            new = pi.distribution(obs)
            return (
                torch.distributions.kl_divergence(
                    torch.distributions.Normal(old_mean, old_std), new
                )
                .sum(-1)
                .mean()
            )

        surr, surr_cost = surrogates()
        loss_old = -surr.detach()
        info = {
            "KL": 0.0,
            "SurrCost": float(surr_cost.detach()),
            "Entropy": float(old.entropy().sum(-1).mean()),
        }
        if not policy or not params:
            return loss_old, loss_old, 0, {**info, "CPOCase": -1.0}
        g = _flat_grad(surr, params, retain_graph=True)
        b = _flat_grad(surr_cost, params)

        def hvp(v: torch.Tensor) -> torch.Tensor:
            flat = _flat_grad(kl(), params, create_graph=True)
            return _flat_grad(flat @ v, params) + CG_DAMPING * v

        c = (self._cost - cfg.cost_lim) * (1.0 - cfg.cost_gamma)
        step = cpo_step(
            g, b, conjugate_gradient(hvp, g), conjugate_gradient(hvp, b), c, cfg.target_kl
        )
        self.nu = step.nu
        start = torch.cat([p.detach().flatten() for p in params])
        surr_old, cost_old = float(surr.detach()), float(surr_cost.detach())
        taken = 0
        for k in range(BACKTRACK_ITERS):
            self._set(params, start + BACKTRACK_COEF**k * step.direction)
            with torch.no_grad():
                new_surr, new_cost = surrogates()
                new_kl = float(kl())
            cost_ok = float(new_cost) - cost_old <= max(-c, 0.0)
            reward_ok = step.case == 0 or float(new_surr) >= surr_old
            if new_kl <= cfg.target_kl and cost_ok and reward_ok:
                taken = k + 1
                break
        else:
            self._set(params, start)  # no acceptable step: the policy stays
        with torch.no_grad():
            new_surr, new_cost = surrogates()
            info.update(KL=float(kl()), SurrCost=float(new_cost), CPOCase=float(step.case))
        return loss_old, -new_surr, taken, info

    @staticmethod
    def _set(params: list[torch.Tensor], flat: torch.Tensor) -> None:
        with torch.no_grad():
            i = 0
            for p in params:
                p.copy_(flat[i : i + p.numel()].view_as(p))
                i += p.numel()


def _flat_grad(y: torch.Tensor, params: list[torch.Tensor], **kwargs) -> torch.Tensor:
    """The gradient of ``y`` in ``params``, flattened into one vector; a parameter ``y``
    does not use (an expert of a hierarchical policy with no rows in the batch) gets 0."""
    grads = torch.autograd.grad(y, params, allow_unused=True, **kwargs)
    return torch.cat(
        [
            (torch.zeros_like(p) if g is None else g).flatten()
            for g, p in zip(grads, params, strict=True)
        ]
    )
