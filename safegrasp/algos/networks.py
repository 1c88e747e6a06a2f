"""Actor and critics: Gaussian MLP policy, separate reward and cost value networks."""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
import torch.nn.functional as F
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


def run_mlp(net: nn.Module, x: torch.Tensor) -> torch.Tensor:
    """``net(x)`` for an :func:`mlp` without ``nn.Module``'s call machinery (no hooks), a
    half of a small network's time at one row: the same ops, the same results."""
    if not isinstance(net, nn.Sequential):
        return net(x)
    for layer in net._modules.values():
        params = layer._parameters
        if type(layer) is nn.Linear:
            x = F.linear(x, params["weight"], params["bias"])
        elif type(layer) is nn.Tanh:
            x = torch.tanh(x)
        else:
            x = layer(x)
    return x


def normal_log_prob(value: torch.Tensor, mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """The log density of a Gaussian at ``value``, by :class:`torch.distributions.Normal`'s
    formula (the same ops in the same order, so the same bits)."""
    return -((value - mean) ** 2) / (2 * std**2) - std.log() - math.log(math.sqrt(2 * math.pi))


LogStd = float | Sequence[float]
"""An initial log std: one value for every action dimension, or one per dimension."""


def initial_log_std(act_dim: int, init: LogStd, count: int = 0) -> torch.Tensor:
    """The starting log std: ``init`` on every dimension, or one value per dimension;
    with ``count`` one row per expert."""
    if isinstance(init, (int, float)):
        values = torch.full((act_dim,), float(init))
    else:
        values = torch.as_tensor([float(v) for v in init])
        if values.shape != (act_dim,):
            raise ValueError(
                f"log_std_init_dims={list(init)!r} has {values.numel()} values; the action has {act_dim}"
            )
    return values.repeat(count, 1) if count else values


class GaussianActor(nn.Module):
    """A diagonal Gaussian policy with a state-independent log standard deviation.

    Its distributions skip torch's argument checks (``validate_args=False``): the
    scale is an exponential, positive by construction, and the checks ran on every
    rollout step; samples and log-likelihoods are unchanged."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: tuple[int, ...], log_std_init: LogStd):
        super().__init__()
        self.mu = mlp([obs_dim, *hidden, act_dim])
        self.log_std = nn.Parameter(initial_log_std(act_dim, log_std_init))

    def distribution(self, obs: torch.Tensor) -> Normal:
        """The action distribution at ``obs`` (batch, obs_dim)."""
        return Normal(self.mu(obs), self.log_std.exp(), validate_args=False)

    def log_prob(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        """Log-likelihood of ``act`` (batch, act_dim) summed over action dimensions."""
        return self.distribution(obs).log_prob(act).sum(-1)


Table = Sequence[int]
"""Which expert each value of the selecting entry goes to (value ``k``: expert
``table[k]``); empty: value ``k`` is expert ``k``, one expert per value."""


def expert_index(obs: torch.Tensor, column: int, count: int, table: Table = ()) -> torch.Tensor:
    """The expert of each observation: entry ``column`` rounded, clipped to ``[0, count)``,
    or with ``table`` clipped to its values and looked up in it."""
    if not table:
        return obs[..., column].round().clamp(0, count - 1).long()
    value = obs[..., column].round().clamp(0, len(table) - 1).long()
    return torch.as_tensor(tuple(table), dtype=torch.long)[value]


def row_expert(value: float, count: int, table: Table = ()) -> int | None:
    """:func:`expert_index` of one row whose entry is ``value``, in Python rather than
    torch's ops (a rollout step's row; the same rule: rounded half to even, clipped,
    looked up in ``table``); None if ``value`` is not finite."""
    if not math.isfinite(value):
        return None
    if not table:
        return min(max(round(value), 0), count - 1)
    return table[min(max(round(value), 0), len(table) - 1)]


def _sole(idx: torch.Tensor) -> int | None:
    """The one value of ``idx`` (1-D), or None if it holds none or several."""
    if idx.numel() == 1 or (idx.numel() and bool((idx == idx[0]).all())):
        return int(idx[0])
    return None


class Experts(nn.Module):
    """``count`` networks of the same shape; each observation is passed to the one its
    entry ``column`` names, through ``table`` if given (a hard mixture: an expert learns
    only from its own inputs)."""

    def __init__(self, members: list[nn.Module], column: int, table: Table = ()) -> None:
        super().__init__()
        self.members = nn.ModuleList(members)
        self.column = column
        self.table = tuple(table)

    def index(self, obs: torch.Tensor) -> torch.Tensor:
        """The expert of each row of ``obs`` (..., obs_dim), flattened to one dimension."""
        flat = obs.reshape(-1, obs.shape[-1])
        return expert_index(flat, self.column, len(self.members), self.table)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        idx = self.index(obs)
        k = _sole(idx)
        if k is not None:  # one expert (a rollout step): directly
            return self.members[k](obs)
        flat = obs.reshape(-1, obs.shape[-1])
        out = None
        for k, member in enumerate(self.members):  # each expert sees only its own rows
            rows = torch.nonzero(idx == k).squeeze(-1)
            if rows.numel():
                y = member(flat[rows])
                if out is None:
                    out = flat.new_zeros(flat.shape[0], y.shape[-1])
                out = out.index_copy(0, rows, y)
        return out.reshape(*obs.shape[:-1], out.shape[-1])


class ExpertGaussianActor(GaussianActor):
    """One :class:`GaussianActor` per expert (its own mean network and log std)."""

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden: tuple[int, ...],
        log_std_init: LogStd,
        count: int,
        column: int,
        table: Table = (),
    ):
        nn.Module.__init__(self)
        self.mu = Experts([mlp([obs_dim, *hidden, act_dim]) for _ in range(count)], column, table)
        self.log_std = nn.Parameter(initial_log_std(act_dim, log_std_init, count))

    def distribution(self, obs: torch.Tensor) -> Normal:
        idx = expert_index(obs, self.mu.column, self.log_std.shape[0], self.mu.table)
        return Normal(self.mu(obs), self.log_std[idx].exp(), validate_args=False)


def make_actor(
    obs_dim: int,
    act_dim: int,
    hidden: tuple[int, ...],
    log_std_init: LogStd,
    experts: int = 1,
    expert_column: int = -1,
    expert_table: Table = (),
) -> nn.Module:
    """A :class:`GaussianActor`, or with ``experts > 1`` an :class:`ExpertGaussianActor`
    choosing its expert by observation entry ``expert_column`` (through ``expert_table``)."""
    if experts < 1:
        raise ValueError(f"experts={experts!r} must be an integer >= 1")
    if experts == 1:
        return GaussianActor(obs_dim, act_dim, hidden, log_std_init)
    if not -obs_dim <= expert_column < obs_dim:
        raise ValueError(f"expert_column={expert_column!r} is outside the {obs_dim} entries")
    if expert_table and sorted(set(expert_table)) != list(range(experts)):
        raise ValueError(f"expert_table={list(expert_table)!r} must name each of {experts} experts")
    return ExpertGaussianActor(
        obs_dim, act_dim, hidden, log_std_init, experts, expert_column, expert_table
    )


class ActorCritic(nn.Module):
    """The policy and the two critics (reward value ``v``, cost value ``vc``).

    With ``experts > 1`` each of the three is a set of ``experts`` networks and
    every observation is handled by the one named by its entry
    ``expert_column``, through ``expert_table`` if given (the hierarchical policy: one
    network per phase, or per group of phases).
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden: tuple[int, ...],
        log_std_init: LogStd,
        experts: int = 1,
        expert_column: int = -1,
        expert_table: Table = (),
    ):
        super().__init__()
        self.pi = make_actor(
            obs_dim, act_dim, hidden, log_std_init, experts, expert_column, expert_table
        )

        def critic() -> nn.Module:
            if experts == 1:
                return mlp([obs_dim, *hidden, 1])
            members = [mlp([obs_dim, *hidden, 1]) for _ in range(experts)]
            return Experts(members, expert_column, expert_table)

        self.v = critic()
        self.vc = critic()
        # Each expert's mean network and critics, found here once for the rollout steps
        # (a plain tuple: not a submodule, so state dicts and parameters are as before).
        self._members = (
            tuple(zip(self.pi.mu.members, self.v.members, self.vc.members, strict=True))
            if experts > 1
            else ()
        )

    def load_experts(self, state: dict[str, torch.Tensor], experts: Sequence[int]) -> None:
        """Copy the actor, critic and cost critic of each of ``experts`` from ``state``
        (another :class:`ActorCritic`'s ``state_dict``, same layer sizes: an expert one,
        whose expert ``k`` starts this one's, or a flat one, which starts each of them);
        the other experts keep their weights. Skill reuse: one task's trained phases
        start another task's."""
        own = self.state_dict()
        if "pi.log_std" not in state or own["pi.log_std"].dim() != 2:
            raise ValueError("load_experts needs expert networks here (experts > 1)")
        flat = state["pi.log_std"].dim() == 1
        have = own["pi.log_std"].shape[0] if flat else state["pi.log_std"].shape[0]
        bad = [k for k in experts if not 0 <= k < min(have, own["pi.log_std"].shape[0])]
        if bad:
            raise ValueError(
                f"experts {bad} are not in both sets ({have} and {own['pi.log_std'].shape[0]})"
            )
        new = {**own, "pi.log_std": own["pi.log_std"].clone()}
        for k in experts:
            new["pi.log_std"][k] = state["pi.log_std"] if flat else state["pi.log_std"][k]
            for prefix in ("pi.mu", "v", "vc"):
                head = f"{prefix}.members.{k}."
                for key in (key for key in own if key.startswith(head)):
                    theirs = f"{prefix}.{key[len(head) :]}" if flat else key
                    if theirs not in state or state[theirs].shape != own[key].shape:
                        raise ValueError(f"{key}: the networks' layer sizes differ")
                    new[key] = state[theirs]
        self.load_state_dict(new)

    def _acting(
        self, obs: torch.Tensor
    ) -> tuple[nn.Module, torch.Tensor, nn.Module, nn.Module] | None:
        """The mean network, log std and critics that serve every row of ``obs``: a flat
        policy's, or when the rows are all one expert's (a rollout step) that expert's,
        found once rather than by each network; None for rows of several experts."""
        if not isinstance(self.v, Experts):
            return self.pi.mu, self.pi.log_std, self.v, self.vc
        if obs.numel() == obs.shape[-1]:  # one row: its expert without torch's ops
            value = float(obs.detach().numpy().reshape(-1)[self.v.column])
            k = row_expert(value, len(self._members), self.v.table)
        else:
            k = _sole(self.v.index(obs))
        if k is None:
            return None
        mu, v, vc = self._members[k]
        return mu, self.pi.log_std[k], v, vc

    @torch.inference_mode()
    def step(self, obs: torch.Tensor, deterministic: bool = False):
        """Action, its log-probability and both values at ``obs`` (batch, obs_dim), for the
        rollouts (inference mode: the results take no part in a gradient).

        A step's cost is mostly Python, so one set of networks serving every row is run
        by :func:`run_mlp` and the Gaussian's sample and log-likelihood are taken as
        :class:`~torch.distributions.Normal` takes them, without building one: the same
        results to the bit (tested) in 0.5-0.65 of the time
        (``benchmarks/learner_speed.py``)."""
        nets = self._acting(obs)
        if nets is None:  # rows of several experts: each network routes them
            dist = self.pi.distribution(obs)
            act = dist.mean if deterministic else dist.sample()
            logp = dist.log_prob(act).sum(-1)
            return act, logp, self.v(obs).squeeze(-1), self.vc(obs).squeeze(-1)
        mu, log_std, v, vc = nets
        mean, std = run_mlp(mu, obs), log_std.exp()
        act = mean if deterministic else torch.normal(mean, std.expand_as(mean))
        logp = normal_log_prob(act, mean, std).sum(-1)
        return act, logp, run_mlp(v, obs).squeeze(-1), run_mlp(vc, obs).squeeze(-1)

    @torch.inference_mode()
    def values(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Reward and cost values at ``obs``."""
        nets = self._acting(obs)
        if nets is None:
            return self.v(obs).squeeze(-1), self.vc(obs).squeeze(-1)
        return run_mlp(nets[2], obs).squeeze(-1), run_mlp(nets[3], obs).squeeze(-1)
