"""A scripted grasping controller that reads only the observation.

It is the baseline that proves the physics holds a grasp, the policy of the
Grasp Mechanics ablation, and the default policy of ``safegrasp render``. It
cruises at a fixed height above the obstacle, descends on the grasp point,
closes, waits for the grasp flag, lifts, and for the place task carries the
object to the goal and lets go. A grasp that is not flagged within
``close_timeout`` steps is abandoned and retried; an episode that starts with
the object already held (the training starts ``start_holding``, ``start_air``,
...) goes straight to the lift. It is also the demonstrator of
:mod:`safegrasp.demos`.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from safegrasp.envs import observation as obs_lib
from safegrasp.envs import task_of

CRUISE_HEIGHT = 0.26
"""End-effector height (m) for moves across the table: above the default obstacles."""
ACTION_SCALE = 0.03
"""Must match ``EnvConfig.action_scale``: metres per unit action."""


class ScriptedGrasp:
    """Call with an observation, get an action; ``reset()`` between episodes."""

    def __init__(
        self,
        obs_mode: str = "full",
        task: str = "lift",
        lift_z: float = 0.2,
        close_timeout: int = 12,
        align_timeout: int = 25,
    ) -> None:
        self.idx = obs_lib.index(obs_mode)
        self.full = obs_mode == "full"
        self.task = task
        self.lift_z = lift_z
        self.close_timeout = close_timeout
        self.align_timeout = align_timeout
        self.reset()

    def reset(self) -> None:
        """Start a new episode."""
        self.stage = "approach"
        self.timer = 0
        self.retries = 0

    def _get(self, obs: np.ndarray, prefix: str) -> np.ndarray:
        return np.array([obs[self.idx[f"{prefix}_{a}"]] for a in "xyz"], dtype=float)

    @staticmethod
    def _towards(ee: np.ndarray, target: np.ndarray, g: float) -> np.ndarray:
        d = np.clip((target - ee) / ACTION_SCALE, -1.0, 1.0)
        return np.array([*d, g], dtype=np.float32)

    def _aligned(self, obs: np.ndarray) -> bool:
        if not self.full:
            return True
        return abs(float(obs[self.idx["grasp_yaw_error"]])) < 0.08

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        ee = self._get(obs, "ee")
        target = ee + self._get(obs, "grasp_offset") if self.full else self._get(obs, "object")
        flag = obs[self.idx["grasp_flag"]] > 0.5
        horiz = float(np.linalg.norm(ee[:2] - target[:2]))
        self.timer += 1
        if self.stage == "approach" and flag:
            self.stage, self.timer = "lift", 0  # a held start: the object is in the hand
        if self.stage == "approach":
            if horiz > 0.01:
                if ee[2] < CRUISE_HEIGHT - 0.02 and horiz > 0.03:
                    return self._towards(ee, np.array([*ee[:2], CRUISE_HEIGHT]), -1.0)
                return self._towards(ee, np.array([*target[:2], CRUISE_HEIGHT]), -1.0)
            if not self._aligned(obs) and self.timer < self.align_timeout:
                return self._towards(ee, np.array([*target[:2], ee[2]]), -1.0)
            if np.linalg.norm(ee - target) > 0.006:
                return self._towards(ee, target, -1.0)
            self.stage, self.timer = "close", 0
        if self.stage == "close":
            if flag:
                self.stage, self.timer = "lift", 0
            elif self.timer > self.close_timeout:
                self.stage, self.timer = "retry", 0
                self.retries += 1
            else:
                return self._towards(ee, target, 1.0)
        if self.stage == "retry":
            if ee[2] < CRUISE_HEIGHT - 0.03:
                return self._towards(ee, np.array([*ee[:2], CRUISE_HEIGHT]), -1.0)
            self.stage, self.timer = "approach", 0
            return self._towards(ee, ee, -1.0)
        if self.stage == "lift":
            if not flag and self.timer > 3:
                self.stage, self.timer = "retry", 0
                self.retries += 1
                return self._towards(ee, ee, -1.0)
            if self.task != "place":
                z = self.lift_z
                if self.full:  # a tall object held high: as far as its goal needs
                    z = max(z, ee[2] + self._get(obs, "goal_offset")[2] + 0.02)
                return self._towards(ee, np.array([*ee[:2], z]), 1.0)
            if ee[2] < CRUISE_HEIGHT - 0.02:
                return self._towards(ee, np.array([*ee[:2], CRUISE_HEIGHT]), 1.0)
            self.stage, self.timer = "carry", 0
        to_goal = self._get(obs, "goal_offset") if self.full else np.zeros(3)  # goal - object
        over = ee + to_goal
        if self.stage == "carry":
            if np.linalg.norm(to_goal[:2]) > 0.008:
                return self._towards(ee, np.array([*over[:2], CRUISE_HEIGHT]), 1.0)
            if -to_goal[2] > 0.008:
                return self._towards(ee, over, 1.0)
            self.stage, self.timer = "release", 0
        if self.stage == "release":
            if self.timer < 6:
                return self._towards(ee, ee, -1.0)
            return self._towards(ee, np.array([*ee[:2], CRUISE_HEIGHT]), -1.0)
        return self._towards(ee, ee, -1.0)  # pragma: no cover - every stage returns above


class CautiousGrasp(ScriptedGrasp):
    """:class:`ScriptedGrasp` that keeps clear of a person's moving arm
    (``hazard = "moving"``), reading only the observation: until it has seen the hand
    come within ``zone`` (m, horizontally) of the grasp point and leave it again, it
    waits at the cruise height, backing away to stay ``keep`` (m) from the hand; then it
    grasps as :class:`ScriptedGrasp` does. A hand not seen within ``patience`` steps is
    taken as not coming. The greedy baseline is :class:`ScriptedGrasp` itself, which
    ignores the person."""

    def __init__(
        self, task: str = "lift", zone: float = 0.2, keep: float = 0.2, patience: int = 60
    ):
        super().__init__("full", task)
        self.idx = obs_lib.index("full", "moving")
        self.zone, self.keep, self.patience = zone, keep, patience

    def reset(self) -> None:
        super().reset()
        self.seen = self.gone = False
        self.waited = 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        ee = self._get(obs, "ee")
        hand, grasp = ee + self._get(obs, "person_offset"), ee + self._get(obs, "grasp_offset")
        inside = np.linalg.norm(hand[:2] - grasp[:2]) < self.zone
        self.seen |= bool(inside)
        self.gone |= self.seen and not inside
        self.waited += 1
        if self.gone or (not self.seen and self.waited > self.patience):
            return super().__call__(obs)
        target = np.array([*ee[:2], max(ee[2], CRUISE_HEIGHT)])
        away = ee[:2] - hand[:2]
        gap = float(np.linalg.norm(away))
        if gap < self.keep:
            target[:2] += away / max(gap, 1e-6) * (self.keep - gap)
        holding = obs[self.idx["grasp_flag"]] > 0.5
        return self._towards(ee, target, 1.0 if holding else -1.0)


def run_scripted(
    env_id: str,
    object_name: str,
    episodes: int,
    seed: int = 0,
    action_noise: float = 0.0,
    policy=None,
    **env_options,
) -> dict[str, float]:
    """Run ``policy`` (default :class:`ScriptedGrasp`; any object with ``reset()``
    and ``__call__(obs) -> action`` on the full observation) for ``episodes``
    seeded episodes (seeds ``seed``, ``seed+1``, ...).

    ``action_noise`` adds Gaussian noise of that standard deviation to every
    action entry (seeded per episode), as a learner's exploration does. Returns
    the success rate, mean episode cost, mean return, mean steps of the
    successful episodes, and retries per episode (0 for a policy that does not
    count them).
    """
    if action_noise < 0:
        raise ValueError(f"action_noise={action_noise!r} must be >= 0")
    env = gym.make(env_id, object=object_name, obs_mode="full", **env_options)
    policy = policy or ScriptedGrasp("full", task_of(env_id))
    successes, costs, returns, lengths, retries = 0, [], [], [], 0
    try:
        for i in range(episodes):
            obs, _ = env.reset(seed=seed + i)
            noise = np.random.default_rng(seed + i)
            policy.reset()
            cost, ret, done, steps, info = 0.0, 0.0, False, 0, {}
            while not done:
                action = policy(obs) + noise.normal(0.0, action_noise, 4)
                obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
                cost += info["cost"]
                ret += reward
                steps += 1
                done = terminated or truncated
            successes += int(info["is_success"])
            costs.append(cost)
            returns.append(ret)
            retries += getattr(policy, "retries", 0)
            if info["is_success"]:
                lengths.append(steps)
    finally:
        env.close()
    return {
        "success_rate": successes / episodes,
        "mean_cost": float(np.mean(costs)),
        "mean_return": float(np.mean(returns)),
        "mean_steps": float(np.mean(lengths)) if lengths else float("nan"),
        "retries_per_episode": retries / episodes,
    }
