"""The rollout buffer and generalised advantage estimation for reward and cost.

Time-limit truncation bootstraps the value: the transition that ends an
episode by truncation (or by the end of the rollout) carries the value of
its real next state, while one that ends by termination carries zero. The
GAE trace is cut at every episode end either way.
"""

from __future__ import annotations

import numpy as np
import torch


def compute_gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    episode_ends: np.ndarray,
    gamma: float,
    lam: float,
) -> np.ndarray:
    """Generalised advantage estimates, shape (T, N) like the inputs.

    ``next_values[t]`` is V(s_{t+1}) for transition t: the value of the final
    observation when the episode was truncated or the rollout cut there, and
    0 when it terminated. ``episode_ends[t]`` is True when an episode ended (or
    the rollout was cut) after transition t. With ``lam = 1`` the advantages
    plus ``values`` are the bootstrapped discounted returns.
    """
    rewards = np.asarray(rewards, dtype=np.float64)
    T = rewards.shape[0]
    adv = np.zeros_like(rewards)
    last = np.zeros_like(rewards[0])
    for t in reversed(range(T)):
        delta = rewards[t] + gamma * next_values[t] - values[t]
        last = delta + gamma * lam * (1.0 - episode_ends[t]) * last
        adv[t] = last
    return adv


class RolloutBuffer:
    """One epoch of transitions from ``num_envs`` environments, ``steps`` each."""

    KEYS = ("rew", "cost", "val", "cval", "next_val", "next_cval", "logp")

    def __init__(self, steps: int, num_envs: int, obs_dim: int, act_dim: int) -> None:
        self.steps, self.num_envs = steps, num_envs
        self.obs = np.zeros((steps, num_envs, obs_dim), dtype=np.float32)
        self.act = np.zeros((steps, num_envs, act_dim), dtype=np.float32)
        self.data = {k: np.zeros((steps, num_envs), dtype=np.float64) for k in self.KEYS}
        self.ends = np.zeros((steps, num_envs), dtype=np.float64)
        self.t = 0

    def store(self, obs, act, logp, rew, cost, val, cval) -> None:
        """Record step ``t`` of every environment (arrays with a leading num_envs axis)."""
        t = self.t
        self.obs[t], self.act[t] = obs, act
        for key, value in zip(
            ("logp", "rew", "cost", "val", "cval"), (logp, rew, cost, val, cval), strict=True
        ):
            self.data[key][t] = value
        self.t += 1

    def set_next(self, t: int, next_val, next_cval, ends) -> None:
        """The bootstrap values and episode-end flags of step ``t`` (see :func:`compute_gae`)."""
        self.data["next_val"][t], self.data["next_cval"][t] = next_val, next_cval
        self.ends[t] = ends

    def set_next_values(self, t: int, envs, next_val, next_cval) -> None:
        """The bootstrap values of step ``t`` for the environments selected by ``envs``
        (a mask or indices) from arrays over all environments."""
        self.data["next_val"][t, envs] = np.asarray(next_val)[envs]
        self.data["next_cval"][t, envs] = np.asarray(next_cval)[envs]

    def finish(
        self,
        gamma: float,
        lam: float,
        cost_gamma: float,
        cost_lam: float,
        groups: np.ndarray | None = None,
    ) -> dict[str, torch.Tensor]:
        """Advantages and returns, flattened to tensors of batch size ``steps * num_envs``.

        Reward advantages are standardised; cost advantages only centred (as in
        safety-starter-agents), over the batch or, with ``groups`` (an integer per
        row, shape ``(steps, num_envs)``), within each group. Value targets are the
        bootstrapped discounted returns (rewards-to-go), as in that reference.
        """
        if self.t != self.steps:
            raise RuntimeError(
                f"buffer holds {self.t} of {self.steps} steps; fill it before finish()"
            )
        d, ends = self.data, self.ends
        adv = compute_gae(d["rew"], d["val"], d["next_val"], ends, gamma, lam)
        cadv = compute_gae(d["cost"], d["cval"], d["next_cval"], ends, cost_gamma, cost_lam)
        ret = compute_gae(d["rew"], d["val"], d["next_val"], ends, gamma, 1.0) + d["val"]
        cret = compute_gae(d["cost"], d["cval"], d["next_cval"], ends, cost_gamma, 1.0) + d["cval"]
        keys = np.zeros(adv.shape, dtype=int) if groups is None else np.asarray(groups)
        for key in np.unique(keys):
            rows = keys == key
            adv[rows] = (adv[rows] - adv[rows].mean()) / (adv[rows].std() + 1e-8)
            cadv[rows] = cadv[rows] - cadv[rows].mean()
        n = self.steps * self.num_envs
        batch = {
            "obs": torch.as_tensor(self.obs.reshape(n, -1)),
            "act": torch.as_tensor(self.act.reshape(n, -1)),
            "logp": d["logp"].reshape(n),
            "adv": adv.reshape(n),
            "cadv": cadv.reshape(n),
            "ret": ret.reshape(n),
            "cret": cret.reshape(n),
        }
        self.t = 0
        return {k: torch.as_tensor(v, dtype=torch.float32) for k, v in batch.items()}
