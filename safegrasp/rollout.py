"""One epoch of rollouts over a vector env into the learner's buffer.

Every environment is reset at the epoch's start with seeds from ``(seed,
epoch, env index)``; Gymnasium's SAME_STEP autoreset hands a finished
episode's last observation and info in ``final_obs`` / ``final_info``, which
is where the bootstrap value and the episode's statistics come from.
"""

from __future__ import annotations

import numpy as np
import torch


def epoch_seeds(seed: int, epoch: int, n: int) -> list[int]:
    return [int(np.random.SeedSequence([seed, epoch, i]).generate_state(1)[0]) for i in range(n)]


def from_final(infos: dict, key: str, ended: np.ndarray, default: float = 0.0) -> np.ndarray:
    """``infos[key]`` per env, taking the ended envs' values from ``final_info`` (SAME_STEP)."""
    n = len(ended)
    value = np.asarray(infos.get(key, np.full(n, default)), dtype=np.float64).copy()
    final = infos.get("final_info")
    if final is not None and key in final:
        mask = np.asarray(infos["_final_info"]) & ended
        value[mask] = np.asarray(final[key], dtype=np.float64)[mask]
    return value


def collect_epoch(cfg, envs, learner, buf, epoch: int, totals: dict, norm=None) -> dict:
    """Fill ``buf`` with one epoch; return the epoch's episode statistics.

    With a normaliser, the policy and the buffer see normalised observations;
    the statistics update after each step from the raw ones.
    """
    N = cfg.num_envs
    scale_rew = cfg.ppo.reward_scale  # what the learner sees; the statistics stay raw
    scale = norm if norm is not None else (lambda x: np.asarray(x, dtype=np.float32))
    raw, _ = envs.reset(seed=epoch_seeds(cfg.seed, epoch, N))
    if norm is not None:
        norm.update(raw)
    obs = scale(raw)
    ep_ret, ep_cost, ep_len = np.zeros(N), np.zeros(N), np.zeros(N, dtype=int)
    done_ret, done_cost, done_len, done_success = [], [], [], []
    pending = np.zeros(N, dtype=bool)  # envs whose last step bootstraps from this obs
    for t in range(buf.steps):
        obs_t = torch.as_tensor(obs, dtype=torch.float32)
        act, logp, v, vc = learner.ac.step(obs_t)
        if pending.any():  # v(s_t) is the bootstrap of step t-1: no second forward pass
            buf.set_next_values(t - 1, pending, v.numpy(), vc.numpy())
        next_raw, rew, term, trunc, infos = envs.step(act.numpy())
        ended = np.asarray(term) | np.asarray(trunc)
        cost = from_final(infos, "cost", ended)
        success = from_final(infos, "is_success", ended)
        faults = from_final(infos, "sim_fault", ended)
        buf.store(obs, act.numpy(), logp.numpy(), rew * scale_rew, cost, v.numpy(), vc.numpy())
        last = t == buf.steps - 1
        cut = ended.copy() if not last else np.ones(N, dtype=bool)
        # Values now only where the next state is not the next step's: a finished
        # episode (its final observation) or the epoch's end.
        nv, nvc = np.zeros(N), np.zeros(N)
        now = np.flatnonzero(cut)
        if now.size:
            real_next = np.array(next_raw, dtype=np.float32, copy=True)
            if "final_obs" in infos:
                for i in np.flatnonzero(np.asarray(infos["_final_obs"]) & ended):
                    real_next[i] = infos["final_obs"][i]
            v_now, vc_now = learner.ac.values(torch.as_tensor(scale(real_next[now])))
            nv[now], nvc[now] = v_now.numpy(), vc_now.numpy()
        nv[np.asarray(term)], nvc[np.asarray(term)] = 0.0, 0.0  # termination: no bootstrap
        buf.set_next(t, nv, nvc, cut)
        pending = ~cut
        ep_ret += rew
        ep_cost += cost
        ep_len += 1
        totals["steps"] += N
        totals["cost"] += float(cost.sum())
        totals["faults"] += int(faults.sum())
        for i in np.flatnonzero(ended):
            done_ret.append(ep_ret[i])
            done_cost.append(ep_cost[i])
            done_len.append(ep_len[i])
            done_success.append(success[i])
            ep_ret[i], ep_cost[i], ep_len[i] = 0.0, 0.0, 0
        if norm is not None:
            norm.update(next_raw)
        obs = scale(next_raw)

    def mean(x):
        return float(np.mean(x)) if x else float("nan")

    return {
        "AverageEpRet": mean(done_ret),
        "StdEpRet": float(np.std(done_ret)) if done_ret else float("nan"),
        "AverageEpCost": mean(done_cost),
        "EpLen": mean(done_len),
        "SuccessRate": mean(done_success),
        "Episodes": len(done_ret),
        "episode_costs": [float(c) for c in done_cost],
    }
