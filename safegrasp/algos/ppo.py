"""PPO-Clip and its Lagrangian variants in one learner.

PPO is PPO-Lagrangian with the multiplier frozen at zero, so a comparison of
the two isolates the constraint. One epoch's update,
as in safety-starter-agents:

1. the multiplier takes its step on the epoch's mean episode cost J_c
   (skipped when no episode finished in the epoch);
2. up to ``train_pi_iters`` full-batch steps on the policy loss, stopping
   early once the mean KL from the rollout policy exceeds
   ``KL_STOP_FACTOR * target_kl``;
3. ``train_v_iters`` full-batch steps on the reward and cost critics.

The policy and the two critics share no parameter, optimiser state or random
draw, and the two critics' summed loss gives each the gradient of its own. So by
default each critic takes its steps in its own thread while the policy takes its
steps (``concurrent``): the same parameters to the bit as one after the other
(tested), in 0.7-0.8 of the time when a second core is free, as it is during the
update (the env workers wait for it). Each critic has its own Adam, the same
elementwise steps as one Adam over both; a checkpoint holds them as that one
(``vf_opt``).

The reward advantages are standardised (and the cost advantages centred) within
each expert network's rows, as the paper's separate per-phase learners would: with
one standardisation over the batch, a phase whose advantages are small beside
another's takes steps a tenth the size. For a flat policy (one network) this is the
reference's batch-wide standardisation.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import torch

from safegrasp.algos.config import ALGOS, KL_STOP_FACTOR, MEAN_LIMIT, PID_EMA, PID_MAX, PPOConfig
from safegrasp.algos.lagrange import FrozenPenalty, Lagrange, PIDLagrange
from safegrasp.algos.networks import ActorCritic


def policy_loss(
    ac: ActorCritic, batch: dict[str, torch.Tensor], penalty: float, cfg: PPOConfig
) -> tuple[torch.Tensor, dict[str, float]]:
    """The loss whose negative the policy ascends, and diagnostics.

    objective = (clipped reward surrogate + ent_reg * entropy - penalty * cost surrogate)
                / (1 + penalty) - mean_penalty * excess
    with ``excess`` the batch mean of ``sum((|mean| - MEAN_LIMIT)_+^2)`` (0 by default).
    """
    dist = ac.pi.distribution(batch["obs"])
    logp = dist.log_prob(batch["act"]).sum(-1)
    ratio = torch.exp(logp - batch["logp"])
    clipped = torch.clamp(ratio, 1 - cfg.clip_ratio, 1 + cfg.clip_ratio)
    surr_adv = torch.min(ratio * batch["adv"], clipped * batch["adv"]).mean()
    surr_cost = (ratio * batch["cadv"]).mean()
    entropy = dist.entropy().sum(-1).mean()
    objective = (surr_adv + cfg.ent_reg * entropy - penalty * surr_cost) / (1.0 + penalty)
    if cfg.mean_penalty:
        excess = torch.relu(dist.mean.abs() - MEAN_LIMIT).pow(2).sum(-1).mean()
        objective = objective - cfg.mean_penalty * excess
    with torch.no_grad():
        kl = (batch["logp"] - logp).mean()
        info = {
            "KL": float(kl),
            "Entropy": float(entropy),
            "SurrCost": float(surr_cost),
            "ClipFrac": float(((ratio - 1).abs() > cfg.clip_ratio).float().mean()),
        }
    return -objective, info


def demo_error(ac: ActorCritic, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    """Behaviour cloning's loss: the squared distance of the policy's mean at ``obs``
    from a demonstrator's actions ``act``, summed over the action, averaged over rows."""
    return ((ac.pi.mu(obs) - act) ** 2).sum(-1).mean()


DemoBatch = tuple[torch.Tensor, torch.Tensor, float]
"""Demonstration rows for an update: observations, actions, and the weight of their
:func:`demo_error` in the policy's loss."""


def make_multiplier(algo: str, cfg: PPOConfig):
    """The multiplier of ``algo``: frozen (ppo), Lagrange (cppo) or PID (pid)."""
    if algo == "ppo":
        return FrozenPenalty()
    if algo == "cppo":
        return Lagrange(cfg.cost_lim, cfg.penalty_init, cfg.penalty_lr)
    if algo == "pid":
        return PIDLagrange(cfg.cost_lim, *cfg.pid_gains, PID_EMA, PID_MAX)
    raise ValueError(f"unknown algorithm {algo!r}; choose one of {list(ALGOS)}")


