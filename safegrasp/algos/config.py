"""Hyperparameters of the learners; the defaults are the paper's (§5.2).

Those are the defaults of OpenAI's safety-starter-agents ``run_polopt_agent``
with the paper's overrides. Every field is validated; a wrong value names the
field and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

ALGOS = ("ppo", "cppo", "pid")
"""ppo: penalty frozen at zero; cppo: PPO-Lagrangian (the paper's cPPO); pid: PID-Lagrangian."""
COST_SURROGATES = ("unclipped", "clipped")
ADV_SCOPES = ("batch", "expert")


@dataclass(frozen=True)
class PPOConfig:
    """PPO-Clip with an optional Lagrange multiplier on the episode cost."""

    hidden_sizes: tuple[int, ...] = (64, 64)
    """Hidden layers of the actor and of each critic (tanh)."""
    log_std_init: float = -0.5
    """Initial state-independent log standard deviation of the Gaussian policy."""
    log_std_init_dims: tuple[float, ...] = ()
    """Initial log standard deviation per action dimension, in place of ``log_std_init``
    (e.g. more exploration on one dimension only); empty: ``log_std_init`` on every one."""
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
    """Weight of ``-mean_penalty * sum((|mean| - mean_limit)_+^2)`` in the policy
    objective (ours; 0, the reference's, is off): keeps the Gaussian's mean near the
    action box, where the noise still samples both signs. A mean far past the bound is
    a deterministic policy on that entry (a carry pinned against a workspace wall)."""
    mean_limit: float = 1.0
    """Where the mean penalty starts (the action box's half-width, 1 for safegrasp)."""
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
    """Policy iterations stop once the KL exceeds ``kl_stop_factor * target_kl``."""
    kl_stop_factor: float = 1.2
    """The reference's early-stopping factor."""
    train_pi_iters: int = 80
    """Full-batch policy gradient steps per epoch (at most)."""
    train_v_iters: int = 80
    """Full-batch critic steps per epoch."""
    cost_surrogate: str = "unclipped"
    """"unclipped" (the reference: mean of ratio * cost advantage) or "clipped" (PPO-style)."""
    adv_scope: str = "expert"
    """Over what the reward advantages are standardised (and the cost advantages centred):
    "expert" (ours), each expert network's rows on their own, as the paper's separate
    per-phase PPO learners would, so that one phase's advantage scale does not set
    another's step size; or "batch", the reference's, over all rows. With one network
    (a flat policy: the paper's cPPO) the two are the same. Until session 13 the
    default was "batch"; hierarchical results measured before then used it."""
    fused_adam: bool = False
    """Adam's steps by torch's fused kernel (one per tensor; ``fused=True``) rather than its
    multi-tensor loop (``foreach``): a critic's 80 steps in about 0.9 of the time, but
    the parameters differ in the last bits (about 1e-7 after 80 steps), so a different
    run from one without it. Off: every run before session 24 reproduces."""
    cost_window: int = 1
    """Epochs of completed-episode costs averaged for J_c; 1 is the reference's per-epoch mean."""
    pid_kp: float = 0.1
    """PID-Lagrangian proportional gain (per unit of cost above the limit)."""
    pid_ki: float = 0.01
    """PID-Lagrangian integral gain."""
    pid_kd: float = 0.01
    """PID-Lagrangian derivative gain."""
    pid_ema: float = 0.9
    """Smoothing of the cost fed to the P and D terms (exponential moving average weight)."""
    pid_max: float = 100.0
    """Upper bound on the PID multiplier."""

    def __post_init__(self) -> None:
        positive = (
            "pi_lr",
            "vf_lr",
            "penalty_lr",
            "clip_ratio",
            "target_kl",
            "kl_stop_factor",
            "reward_scale",
        )
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0")
        for name in ("gamma", "lam", "cost_gamma", "cost_lam"):
            if not (0.0 <= getattr(self, name) <= 1.0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be in [0, 1]")
        for name in (
            "ent_reg",
            "mean_penalty",
            "mean_limit",
            "cost_lim",
            "penalty_init",
            "pid_kp",
            "pid_ki",
            "pid_kd",
            "pid_max",
        ):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if not (0.0 <= self.pid_ema < 1.0):
            raise ValueError(f"pid_ema={self.pid_ema!r} must be in [0, 1)")
        for name in ("train_pi_iters", "train_v_iters", "cost_window"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)!r} must be an integer >= 1")
        if not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise ValueError(f"hidden_sizes={self.hidden_sizes!r} must be positive layer widths")
        if not all(math.isfinite(v) for v in self.log_std_init_dims):
            raise ValueError(f"log_std_init_dims={self.log_std_init_dims!r} must be finite")
        if not isinstance(self.fused_adam, bool):
            raise ValueError(f"fused_adam={self.fused_adam!r} must be true or false")
        if self.adv_scope not in ADV_SCOPES:
            raise ValueError(f"adv_scope={self.adv_scope!r}; allowed: {list(ADV_SCOPES)}")
        if self.cost_surrogate not in COST_SURROGATES:
            raise ValueError(
                f"cost_surrogate={self.cost_surrogate!r}; allowed: {list(COST_SURROGATES)}"
            )

    @property
    def initial_log_std(self) -> float | tuple[float, ...]:
        """What the actor's log std starts at: ``log_std_init_dims`` if given, else ``log_std_init``."""
        return self.log_std_init_dims or self.log_std_init
