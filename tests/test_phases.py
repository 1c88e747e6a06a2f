"""The coordinator: phase transitions and retries, alone and in the environment."""

import gymnasium as gym
import numpy as np

from safegrasp.envs.phases import Coordinator
from safegrasp.envs.scripted import ScriptedGrasp


def test_validated_grip_moves_to_lift_and_a_drop_goes_back_to_approach():
    c = Coordinator("lift")
    assert c.update(near_grasp=False, grasped=False, over_goal=False, done=False) == 0
    assert c.update(True, False, False, False) == 1  # at the grasp point: grasp
    assert c.update(True, True, False, False) == 2  # validated: lift
    assert c.update(False, False, False, False) == 0  # dropped: approach again
    assert c.retries == 1
    c.update(True, True, False, False)
    c.update(True, True, False, True)  # success ends the episode: no retry
    assert c.retries == 1


def test_place_phases():
    c = Coordinator("place")
    c.update(True, True, False, False)
    assert c.name == "carry"
    c.update(True, True, True, False)
    assert c.name == "release"
    c.update(False, False, True, False)  # let go above the goal: no retry
    assert c.name == "release" and c.retries == 0
    c.update(False, False, False, False)  # knocked off the goal: start again
    assert c.name == "approach"


def test_dropping_the_object_in_the_env_counts_a_retry():
    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full")
    obs, _ = env.reset(seed=0)
    policy = ScriptedGrasp("full", lift_z=0.06)  # hold it just under the lift threshold
    info = {}
    for _ in range(120):
        obs, _, term, _, info = env.step(policy(obs))
        if policy.stage == "lift" and info["grasped"] and obs[2] > 0.05:
            break
    assert info["phase"] == "lift" and info["retries"] == 0 and not term
    for _ in range(5):  # open the gripper: the cube falls
        obs, _, _, _, info = env.step(np.array([0.0, 0.0, 0.0, -1.0]))
    assert info["phase"] in ("approach", "grasp")
    assert info["retries"] == 1


def test_phase_rewards_follow_the_acting_phase_through_a_scripted_lift():
    from safegrasp.envs.rewards import PHASE_TERMS

    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full", phase_rewards=True)
    obs, info = env.reset(seed=1)
    policy, acting, seen = ScriptedGrasp("full"), info["phase"], set()
    for _ in range(200):
        obs, reward, term, trunc, info = env.step(policy(obs))
        assert set(info["reward_terms"]) == set(PHASE_TERMS[acting])
        assert reward == sum(info["reward_terms"].values())
        seen.add(acting)
        acting = info["phase"]
        if term or trunc:
            break
    assert term and info["is_success"]
    assert seen == {"approach", "grasp", "lift"}
