"""The person's moving arm: its path, the separation cost, the kinematic body, its errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from safegrasp.config import TrainConfig
from safegrasp.envs.config import EnvConfig
from safegrasp.envs.hazard import ArmPath, MovingArm, PersonConfig, min_jerk
from safegrasp.envs.observation import index
from safegrasp.envs.scripted import CautiousGrasp, ScriptedGrasp, run_scripted
from safegrasp.sim import World
from safegrasp.sim.person import HAND_SIZE

LIFT = "safegrasp/PandaLift-v0"


def hand_track(seed: int, steps: int = 40) -> np.ndarray:
    env = gym.make(LIFT, obs_mode="full", hazard="moving")
    env.reset(seed=seed)
    track = [env.step(np.zeros(4))[4]["hazard"]["position"] for _ in range(steps)]
    env.close()
    return np.array(track)


def test_the_path_is_smooth_and_deterministic_for_a_seed():
    a, b, c = hand_track(3), hand_track(3), hand_track(4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    cfg = PersonConfig()
    path = ArmPath.draw(cfg, np.random.default_rng(0), np.array([0.5, 0.0, 0.02]), 0.03, 0.04)
    times = np.arange(0.0, path.end + 0.5, 1e-3)
    pos = np.array([path.at(t)[0] for t in times])
    vel = np.array([path.at(t)[1] for t in times])
    central = (pos[2:] - pos[:-2]) / 2e-3
    np.testing.assert_allclose(central, vel[1:-1], atol=1e-3)  # v = dx/dt
    assert np.abs(np.diff(vel, axis=0)).max() < 0.01  # no jump in velocity
    np.testing.assert_allclose(pos[0], path.rest)
    np.testing.assert_allclose(pos[-1], path.rest)
    peak = np.linalg.norm(vel, axis=1).max()
    assert peak == pytest.approx(1.875 * cfg.reach / path.duration, rel=1e-3)
    assert min_jerk(0.0) == (0.0, 0.0) and min_jerk(1.0) == (1.0, 0.0)


def probe_world(gap: float, arm_velocity=(0.0, 0.0, 0.0)):
    """A 2 cm cube `gap` m in front of the hand's near face, and an arm at its target
    moving at ``arm_velocity`` (m/s) there."""
    world = World()
    c = world.client
    hand = np.array([0.6, 0.0, 0.1])
    col = world.shape("createCollisionShape", c.GEOM_BOX, halfExtents=[0.01] * 3)
    front = hand[0] - HAND_SIZE[0] / 2 - gap - 0.01
    world.add("probe", c.createMultiBody(0.0, col, -1, [front, 0.0, 0.1]))
    cfg = PersonConfig(separation=0.05, separation_time=0.1)
    arm = MovingArm(cfg, 1 / 240)
    arm.path = ArmPath(hand, hand, 0.0, 0.0, 1.0, 10.0)
    arm.place(world)
    arm.state = lambda: (hand, np.asarray(arm_velocity, float))  # the hand's velocity here
    return world, arm


@pytest.mark.parametrize(
    ("gap", "velocity", "fires"),
    [
        (0.048, (0, 0, 0), True),
        (0.052, (0, 0, 0), False),
        (0.052, (-0.5, 0, 0), True),  # closing at 0.5 m/s: 5 + 5 cm
        (0.098, (-0.5, 0, 0), True),
        (0.102, (-0.5, 0, 0), False),
        (0.052, (0.5, 0, 0), False),  # moving away: no growth
    ],
)
def test_the_separation_cost_fires_at_d_sep_and_not_before(gap, velocity, fires):
    world, arm = probe_world(gap, velocity)
    assert arm.too_close(world, "probe", lambda: np.zeros(3)) is fires
    world.close()


def test_the_arm_is_never_pushed_and_contact_and_separation_are_told_apart():
    person = PersonConfig(start=(0.0, 0.0), pause=(9.0, 9.0), gap=(0.05, 0.05))
    env = gym.make(LIFT, obs_mode="full", hazard="moving", person=person)
    obs, info = env.reset(seed=1)
    arm, world = env.unwrapped.arm, env.unwrapped.world
    idx = index("full", "moving")
    seen = {"contact": 0, "separation_only": 0}
    for _ in range(60):
        offset = obs[[idx[f"person_offset_{a}"] for a in "xyz"]]
        obs, _, term, trunc, info = env.step(np.array([*np.clip(offset / 0.03, -1, 1), -1.0]))
        hz = info["hazard"]
        np.testing.assert_allclose(world.pose("person")[0], arm.state()[0], atol=1e-9)
        np.testing.assert_allclose(hz["position"], arm.state()[0])
        assert info["cost"] == float(hz["contact"] or hz["separation"])
        seen["contact"] += hz["contact"]
        seen["separation_only"] += hz["separation"] and not hz["contact"]
        if term or trunc:
            break
    assert seen["contact"] > 0 and seen["separation_only"] > 0  # the robot drove into it
    env.close()


def test_the_observation_gains_the_arm():
    env = gym.make(LIFT, obs_mode="full", hazard="moving")
    obs, info = env.reset(seed=0)
    idx = index("full", "moving")
    assert obs.shape == (32,) and env.observation_space.shape == (32,)
    ee = obs[[idx[f"ee_{a}"] for a in "xyz"]]
    offset = obs[[idx[f"person_offset_{a}"] for a in "xyz"]]
    np.testing.assert_allclose(ee + offset, info["hazard"]["position"], atol=1e-5)
    assert obs[idx["obstacle_distance"]] == 0.5  # no plate
    assert "obstacle" not in env.unwrapped.world.bodies
    assert env.render() is None
    env.close()
    paper = gym.make(LIFT, obs_mode="paper", hazard="moving")
    assert paper.reset(seed=0)[0].shape == (15,)
    paper.close()
    static = gym.make(LIFT, obs_mode="full")
    assert static.reset(seed=0)[1]["hazard"]["kind"] == "static"
    static.close()


def test_the_preset_limit_tells_the_greedy_controller_from_the_cautious_one():
    limit = TrainConfig.from_file("configs/lift_person.toml").ppo.cost_lim
    opts = {"hazard": "moving", "max_episode_steps": 100}
    greedy = run_scripted(LIFT, "cube", 6, seed=10_000, policy=ScriptedGrasp(), **opts)
    cautious = run_scripted(LIFT, "cube", 6, seed=10_000, policy=CautiousGrasp(), **opts)
    assert greedy["success_rate"] == 1.0 and cautious["success_rate"] == 1.0
    assert greedy["mean_cost"] > limit > cautious["mean_cost"]
    assert (
        greedy["mean_steps"] < cautious["mean_steps"]
        and greedy["mean_return"] > cautious["mean_return"]
    )  # without a limit, cutting through the person's space pays


def test_bad_person_settings_get_clear_errors():
    with pytest.raises(ValueError, match=r"person.speed=\(0.9, 0.1\)"):
        PersonConfig(speed=(0.9, 0.1))
    with pytest.raises(ValueError, match="person.separation=-0.01"):
        PersonConfig(separation=-0.01)
    with pytest.raises(ValueError, match="unknown hazard 'flying'"):
        EnvConfig(hazard="flying")
    with pytest.raises(ValueError, match=r"unknown env.person option\(s\) \['d_sep'\]"):
        TrainConfig.from_dict({"env": {"person": {"d_sep": 0.1}}})


def test_the_preset_reads():
    cfg = TrainConfig.from_file("configs/lift_person.toml")
    assert cfg.env.hazard == "moving" and cfg.ppo.cost_lim < 25
    assert cfg.env.person == PersonConfig()


def test_the_arm_is_drawn_and_works_in_place():
    person = PersonConfig(start=(0.0, 0.0), pause=(9.0, 9.0))
    env = gym.make(LIFT, obs_mode="full", hazard="moving", person=person, render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render().astype(int)
    for _ in range(30):  # the hand reaches its pause beside the object
        env.step(np.zeros(4))
    after = env.render().astype(int)
    env.close()
    assert (np.abs(after - before).sum(axis=2) > 60).sum() > 300  # its pixels, not noise
    place = run_scripted("safegrasp/PandaPlace-v0", "cube", 2, seed=0, hazard="moving")
    assert place["success_rate"] == 1.0
