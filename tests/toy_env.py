"""A tiny constrained problem that trains in seconds.

Each of H steps the agent picks a in R; the reward is clip(a, -1, 1) and the
cost is 1 whenever a > 0. Unconstrained, the best policy always picks a > 0
(episode cost H); under a limit d < H it must keep a <= 0 on most steps.
"""

import gymnasium as gym
import numpy as np

TOY_ID = "SafeGraspToy-v0"
HORIZON = 10


class ToyCostEnv(gym.Env):
    observation_space = gym.spaces.Box(0.0, 1.0, (1,), dtype=np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {"cost": 0.0}

    def step(self, action):
        a = float(np.clip(np.asarray(action).ravel()[0], -1.0, 1.0))
        self.t += 1
        cost = 1.0 if a > 0.0 else 0.0
        obs = np.array([self.t / HORIZON], np.float32)
        return obs, a, False, self.t >= HORIZON, {"cost": cost, "is_success": False}


if TOY_ID not in gym.registry:
    gym.register(TOY_ID, entry_point=ToyCostEnv)
