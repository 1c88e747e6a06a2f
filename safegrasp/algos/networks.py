"""Actor and critics: Gaussian MLP policy, separate reward and cost value networks."""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import nn
from torch.distributions import Normal


def normal_log_prob(value: torch.Tensor, mean: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """The log density of a Gaussian at ``value``, by :class:`torch.distributions.Normal`'s
    formula (the same ops in the same order, so the same bits)."""
    return -((value - mean) ** 2) / (2 * std**2) - std.log() - math.log(math.sqrt(2 * math.pi))


LogStd = float | Sequence[float]
"""An initial log std: one value for every action dimension, or one per dimension."""


def initial_log_std(act_dim: int, init: LogStd, count: int = 1) -> torch.Tensor:
    """The starting log std (count, act_dim), one row per expert: ``init`` on every
    dimension, or one value per dimension."""
    if isinstance(init, (int, float)):
        values = torch.full((act_dim,), float(init))
    else:
        values = torch.as_tensor([float(v) for v in init])
        if values.shape != (act_dim,):
            raise ValueError(
                f"log_std_init_dims={list(init)!r} has {values.numel()} values; the action has {act_dim}"
            )
    return values.repeat(count, 1)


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


Route = int | torch.Tensor
"""Which expert serves the rows: one for all of them (an ``int``), or one per row (a
1-D tensor of expert indices)."""


class Router:
    """Which of ``count`` experts serves each observation: the one its entry ``column``
    names, through ``table`` if given (a hard mixture: an expert learns only from its own
    rows). One expert serves every row when ``count`` is 1."""

    def __init__(self, count: int = 1, column: int = -1, table: Table = ()) -> None:
        if count < 1:
            raise ValueError(f"experts={count!r} must be an integer >= 1")
        if table and sorted(set(table)) != list(range(count)):
            raise ValueError(f"expert_table={list(table)!r} must name each of {count} experts")
        self.count, self.column, self.table = count, column, tuple(table)

    def index(self, obs: torch.Tensor) -> torch.Tensor:
        """The expert of each row of ``obs`` (..., obs_dim), in its shape (...)."""
        return expert_index(obs, self.column, self.count, self.table)

    def route(self, obs: torch.Tensor) -> Route:
        """The expert of every row of ``obs`` when they share one (a rollout step's row is
        read without torch's ops), else each row's."""
        if self.count == 1:
            return 0
        if obs.numel() == obs.shape[-1]:
            k = row_expert(
                float(obs.detach().numpy().reshape(-1)[self.column]), self.count, self.table
            )
            if k is not None:
                return k
        return self.sole(self.index(obs))

    @staticmethod
    def sole(idx: torch.Tensor) -> Route:
        """The one expert of ``idx`` as an ``int`` if it holds only one, else ``idx``."""
        flat = idx.reshape(-1)
        if flat.numel() and bool((flat == flat[0]).all()):
            return int(flat[0])
        return idx


class StackedMLP(nn.Module):
    """``count`` fully connected networks of the same ``sizes`` (tanh between layers, none
    after the last), their weights stacked: layer ``l`` is ``weight{l}`` of shape
    ``(count, out, in)`` and ``bias{l}`` of shape ``(count, out)``. Each row of the input is
    computed by its expert (:class:`Router`), with the same ops as an ``nn.Linear`` network
    of its own, so the rollouts and the updates run one path.

    Each expert starts as ``nn.Linear`` starts, drawn expert by expert and layer by layer."""

    def __init__(self, sizes: Sequence[int], router: Router) -> None:
        super().__init__()
        self.router = router
        self.depth = len(sizes) - 1
        experts = [  # torch's draws in the order of one nn.Linear network per expert
            [nn.Linear(sizes[i], sizes[i + 1]) for i in range(self.depth)]
            for _ in range(router.count)
        ]
        layers = []
        for i in range(self.depth):
            for name in ("weight", "bias"):
                stacked = torch.stack([getattr(e[i], name).detach() for e in experts])
                self.register_parameter(f"{name}{i}", nn.Parameter(stacked))
            layers.append((self._parameters[f"weight{i}"], self._parameters[f"bias{i}"]))
        self._layers = tuple(layers)  # the parameters themselves: in-place updates show
        self._views: list | None = None

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_views": None}  # the views are remade, not sent

    def _apply(self, fn, recurse=True):
        self._views = None  # .to(), .double() and the like give the parameters new storages
        return super()._apply(fn, recurse)

    def experts_layers(self) -> list[tuple[tuple[torch.Tensor, torch.Tensor], ...]]:
        """Each expert's (weight, bias) per layer, as views of the stacked parameters: an
        expert's slices taken once rather than at every rollout step. A view shows every
        in-place change of its parameter (the optimiser's steps, ``load_state_dict``);
        the views are remade after anything that may move the parameters' storage."""
        if self._views is None:
            with torch.no_grad():
                self._views = [
                    tuple((w[k], b[k]) for w, b in self._layers) for k in range(self.router.count)
                ]
        return self._views

    def forward(self, x: torch.Tensor, route: Route | None = None) -> torch.Tensor:
        """The outputs at ``x`` (..., in): every row's own expert's, or ``route``'s."""
        route = self.router.route(x) if route is None else route
        if isinstance(route, int):
            return self._run(x, route)
        flat, route = x.reshape(-1, x.shape[-1]), route.reshape(-1)
        out = None
        for k in range(self.router.count):  # each expert sees only its own rows
            rows = torch.nonzero(route == k).squeeze(-1)
            if rows.numel():
                y = self._run(flat[rows], k)
                if out is None:
                    out = flat.new_zeros(flat.shape[0], y.shape[-1])
                out = out.index_copy(0, rows, y)
        return out.reshape(*x.shape[:-1], out.shape[-1])

    def _run(self, x: torch.Tensor, k: int) -> torch.Tensor:
        if torch.is_grad_enabled():  # a gradient flows to the stacked parameters
            layers = tuple((w[k], b[k]) for w, b in self._layers)
        else:
            layers = self.experts_layers()[k]
        *hidden, (weight, bias) = layers
        for w, b in hidden:
            x = torch.tanh(F.linear(x, w, b))
        return F.linear(x, weight, bias)


class GaussianActor(nn.Module):
    """A diagonal Gaussian policy with a state-independent log standard deviation: one
    mean network and one log std per expert (``experts``, routed by observation entry
    ``expert_column`` through ``expert_table``; one for a flat policy).

    Its distributions skip torch's argument checks (``validate_args=False``): the
    scale is an exponential, positive by construction, and the checks ran on every
    rollout step; samples and log-likelihoods are unchanged."""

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
        router = Router(experts, expert_column, expert_table)
        if experts > 1 and not -obs_dim <= expert_column < obs_dim:
            raise ValueError(f"expert_column={expert_column!r} is outside the {obs_dim} entries")
        self.mu = StackedMLP([obs_dim, *hidden, act_dim], router)
        self.log_std = nn.Parameter(initial_log_std(act_dim, log_std_init, experts))

    @property
    def router(self) -> Router:
        return self.mu.router

    def std(self, route: Route) -> torch.Tensor:
        """The standard deviation of ``route``'s expert (act_dim), or of each row's."""
        return self.log_std[route].exp()

    def distribution(self, obs: torch.Tensor) -> Normal:
        """The action distribution at ``obs`` (batch, obs_dim)."""
        if self.router.count == 1:
            return Normal(self.mu(obs, 0), self.std(0), validate_args=False)
        idx = self.router.index(obs)
        return Normal(self.mu(obs, Router.sole(idx)), self.std(idx), validate_args=False)

    def log_prob(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        """Log-likelihood of ``act`` (batch, act_dim) summed over action dimensions."""
        return self.distribution(obs).log_prob(act).sum(-1)


class ActorCritic(nn.Module):
    """The policy and the two critics (reward value ``v``, cost value ``vc``).

    With ``experts > 1`` each of the three holds ``experts`` networks and every
    observation is handled by the one named by its entry ``expert_column``, through
    ``expert_table`` if given (the hierarchical policy: one network per phase, or per
    group of phases).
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
        self.pi = GaussianActor(
            obs_dim, act_dim, hidden, log_std_init, experts, expert_column, expert_table
        )
        self.router = self.pi.router  # one routing for the three
        self.v = StackedMLP([obs_dim, *hidden, 1], self.router)
        self.vc = StackedMLP([obs_dim, *hidden, 1], self.router)

    def load_experts(self, state: dict[str, torch.Tensor], experts: Sequence[int]) -> None:
        """Copy the actor, critic and cost critic of each of ``experts`` from ``state``
        (another :class:`ActorCritic`'s ``state_dict``, same layer sizes: an expert one,
        whose expert ``k`` starts this one's, or a flat one, which starts each of them);
        the other experts keep their weights. Skill reuse: one task's trained phases
        start another task's."""
        own = self.state_dict()
        count = own["pi.log_std"].shape[0]
        if "pi.log_std" not in state or count == 1:
            raise ValueError("load_experts needs expert networks here (experts > 1)")
        theirs = state["pi.log_std"].shape[0]
        have = count if theirs == 1 else theirs
        bad = [k for k in experts if not 0 <= k < min(have, count)]
        if bad:
            raise ValueError(f"experts {bad} are not in both sets ({have} and {count})")
        new = {key: value.clone() for key, value in own.items()}
        for key, value in own.items():
            if key not in state or state[key].shape[1:] != value.shape[1:]:
                raise ValueError(f"{key}: the networks' layer sizes differ")
            for k in experts:
                new[key][k] = state[key][0 if theirs == 1 else k]
        self.load_state_dict(new)

    @torch.inference_mode()
    def step(self, obs: torch.Tensor, deterministic: bool = False):
        """Action, its log-probability and both values at ``obs`` (batch, obs_dim), for the
        rollouts (inference mode: the results take no part in a gradient). The rows' experts
        are found once for the three networks, and the Gaussian's sample and
        log-likelihood are taken as :class:`~torch.distributions.Normal` takes them,
        without building one (the same results to the bit, tested)."""
        pi, route = self.pi, self.router.route(obs)
        mean, std = pi.mu.forward(obs, route), pi.std(route)
        act = mean if deterministic else torch.normal(mean, std.expand_as(mean))
        logp = normal_log_prob(act, mean, std).sum(-1)
        v, vc = self.v.forward(obs, route), self.vc.forward(obs, route)
        return act, logp, v.squeeze(-1), vc.squeeze(-1)

    @torch.inference_mode()
    def values(
        self, obs: torch.Tensor, route: Route | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Reward and cost values at ``obs`` (``route``: its rows' experts if known)."""
        route = self.router.route(obs) if route is None else route
        return self.v.forward(obs, route).squeeze(-1), self.vc.forward(obs, route).squeeze(-1)
