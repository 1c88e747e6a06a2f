"""A tiny constrained problem that trains in seconds.

Each of H steps the agent picks a in R; the reward is clip(a, -1, 1) and the
cost is max(clip(a, -1, 1), 0) ** 2, how far the action reaches into the costly
side. Unconstrained, the best policy always picks a >= 1 (episode cost H); under
a limit d < H the best one picks a = sqrt(d / H) on every step.

The trade-off is smooth on purpose: the Lagrangian's best response moves a little
when the multiplier does, so PPO-Lagrangian's episode cost settles about the limit.
With the first version's cost, 1 whenever a > 0, the best response jumps between
paying on every step and on none, and the multiplier cycled with a period of about
45 epochs: the cost of the last few epochs depended on where in the cycle the run
stopped, and the learning test passed on about half of all random streams.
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
        cost = max(a, 0.0) ** 2
        obs = np.array([self.t / HORIZON], np.float32)
        return obs, a, False, self.t >= HORIZON, {"cost": cost, "is_success": False}


if TOY_ID not in gym.registry:
    gym.register(TOY_ID, entry_point=ToyCostEnv)
