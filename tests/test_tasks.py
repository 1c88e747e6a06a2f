"""A task is one class and one registration: a push task defined here, and the shipped ones."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from safegrasp.envs import ENV_IDS, task_of
from safegrasp.envs.phases import PHASES
from safegrasp.envs.tasks import TASKS, Task, get_task, register


class Push(Task):
    """Push the object 6 cm along +y; done within 2 cm of there."""

    name, env_id = "push", "safegrasp/TestPush-v0"
    phases = PHASES[:2]

    def goal(self, env):
        return env.world.pose("object")[0] + np.array([0.0, 0.06, 0.0])

    def distances(self, env, ee):
        return self.approach(env, ee), float(np.linalg.norm(env.geom.center[:2] - env.goal[:2]))

    def success(self, env, ee, grasped):
        return bool(np.linalg.norm(env.world.pose("object")[0][:2] - env.goal[:2]) < 0.02)


@pytest.fixture
def push():
    task = register(Push())
    yield task
    del TASKS[task.name]
    del gym.registry[task.env_id]


def test_a_new_task_is_a_class_and_a_registration(push):
    env = gym.make(push.env_id, obs_mode="full", phase_rewards=True)
    obs, _ = env.reset(seed=0)
    u = env.unwrapped
    offset = [obs[21], obs[22], obs[23]]  # goal_offset_*: the task's goal
    np.testing.assert_allclose(offset, [0.0, 0.06, 0.0], atol=1e-6)
    _, _, terminated, _, info = env.step(np.zeros(4))
    assert not terminated and info["phase"] == "approach"
    pos, orn = u.world.pose("object")
    u.world.client.resetBasePositionAndOrientation(u.world.body("object"), u.goal, orn)
    _, reward, terminated, _, info = env.step(np.zeros(4))
    assert terminated and info["is_success"]
    env.close()
    assert len(get_task("push").phases) == 2


def test_the_shipped_tasks_and_bad_ones():
    assert sorted(task_of(i) for i in ENV_IDS) == ["lift", "place", "reach"]
    assert get_task("place").start_kinds == ("route", "air")
    with pytest.raises(ValueError, match="unknown task 'pour'; choose one of"):
        get_task("pour")
    with pytest.raises(ValueError, match="must start with approach, grasp"):
        register(type("Bad", (Task,), {"name": "bad", "env_id": "x/Bad-v0", "phases": ("lift",)})())
    assert "bad" not in TASKS
