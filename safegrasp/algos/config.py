"""Hyperparameters of the learners; the defaults are the paper's (§5.2).

Those are the defaults of OpenAI's safety-starter-agents ``run_polopt_agent``
with the paper's overrides. Every field is validated; a wrong value names the
field and what is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass

ALGOS = ("ppo", "cppo", "pid", "cpo")
"""ppo: penalty frozen at zero; cppo: PPO-Lagrangian (the paper's cPPO); pid: PID-Lagrangian;
cpo: Constrained Policy Optimization (``safegrasp.algos.registry.LEARNERS``)."""
MULTIPLIER_FIELDS = {"cppo": ("penalty_lr", "penalty_init"), "pid": ("pid_gains",)}
"""The :class:`PPOConfig` fields that only this learner's multiplier reads
(``safegrasp.algos.ppo.make_multiplier``)."""
KL_STOP_FACTOR = 1.2
"""The reference's early stop: policy iterations end once the KL exceeds this x ``target_kl``."""
MEAN_LIMIT = 1.0
"""Where :attr:`PPOConfig.mean_penalty` starts: the action box's half-width."""
PID_EMA = 0.9
"""Smoothing of the cost fed to PID-Lagrangian's P and D terms (moving-average weight)."""
PID_MAX = 100.0
"""Upper bound on the PID multiplier."""


@dataclass(frozen=True)
class PPOConfig:
    """PPO-Clip with an optional Lagrange multiplier on the episode cost."""

    hidden_sizes: tuple[int, ...] = (64, 64)
    """Hidden layers of the actor and of each critic (tanh)."""
    log_std_init: float = -0.5
    """Initial state-independent log standard deviation of the Gaussian policy."""
    pi_lr: float = 3e-4
    """Adam learning rate of the policy."""
    vf_lr: float = 1e-3
    """Adam learning rate of the reward and cost critics."""
    penalty_lr: float = 5e-2
    """Adam learning rate of the Lagrange multiplier's parameter (cppo)."""
    gamma: float = 0.99
    """Reward discount."""
    lam: float = 0.97
    """Reward GAE lambda."""
    cost_gamma: float = 0.99
    """Cost discount."""
    cost_lam: float = 0.97
    """Cost GAE lambda."""
    ent_reg: float = 0.01
    """Entropy bonus weight in the policy objective."""
    mean_penalty: float = 0.0
    """Weight of ``-mean_penalty * sum((|mean| - MEAN_LIMIT)_+^2)`` in the policy
    objective (ours; 0, the reference's, is off): keeps the Gaussian's mean near the
    action box, where the noise still samples both signs. A mean far past the bound is
    a deterministic policy on that entry (a carry pinned against a workspace wall)."""
    reward_scale: float = 1.0
    """Factor on the rewards the learner sees (its critic's targets; the advantages are
    standardised anyway; ours, 1: the reference). The critic's Adam steps have a fixed
    size, so returns of -50 to -100 (Place: 150 steps of about -0.5) take it hundreds of
    epochs to reach; meanwhile its errors, not the rewards, set the advantages."""
    cost_lim: float = 25.0
    """Constraint threshold d on the mean undiscounted episode cost."""
    penalty_init: float = 1.0
    """Initial penalty: softplus(param) starts here (cppo)."""
    clip_ratio: float = 0.2
    """PPO's likelihood-ratio clip."""
    target_kl: float = 0.01
    """Policy iterations stop once the KL exceeds ``KL_STOP_FACTOR * target_kl``."""
    train_pi_iters: int = 80
    """Full-batch policy gradient steps per epoch (at most)."""
    train_v_iters: int = 80
    """Full-batch critic steps per epoch."""
    pid_gains: tuple[float, float, float] = (0.1, 0.01, 0.01)
    """PID-Lagrangian's gains (kp, ki, kd), per unit of episode cost above the limit."""

    def __post_init__(self) -> None:
        for name in ("pi_lr", "vf_lr", "penalty_lr", "clip_ratio", "target_kl", "reward_scale"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0")
        for name in ("gamma", "lam", "cost_gamma", "cost_lam"):
            if not (0.0 <= getattr(self, name) <= 1.0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be in [0, 1]")
        for name in ("ent_reg", "mean_penalty", "cost_lim", "penalty_init"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if len(self.pid_gains) != 3 or min(self.pid_gains) < 0:
            raise ValueError(f"pid_gains={self.pid_gains!r} must be three gains (kp, ki, kd) >= 0")
        for name in ("train_pi_iters", "train_v_iters"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)!r} must be an integer >= 1")
        if not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise ValueError(f"hidden_sizes={self.hidden_sizes!r} must be positive layer widths")
