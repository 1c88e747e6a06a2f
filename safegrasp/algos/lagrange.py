"""Lagrange multipliers for the constraint J_c(pi) <= d (paper eq. 2).

The policy maximises ``J_r - penalty * J_c``; the multiplier rises while the
episode cost exceeds the limit and falls otherwise. Each class takes the mean
episode cost of the epoch as an argument (never reads it from a logger) and
keeps its state in ``state_dict`` for checkpoints.
"""

from __future__ import annotations

import copy
import math

import torch


class Lagrange:
    """The safety-starter-agents multiplier: ``penalty = softplus(param)``.

    Once per epoch, before the policy step, ``param`` takes one Adam step on
    the loss ``-param * (J_c - d)``: gradient ascent on the constraint
    violation. softplus keeps the penalty >= 0.
    """

    def __init__(self, cost_limit: float, penalty_init: float, lr: float) -> None:
        self.cost_limit = float(cost_limit)
        init = max(float(penalty_init), 1e-8)
        self.param = torch.nn.Parameter(torch.tensor(math.log(math.expm1(init))))
        self.optimizer = torch.optim.Adam([self.param], lr=lr)

    @property
    def penalty(self) -> float:
        """Current multiplier, >= 0."""
        return float(torch.nn.functional.softplus(self.param.detach()))

    def update(self, mean_episode_cost: float) -> float:
        """One Adam step on ``-param * (J_c - d)``; returns the new penalty."""
        self.optimizer.zero_grad()
        loss = -self.param * (float(mean_episode_cost) - self.cost_limit)
        loss.backward()
        self.optimizer.step()
        return self.penalty

    def state_dict(self) -> dict:
        # A copy: Adam's state_dict shares its moment tensors with the optimizer.
        return {
            "param": self.param.detach().clone(),
            "optimizer": copy.deepcopy(self.optimizer.state_dict()),
        }

    def load_state_dict(self, state: dict) -> None:
        with torch.no_grad():
            self.param.copy_(state["param"])
        self.optimizer.load_state_dict(state["optimizer"])


class FrozenPenalty:
    """Plain PPO: the multiplier frozen at zero, so the cost never enters the objective."""

    penalty = 0.0

    def update(self, mean_episode_cost: float) -> float:
        return 0.0

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass


class PIDLagrange:
    """PID-Lagrangian (Stooke, Achiam and Abbeel, 2020).

    With error ``e_k = J_c - d``:

    * I: ``I_k = max(0, I_{k-1} + ki * e_k)``, kept non-negative (anti-windup);
    * P: ``kp * (ema(J_c) - d)``, on a smoothed cost;
    * D: ``kd * max(0, ema(J_c)_k - ema(J_c)_{k-1})``, only against rising cost;
    * ``penalty = clip(P + I + D, 0, max)``.
    """

    def __init__(
        self,
        cost_limit: float,
        kp: float,
        ki: float,
        kd: float,
        ema: float,
        maximum: float,
        penalty_init: float = 0.0,
    ) -> None:
        self.cost_limit = float(cost_limit)
        self.kp, self.ki, self.kd, self.ema, self.maximum = kp, ki, kd, ema, maximum
        self.integral = float(penalty_init)
        self.smoothed: float | None = None
        self.penalty = float(penalty_init)
        self.terms = {"p": 0.0, "i": self.integral, "d": 0.0}

    def update(self, mean_episode_cost: float) -> float:
        """Advance one epoch with the epoch's mean episode cost; returns the new penalty."""
        cost = float(mean_episode_cost)
        error = cost - self.cost_limit
        self.integral = max(0.0, self.integral + self.ki * error)
        previous = cost if self.smoothed is None else self.smoothed
        self.smoothed = (
            cost if self.smoothed is None else self.ema * self.smoothed + (1 - self.ema) * cost
        )
        p = self.kp * (self.smoothed - self.cost_limit)
        d = self.kd * max(0.0, self.smoothed - previous)
        self.terms = {"p": p, "i": self.integral, "d": d}
        self.penalty = min(max(0.0, p + self.integral + d), self.maximum)
        return self.penalty

    def state_dict(self) -> dict:
        return {"integral": self.integral, "smoothed": self.smoothed, "penalty": self.penalty}

    def load_state_dict(self, state: dict) -> None:
        self.integral = float(state["integral"])
        self.smoothed = None if state["smoothed"] is None else float(state["smoothed"])
        self.penalty = float(state["penalty"])
