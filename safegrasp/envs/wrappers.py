"""Wrappers around the Gymnasium environments."""

from __future__ import annotations

import gymnasium as gym


class SafetyGymnasiumWrapper(gym.Wrapper):
    """Gives Safety-Gymnasium's 6-tuple ``(obs, reward, cost, terminated, truncated, info)``.

    The cost is read from ``info["cost"]``, which stays in ``info`` too.
    """

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, float(info["cost"]), terminated, truncated, info