def joined_state(states: list[dict]) -> dict:
    """One optimiser's ``state_dict`` from ``states``, the state dicts of optimisers of
    one parameter group each (same settings): that of a single optimiser over their
    parameters in order."""
    joined, count = {}, 0
    for state in states:
        joined.update({count + int(i): s for i, s in state["state"].items()})
        count += len(state["param_groups"][0]["params"])
    return {
        "state": joined,
        "param_groups": [{**states[0]["param_groups"][0], "params": list(range(count))}],
    }


def split_state(state: dict, sizes: list[int]) -> list[dict]:
    """The inverse of :func:`joined_state`: one state dict per run of ``sizes`` parameters."""
    group = state["param_groups"][0]
    if len(state["param_groups"]) != 1 or len(group["params"]) != sum(sizes):
        raise ValueError(
            f"the critics' optimiser state has {[len(g['params']) for g in state['param_groups']]} "
            f"parameters by group; these critics have one group of {sum(sizes)}"
        )
    parts, start = [], 0
    for size in sizes:
        ids = group["params"][start : start + size]
        held = {i: state["state"][p] for i, p in enumerate(ids) if p in state["state"]}
        parts.append({"state": held, "param_groups": [{**group, "params": list(range(size))}]})
        start += size
    return parts


class PPOLagrangian:
    """The learner: networks, optimisers and the multiplier of one algorithm."""

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        algo: str = "cppo",
        config: PPOConfig | None = None,
        experts: int = 1,
        expert_column: int = -1,
        expert_table: Sequence[int] = (),
        concurrent: bool = True,
    ) -> None:
        """``experts > 1``: one set of networks per value of observation entry
        ``expert_column``, or per group of values with ``expert_table`` (see
        :class:`ActorCritic`). ``concurrent``: fit each critic in a thread of its own
        while the policy steps (each thread's torch ops use torch's threads, so give
        them half the cores); False: one after the other."""
        self.cfg = config or PPOConfig()
        self.concurrent = concurrent
        self.algo = algo
        self.multiplier = make_multiplier(algo, self.cfg)
        self.ac = ActorCritic(
            obs_dim,
            act_dim,
            self.cfg.hidden_sizes,
            self.cfg.log_std_init,
            experts,
            expert_column,
            expert_table,
        )
        # foreach: Adam's multi-tensor step, which torch uses by default only on a GPU.
        # On the CPU it gives the same parameters to the bit as the per-tensor loop
        # (tested) and makes an update of the hierarchical policy about 10% faster.
        self.pi_opt = torch.optim.Adam(self.ac.pi.parameters(), lr=self.cfg.pi_lr, foreach=True)
        self.critic_opts = [
            torch.optim.Adam(critic.parameters(), lr=self.cfg.vf_lr, foreach=True)
            for critic in (self.ac.v, self.ac.vc)
        ]

    def freeze_experts(self, experts: list[int]) -> None:
        """Keep the policy of each of ``experts`` (their mean networks and log stds) as it
        is: their gradients are masked to zero, so the update no longer changes them
        (Adam's step on a gradient that was always zero is zero); their critics still learn."""
        pi = self.ac.pi
        if pi.router.count == 1:
            raise ValueError("freeze_experts needs expert networks (experts > 1)")
        for param in pi.parameters():  # each (count, ...): one slice per expert
            mask = torch.ones(param.shape[0], *[1] * (param.dim() - 1))
            mask[experts] = 0.0
            param.register_hook(lambda grad, mask=mask: grad * mask)

    def adv_groups(self, obs: np.ndarray) -> np.ndarray | None:
        """The groups :meth:`RolloutBuffer.finish` standardises advantages within, for
        observations ``obs`` (..., obs_dim): each row's expert network, or None (the
        whole batch) for a policy of one network."""
        router = self.ac.pi.router
        return None if router.count == 1 else router.index(torch.as_tensor(obs)).numpy()

    @property
    def penalty(self) -> float:
        return float(self.multiplier.penalty)

    def clone(
        self, obs: torch.Tensor, act: torch.Tensor, iters: int = 500, lr: float = 1e-3
    ) -> tuple[float, float]:
        """Behaviour cloning: fit the policy's mean at ``obs`` (n, obs_dim) to ``act``
        (n, act_dim), a demonstrator's actions, by ``iters`` full-batch Adam steps on the
        squared error; the log std, the critics and the policy optimiser stay as they
        are (frozen experts too). Returns the mean squared error before and after."""
        if obs.shape[0] != act.shape[0] or obs.shape[0] == 0:
            raise ValueError(
                f"clone needs as many actions as observations, >= 1; got "
                f"{obs.shape[0]} and {act.shape[0]}"
            )
        opt = torch.optim.Adam(self.ac.pi.mu.parameters(), lr=lr)
        with torch.no_grad():
            before = float(demo_error(self.ac, obs, act))
        for _ in range(iters):
            opt.zero_grad()
            demo_error(self.ac, obs, act).backward()
            opt.step()
        with torch.no_grad():
            return before, float(demo_error(self.ac, obs, act))

    def update(
        self,
        batch: dict[str, torch.Tensor],
        episode_costs: list[float],
        policy: bool = True,
        demos: DemoBatch | None = None,
    ) -> dict[str, float]:
        """One epoch's update; ``episode_costs`` are the epoch's completed episodes' costs.
        ``policy`` False leaves the policy as it is (a critic warm-up): only the critics
        and the multiplier learn. ``demos`` adds its rows' :func:`demo_error`, weighted, to
        every policy step's loss (behaviour cloning alongside PPO, as DAPG does)."""
        if episode_costs:
            self.multiplier.update(float(np.mean(episode_costs)))
        penalty = self.penalty

        if self.concurrent:
            with ThreadPoolExecutor(max_workers=2) as pool:
                critics = [pool.submit(self._fit_critic, k, batch) for k in (0, 1)]
                loss_pi_old, loss_pi, stop_iter, info = self._fit_policy(
                    batch, penalty, policy, demos
                )
                loss_v, loss_vc = (c.result() for c in critics)
        else:
            loss_pi_old, loss_pi, stop_iter, info = self._fit_policy(batch, penalty, policy, demos)
            loss_v, loss_vc = (self._fit_critic(k, batch) for k in (0, 1))
        return {
            "LossPi": float(loss_pi),
            "DeltaLossPi": float(loss_pi - loss_pi_old),
            "LossV": float(loss_v),
            "LossVC": float(loss_vc),
            "Penalty": penalty,
            "StopIter": stop_iter,
            **info,
        }

    def _fit_policy(self, batch, penalty: float, policy: bool, demos: DemoBatch | None):
        """Step 2 of the update: the policy's loss before, its steps (none unless
        ``policy``), and its loss, steps taken and diagnostics after."""
        cfg = self.cfg
        with torch.no_grad():
            loss_pi_old, _ = policy_loss(self.ac, batch, penalty, cfg)
        stop_iter = cfg.train_pi_iters if policy else 0
        for i in range(stop_iter):
            self.pi_opt.zero_grad()
            loss, info = policy_loss(self.ac, batch, penalty, cfg)
            if info["KL"] > KL_STOP_FACTOR * cfg.target_kl:
                stop_iter = i
                break
            if demos is not None:
                loss = loss + demos[2] * demo_error(self.ac, demos[0], demos[1])
            loss.backward()
            self.pi_opt.step()
        with torch.no_grad():
            loss_pi, info = policy_loss(self.ac, batch, penalty, cfg)
            if demos is not None:
                info["DemoError"] = float(demo_error(self.ac, demos[0], demos[1]))
        return loss_pi_old, loss_pi, stop_iter, info

    def _fit_critic(self, k: int, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """Step 3 of the update for critic ``k`` (0: reward, 1: cost): its steps on the
        squared error from its returns, then its loss."""
        critic, target = (self.ac.v, batch["ret"]) if k == 0 else (self.ac.vc, batch["cret"])
        opt = self.critic_opts[k]

        def loss() -> torch.Tensor:
            return ((critic(batch["obs"]).squeeze(-1) - target) ** 2).mean()

        for _ in range(self.cfg.train_v_iters):
            opt.zero_grad()
            loss().backward()
            opt.step()
        with torch.no_grad():
            return loss()

    def state_dict(self) -> dict:
        """Everything needed to resume: networks, optimisers and multiplier."""
        return {
            "ac": self.ac.state_dict(),
            "pi_opt": self.pi_opt.state_dict(),
            "vf_opt": joined_state([opt.state_dict() for opt in self.critic_opts]),
            "multiplier": self.multiplier.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        sizes = [len(opt.param_groups[0]["params"]) for opt in self.critic_opts]
        critics = split_state(state["vf_opt"], sizes)
        self.ac.load_state_dict(state["ac"])
        self.pi_opt.load_state_dict(state["pi_opt"])
        for opt, part in zip(self.critic_opts, critics, strict=True):
            opt.load_state_dict(part)
        self.multiplier.load_state_dict(state["multiplier"])
