"""Actor and critics: Gaussian MLP policy, separate reward and cost value networks."""

from __future__ import annotations

import torch
from torch import nn
from torch.distributions import Normal


def mlp(sizes: list[int], activation=nn.Tanh) -> nn.Sequential:
    """Fully connected layers with ``activation`` between them (none after the last)."""
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(activation())
    return nn.Sequential(*layers)


class GaussianActor(nn.Module):
    """A diagonal Gaussian policy with a state-independent log standard deviation."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: tuple[int, ...], log_std_init: float):
        super().__init__()
        self.mu = mlp([obs_dim, *hidden, act_dim])
        self.log_std = nn.Parameter(torch.full((act_dim,), float(log_std_init)))

    def distribution(self, obs: torch.Tensor) -> Normal:
        """The action distribution at ``obs`` (batch, obs_dim)."""
        return Normal(self.mu(obs), self.log_std.exp())

    def log_prob(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        """Log-likelihood of ``act`` (batch, act_dim) summed over action dimensions."""
        return self.distribution(obs).log_prob(act).sum(-1)


class ActorCritic(nn.Module):
    """The policy and the two critics (reward value ``v``, cost value ``vc``)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: tuple[int, ...], log_std_init: float):
        super().__init__()
        self.pi = GaussianActor(obs_dim, act_dim, hidden, log_std_init)
        self.v = mlp([obs_dim, *hidden, 1])
        self.vc = mlp([obs_dim, *hidden, 1])

    @torch.no_grad()
    def step(self, obs: torch.Tensor, deterministic: bool = False):
        """Action, its log-probability and both values at ``obs`` (batch, obs_dim)."""
        dist = self.pi.distribution(obs)
        act = dist.mean if deterministic else dist.sample()
        return act, dist.log_prob(act).sum(-1), self.v(obs).squeeze(-1), self.vc(obs).squeeze(-1)

    @torch.no_grad()
    def values(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reward and cost values at ``obs``."""
        return self.v(obs).squeeze(-1), self.vc(obs).squeeze(-1)
