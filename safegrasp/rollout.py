"""One epoch of rollouts over a vector env into the learner's buffer.

Every environment is reset at the epoch's start with seeds from ``(seed,
epoch, env index)``; Gymnasium's SAME_STEP autoreset hands a finished
episode's last observation and info in ``final_obs`` / ``final_info``, which
is where the bootstrap value and the episode's statistics come from.

Two ways to run an epoch (``TrainConfig.vector``):

* ``sync`` / ``async``: :func:`collect_epoch` steps all envs in lockstep, one
  batched forward pass per step here (``async``: each env in a worker process,
  one round trip per step);
* ``workers``: :func:`collect_in_workers` sends each worker process a copy of
  the actor-critic and of the normaliser, and each runs :func:`collect_epoch`
  over its own env for its whole share of the epoch (:class:`SegmentWorker`).
  No round trip per step, so the workers keep both cores busy: 1.2-1.4x the
  steps/s of ``async``, and it learns the Lift recipe about as well (96.4%
  against 97.4% over nine seeds, docs/results.md). What differs: each worker samples with its own torch generator,
  seeded from ``(seed, epoch, env index)``, and its normaliser sees only its own
  env's observations within the epoch; the run's normaliser takes all of them
  at the epoch's end. So a ``workers`` run is deterministic and resumes exactly,
  but is not the same run as a ``sync`` / ``async`` one.
"""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode

from safegrasp.algos import RolloutBuffer


def epoch_seeds(seed: int, epoch: int, n: int) -> list[int]:
    return [int(np.random.SeedSequence([seed, epoch, i]).generate_state(1)[0]) for i in range(n)]


def from_final(
    infos: dict, key: str, ended: np.ndarray, default=0.0, dtype=np.float64
) -> np.ndarray:
    """``infos[key]`` per env, taking the ended envs' values from ``final_info`` (SAME_STEP);
    ``default`` where no env gives it (``dtype`` object for a string such as "start")."""
    value = infos.get(key)
    value = np.full(len(ended), default, dtype=dtype) if value is None else np.asarray(value, dtype)
    final = infos.get("final_info")
    if final is not None and key in final:
        mask = np.asarray(infos["_final_info"]) & ended
        value = value.copy()  # not the info's own array
        value[mask] = np.asarray(final[key], dtype=dtype)[mask]
    return value


def collect_epoch(cfg, envs, ac, buf, epoch: int, totals: dict, norm=None, seeds=None) -> dict:
    """Fill ``buf`` with one epoch of ``ac`` (an ActorCritic) acting in ``envs``; return the finished episodes' returns,
    costs, lengths, successes and kinds of start (lists, see :func:`episode_stats`;
    "layout" for an env that gives no ``info["start"]``).

    With a normaliser, the policy and the buffer see normalised observations;
    the statistics update after each step from the raw ones. ``seeds``: the
    resets' seeds, by default :func:`epoch_seeds` for every env.
    """
    N = envs.num_envs
    scale_rew = cfg.ppo.reward_scale  # what the learner sees; the statistics stay raw
    # A copy either way: a vector env made with copy=False reuses its observation array.
    scale = norm if norm is not None else (lambda x: np.array(x, dtype=np.float32))
    raw, _ = envs.reset(seed=seeds or epoch_seeds(cfg.seed, epoch, N))
    if norm is not None:
        norm.update(raw)
    obs = scale(raw)
    ep_ret, ep_cost, ep_len = np.zeros(N), np.zeros(N), np.zeros(N, dtype=int)
    done_ret, done_cost, done_len, done_success, done_start = [], [], [], [], []
    pending = np.zeros(N, dtype=bool)  # envs whose last step bootstraps from this obs
    for t in range(buf.steps):
        obs_t = torch.as_tensor(obs, dtype=torch.float32)
        act, logp, v, vc = ac.step(obs_t)
        if pending.any():  # v(s_t) is the bootstrap of step t-1: no second forward pass
            buf.set_next_values(t - 1, pending, v.numpy(), vc.numpy())
        next_raw, rew, term, trunc, infos = envs.step(act.numpy())
        ended = np.asarray(term) | np.asarray(trunc)
        cost = from_final(infos, "cost", ended)
        success = from_final(infos, "is_success", ended)
        faults = from_final(infos, "sim_fault", ended)
        start = from_final(infos, "start", ended, "layout", object)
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
            v_now, vc_now = ac.values(torch.as_tensor(scale(real_next[now])))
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
            done_start.append(str(start[i]))
            ep_ret[i], ep_cost[i], ep_len[i] = 0.0, 0.0, 0
        if norm is not None:
            norm.update(next_raw)
        obs = scale(next_raw)

    return {
        "ret": [float(r) for r in done_ret],
        "cost": [float(c) for c in done_cost],
        "len": [int(n) for n in done_len],
        "success": [float(s) for s in done_success],
        "start": done_start,
    }


