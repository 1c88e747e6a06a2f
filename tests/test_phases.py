"""The coordinator: phase transitions and retries, alone and in the environment."""

import gymnasium as gym
import numpy as np

from safegrasp.envs.phases import Coordinator
from safegrasp.envs.scripted import ScriptedGrasp
from safegrasp.envs.tasks.lift import LIFT
from safegrasp.envs.tasks.place import PLACE


def test_validated_grip_moves_to_lift_and_a_drop_goes_back_to_approach():
    c = Coordinator(LIFT.held_phase)
    assert c.update(near_grasp=False, grasped=False, over_goal=False, done=False) == 0
    assert c.update(True, False, False, False) == 1  # at the grasp point: grasp
    assert c.update(True, True, False, False) == 2  # validated: lift
    assert c.update(False, False, False, False) == 0  # dropped: approach again
    assert c.retries == 1
    c.update(True, True, False, False)
    c.update(True, True, False, True)  # success ends the episode: no retry
    assert c.retries == 1


def test_place_phases():
    c = Coordinator(PLACE.held_phase)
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


def test_a_stall_counts_only_low_open_and_getting_no_closer():
    c = Coordinator(LIFT.held_phase, stall_steps=3)
    for d in (0.05, 0.049, 0.05, 0.048):  # four steps within 5 mm: stalled at the fourth
        stalled = c.stalled(d, low=True, grasped=False, closing=False)
    assert stalled
    c.retry()
    assert c.retries == 1 and c.phase == 0
    for d in (0.05, 0.04, 0.03, 0.02):  # getting closer
        assert not c.stalled(d, low=True, grasped=False, closing=False)
    for kw in ({"low": False}, {"grasped": True}, {"closing": True}, {"waiting": True}):  # resets
        args = {"low": True, "grasped": False, "closing": False, **kw}
        assert not any(c.stalled(0.05, **args) for _ in range(6))
    assert not any(
        Coordinator(LIFT.held_phase).stalled(0.05, True, False, False) for _ in range(20)
    )


def _sit_beside_the_cube(env, steps):
    """Drive the open hand 6 cm beside the grasp point down to its height, then (after
    60 steps, or once a retry has backed it off) hold still."""
    u = env.unwrapped
    infos = []
    for i in range(60 + steps):
        target = u.grasp_target() + np.array([0.0, 0.06, 0.1 if i < 30 else 0.0])
        steer = i < 60 and not (infos and infos[-1]["retries"])
        d = np.clip((target - u.panda.ee_position()) / 0.03, -1, 1) if steer else np.zeros(3)
        _, _, _, _, info = env.step(np.array([*d, -1.0]))
        info["low"] = bool(u.panda.ee_position()[2] < u.grasp_target()[2] + 0.05)
        infos.append(info)
    return infos


def test_a_stalled_approach_backs_off_above_the_grasp_point_and_counts_a_retry():
    from safegrasp.envs.core import RETRY_HEIGHT

    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full", retry_stall=5)
    env.reset(seed=0)
    infos = _sit_beside_the_cube(env, 20)
    first = next(i for i, info in enumerate(infos) if info["retries"])
    low = next(i for i, info in enumerate(infos) if info["low"])
    assert first >= low + 5  # not before 5 steps low without getting closer
    assert infos[first]["control_periods"] > 1 and infos[first]["phase"] == "approach"
    u = env.unwrapped
    ee = u.panda.ee_position()  # still (zero actions) where the back-off left it
    assert np.linalg.norm(ee - (u.grasp_target() + [0, 0, RETRY_HEIGHT])) < 0.015
    assert infos[-1]["retries"] == 1  # high above the grasp point: no new stall
    off = gym.make("safegrasp/PandaLift-v0", obs_mode="full")
    off.reset(seed=0)
    infos = _sit_beside_the_cube(off, 20)
    assert infos[-1]["retries"] == 0 and all(i["control_periods"] == 1 for i in infos)


def test_a_wait_while_the_person_s_arm_is_in_the_workspace_is_no_stall():
    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full", hazard="moving", retry_stall=5)
    env.reset(seed=0)
    infos = _sit_beside_the_cube(env, 35)
    first = next(i for i, info in enumerate(infos) if info["retries"])
    low = next(i for i, info in enumerate(infos) if info["low"])
    u = env.unwrapped
    period, gone = u.config.physics.control_period, u.arm.path.end
    assert (low + 5) * period < gone  # low and no closer for 5 steps while the arm was there
    assert first * period >= gone  # the retry came only once it had withdrawn


def test_retry_stall_must_be_a_step_count():
    import pytest

    from safegrasp.envs import EnvConfig
    from safegrasp.train import TrainConfig

    for bad in (-1, 101, 2.5):
        with pytest.raises(ValueError, match=f"retry_stall={bad!r} must be an integer"):
            EnvConfig(retry_stall=bad)
        with pytest.raises(ValueError, match="retry_stall"):
            TrainConfig().with_env(retry_stall=bad)