def episode_stats(episodes: dict) -> dict:
    """The log's episode columns from :func:`collect_epoch`'s lists."""

    def mean(x):
        return float(np.mean(x)) if x else float("nan")

    return {
        "AverageEpRet": mean(episodes["ret"]),
        "StdEpRet": float(np.std(episodes["ret"])) if episodes["ret"] else float("nan"),
        "AverageEpCost": mean(episodes["cost"]),
        "EpLen": mean(episodes["len"]),
        "SuccessRate": mean(episodes["success"]),
        "Episodes": len(episodes["ret"]),
    }


class _Recording:
    """A normaliser that also keeps every batch it was updated with."""

    def __init__(self, norm) -> None:
        self.norm, self.rows = norm, []

    def update(self, batch) -> None:
        self.rows.append(np.array(batch, dtype=np.float64).reshape(-1, self.norm.mean.size))
        self.norm.update(batch)

    def __call__(self, obs):
        return self.norm(obs)


class SegmentWorker(gym.Wrapper):
    """An env that can run its own share of an epoch (``vector = "workers"``): the
    worker process that holds it receives the policy and runs :func:`collect_epoch`
    over this env alone, so no step waits for a round trip to the learner."""

    def __init__(self, env: gym.Env, index: int) -> None:
        super().__init__(env)
        self.index = index
        self._one = gym.vector.SyncVectorEnv(
            [lambda: env], copy=False, autoreset_mode=AutoresetMode.SAME_STEP
        )

    def collect_segment(self, cfg, ac, norm, epoch: int) -> dict:
        """This env's ``steps_per_epoch / num_envs`` steps of ``ac`` (normalised by a copy of
        ``norm``); the buffer's arrays, the episodes, the totals and the raw observations
        the normaliser took."""
        seed = epoch_seeds(cfg.seed, epoch, cfg.runtime.num_envs)[self.index]
        torch.set_num_threads(1)
        torch.manual_seed(seed)
        obs_dim = int(np.prod(self.observation_space.shape))
        act_dim = int(np.prod(self.action_space.shape))
        buf = RolloutBuffer(cfg.steps_per_epoch // cfg.runtime.num_envs, 1, obs_dim, act_dim)
        totals = {"steps": 0, "cost": 0.0, "faults": 0}
        local = _Recording(copy.deepcopy(norm)) if norm is not None else None
        episodes = collect_epoch(cfg, self._one, ac, buf, epoch, totals, local, seeds=[seed])
        rows = np.concatenate(local.rows) if local is not None else None
        arrays = {"obs": buf.obs, "act": buf.act, "ends": buf.ends, **buf.data}
        return {"arrays": arrays, "episodes": episodes, "totals": totals, "norm_rows": rows}


def collect_in_workers(cfg, envs, ac, buf, epoch: int, totals: dict, norm=None) -> dict:
    """:func:`collect_epoch`'s result with each worker of ``envs`` (an AsyncVectorEnv of
    :class:`SegmentWorker`) running its own env's share; ``buf``, ``totals`` and ``norm``
    take what the workers return, in env order."""
    parts = envs.call("collect_segment", cfg, ac, norm, epoch)
    episodes: dict = {key: [] for key in parts[0]["episodes"]}
    for i, part in enumerate(parts):
        for key, value in part["arrays"].items():
            target = buf.data[key] if key in buf.data else getattr(buf, key)
            target[:, i] = value[:, 0]
        for key in episodes:
            episodes[key] += part["episodes"][key]
        for key in totals:
            totals[key] += part["totals"][key]
        if norm is not None:
            norm.update(part["norm_rows"])
    buf.t = buf.steps
    return episodes
