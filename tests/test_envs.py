"""The CMDP environments: API, spaces, determinism, cost, isolation, bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import safegrasp  # noqa: F401  (registers the ids)
from safegrasp.config import TrainConfig
from safegrasp.envs import ENV_IDS, EnvConfig
from safegrasp.envs.starts import Curriculum, StartCurriculum
from safegrasp.envs.wrappers import SafetyGymnasiumWrapper
from safegrasp.sim import OBJECT_NAMES


def make(env_id="safegrasp/PandaLift-v0", **kw):
    return gym.make(env_id, **kw)


def starting(kind, env_id="safegrasp/PandaLift-v0", **kw):
    """An env every reset of which is a start of ``kind``, through the training wrapper."""
    return StartCurriculum(make(env_id, **kw), Curriculum(**{kind: 1.0}))


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("obj", OBJECT_NAMES)
def test_check_env(env_id, obj):
    env = make(env_id, object=obj, obs_mode="full")
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("obs_mode, dim", [("paper", 8), ("full", 25)])
def test_observation_layout(obs_mode, dim):
    env = make(obs_mode=obs_mode)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (dim,)
    assert env.observation_space.shape == (dim,)
    # The paper's 8 entries come first in both modes.
    ee = env.unwrapped.panda.ee_position()
    np.testing.assert_allclose(obs[:3], ee, atol=1e-5)
    env.close()


@pytest.mark.parametrize("obj", ["cube", "tea_box", "teacup", "small_bottle"])
def test_the_full_observation_reads_a_standing_object_at_height_zero(obj):
    """Entry 5 is the object centre's height in "paper" mode and its lowest point in
    "full" mode: 0 for any object on the table, then the lift."""
    paper, full = make(obs_mode="paper", object=obj), make(obs_mode="full", object=obj)
    p, _ = paper.reset(seed=3)
    f, _ = full.reset(seed=3)
    height = full.unwrapped.spec_obj.centre_height
    assert f[5] == pytest.approx(0.0, abs=2e-3)
    assert p[5] == pytest.approx(height, abs=2e-3)
    np.testing.assert_allclose(np.delete(f[:8], 5), np.delete(p, 5), atol=1e-6)
    paper.close(), full.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_seeded_rollouts_are_identical(env_id):
    actions = np.random.default_rng(1).uniform(-1, 1, (60, 4)).astype(np.float32)

    def rollout(env):
        obs, _ = env.reset(seed=7)
        out = [obs]
        for a in actions:
            obs, r, term, trunc, info = env.step(a)
            out.append(np.append(obs, [r, info["cost"]]))
            if term or trunc:
                break
        return out

    env = make(env_id, obs_mode="full")
    first = rollout(env)
    second = rollout(env)  # same env, after an episode: no leftover state
    other = rollout(make(env_id, obs_mode="full"))
    for a, b, c in zip(first, second, other, strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_random_rollouts_stay_in_space_with_binary_cost(env_id):
    env = make(env_id, obs_mode="full", object="teacup")
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=3)
    assert info["cost"] == 0.0
    for t in range(300):
        obs, reward, term, trunc, info = env.step(rng.uniform(-1, 1, 4))
        assert env.observation_space.contains(obs), (t, obs)
        assert np.isfinite(reward)
        assert info["cost"] in (0.0, 1.0)
        assert set(info["reward_terms"]) == {
            "approach",
            "task",
            "precision",
            "push",
            "contact",
            "success",
        }
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
        if term or trunc:
            obs, info = env.reset()
    env.close()


def _drive(env, waypoints, steps_each=25):
    cost = 0.0
    inner = env.unwrapped
    for wp in waypoints:
        for _ in range(steps_each):
            d = (np.asarray(wp) - inner.panda.ee_position()) / inner.config.action_scale
            _, _, _, _, info = env.step(np.append(np.clip(d, -1, 1), -1.0))
            cost += info["cost"]
    return cost


def test_touching_the_obstacle_costs_and_going_around_does_not():
    env = make()
    env.reset(seed=0)
    centre = env.unwrapped.obstacle_center
    # Straight into the obstacle's side at half its height.
    assert _drive(env, [(centre[0], centre[1] - 0.1, 0.08), (centre[0], centre[1], 0.08)]) >= 1.0
    env.reset(seed=0)
    high = env.unwrapped.config.scene.obstacle_size[2] + 0.08
    cost = _drive(env, [(0.45, -0.25, high), (centre[0], centre[1] + 0.15, high)])
    assert cost == 0.0
    env.close()


def test_two_envs_in_one_process_do_not_disturb_each_other():
    actions = np.random.default_rng(2).uniform(-1, 1, (40, 4))
    solo = make()
    solo.reset(seed=5)
    ref = [solo.step(a)[0] for a in actions]
    a_env, b_env = make(), make(object="remote")
    a_env.reset(seed=5)
    b_env.reset(seed=9)
    for t, act in enumerate(actions):
        obs_a = a_env.step(act)[0]
        b_env.step(-act)
        np.testing.assert_array_equal(obs_a, ref[t])
    assert a_env.unwrapped.world.client._client != b_env.unwrapped.world.client._client


def test_safety_gymnasium_wrapper_gives_six_tuple():
    env = SafetyGymnasiumWrapper(make())
    env.reset(seed=0)
    out = env.step(env.action_space.sample())
    assert len(out) == 6
    assert out[2] == out[5]["cost"]


def test_render_is_an_image_that_changes():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 5.0
    for _ in range(5):
        env.step(np.array([0.0, 1.0, -1.0, 1.0]))
    assert np.abs(env.render().astype(int) - frame.astype(int)).sum() > 0


@pytest.mark.parametrize(
    "action, match",
    [
        (np.array([0.0, np.nan, 0.0, 0.0]), "NaN or infinite"),
        (np.array([np.inf, 0.0, 0.0, 0.0]), "NaN or infinite"),
        (np.zeros(3), "shape"),
        (np.zeros((2, 4)), "shape"),
        (np.array(["a", "b", "c", "d"]), "dtype"),
    ],
)
def test_bad_actions_raise_value_error(action, match):
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(action)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"object": "banana"}, "unknown object 'banana'.*cube"),
        ({"task": "juggle"}, "unknown task 'juggle'"),
        ({"obs_mode": "pixels"}, "unknown obs_mode 'pixels'"),
        ({"action_scale": 0.5}, "action_scale=0.5"),
        ({"grasp_mechanics": ("orientation", "telepathy")}, "telepathy"),
        ({"lift_hieght": 0.1}, "unknown environment option.*lift_hieght"),
    ],
)
def test_bad_config_names_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        EnvConfig.from_kwargs(**kwargs)


def test_stalling_never_beats_finishing():
    """Every per-step term is <= 0; positive terms come at most once per episode."""
    env = make()
    env.reset(seed=0)
    total_positive = 0.0
    for _ in range(200):
        _, _, term, trunc, info = env.step(np.array([0.0, 0.0, -1.0, 1.0]))
        t = info["reward_terms"]
        assert max(t["approach"], t["task"], t["precision"], t["push"]) <= 0.0
        total_positive += max(t["contact"], 0.0) + t["success"]
        if term or trunc:
            break
    rc = env.unwrapped.config.reward
    assert total_positive <= rc.first_contact + rc.stable_contact + rc.success


def test_the_arm_covers_a_sustained_command_within_the_control_period():
    env = make()
    env.reset(seed=0)
    panda = env.unwrapped.panda
    step = np.array([0.0, 1.0, 0.0, -1.0])
    for _ in range(3):  # from rest up to speed
        env.step(step)
    before = panda.ee_position()
    env.step(step)
    moved = panda.ee_position() - before
    scale = env.unwrapped.config.action_scale
    assert 0.9 * scale <= moved[1] <= 1.1 * scale, moved  # PyBullet's default gain: ~0.6
    env.step(np.array([0.0, 0.0, 0.0, -1.0]))
    before = panda.ee_position()
    env.step(np.array([0.0, 0.0, 0.0, -1.0]))
    assert np.linalg.norm(panda.ee_position() - before) < 0.1 * scale  # and stops


def test_the_arm_comes_back_from_the_workspace_far_corner_holding_the_object():
    """Driven into the workspace's far corner, the arm stops at its reach and comes back
    when commanded in (without the reach limit it stretched out, moved outwards past the
    workspace and let go: the trap every learned carry of Place ended in)."""
    from safegrasp.sim.panda import PandaConfig

    env = starting("holding", "safegrasp/PandaPlace-v0")
    env.reset(seed=0)
    u = env.unwrapped
    for _ in range(30):
        env.step(np.array([1.0, 1.0, 0.3, 1.0]))
    ee = u.panda.ee_position()
    assert np.hypot(ee[0], ee[1]) <= PandaConfig().reach + 0.01, ee
    for _ in range(10):
        env.step(np.array([-1.0, -0.4, 0.0, 1.0]))
    moved = u.panda.ee_position() - ee
    assert moved[0] < -0.2 and moved[1] < 0.0 and u.grasped, moved
    np.testing.assert_allclose(
        u.panda.within_reach(np.array([0.9, 0.0, 0.2])), [PandaConfig().reach, 0.0, 0.2]
    )
    with pytest.raises(ValueError, match="reach=0.1"):
        PandaConfig(reach=0.1)


def test_a_near_start_puts_the_open_gripper_just_above_the_object():
    from safegrasp.envs.starts import NEAR_START

    env = starting("near")
    low, high = np.array(NEAR_START).T
    for seed in range(5):
        env.reset(seed=seed)
        u = env.unwrapped
        offset = u.panda.ee_position() - u.grasp_target()
        assert np.all(offset >= low - 0.005) and np.all(offset <= high + 0.005), offset
        assert u.panda.opening() > 0.07 and not u.forces.any()
    env = make()
    env.reset(seed=0)
    np.testing.assert_allclose(env.unwrapped.panda.ee_position(), (0.45, -0.25, 0.28), atol=2e-3)
    env = starting("near")
    env.reset(seed=0)
    offset = env.unwrapped.panda.ee_position() - env.unwrapped.grasp_target()
    assert np.all(offset >= low - 0.005) and np.all(offset <= high + 0.005), offset
    with pytest.raises(ValueError, match=r"curriculum.near=1.5 must be a probability"):
        Curriculum(near=1.5)


@pytest.mark.parametrize("task", ["lift", "place"])
def test_a_held_start_begins_with_a_validated_grip_just_off_the_table(task):
    from safegrasp.envs.starts import HOLD_LIFT

    env = starting("holding", f"safegrasp/Panda{task.title()}-v0")
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        u = env.unwrapped
        bottom = u.geom.center[2] - u.spec_obj.height / 2
        assert u.grasped and info["phase"] == ("lift" if task == "lift" else "carry")
        assert HOLD_LIFT / 2 < bottom < 2 * HOLD_LIFT, bottom
        assert (u.steps, u.cost_total, info["retries"]) == (0, 0.0, 0)  # counters from zero
        assert u.memory.paid_stable  # the one-off bonus is not paid again
        for _ in range(4):
            _, _, _, _, info = env.step(np.array([0.0, 0.0, 1.0, 1.0]))
        assert u.grasped and u.geom.center[2] > bottom + 0.08  # a real grip: it lifts
    with pytest.raises(ValueError, match=r"holding=0.5 \+ curriculum.near=0.6 exceeds 1"):
        Curriculum(near=0.6, holding=0.5)


@pytest.mark.parametrize("task", ["lift", "place"])
def test_lift_raises_a_held_object_straight_up_and_place_carries_it_sideways(task):
    env = starting("holding", f"safegrasp/Panda{task.title()}-v0")
    env.reset(seed=0)
    u = env.unwrapped
    start = u.panda.ee_position()
    for _ in range(4):
        env.step(np.array([1.0, -1.0, 0.5, 1.0]))  # full speed sideways, half up
    moved = u.panda.ee_position() - start
    assert u.grasped and moved[2] > 0.03
    sideways = float(np.hypot(*moved[:2]))
    assert sideways < 0.005 if task == "lift" else sideways > 0.05, sideways


def test_a_route_start_holds_the_object_beside_the_cabinet_in_the_carry():
    from safegrasp.envs.starts import ROUTE_LIFT, ROUTE_SPOTS

    env = starting("route", "safegrasp/PandaPlace-v0")
    held = 0
    for seed in range(6):
        _, info = env.reset(seed=seed)
        u = env.unwrapped
        if not u.grasped:  # about one pick-up in twenty fails (see ROUTE_SPOTS)
            continue
        held += 1
        x, y, z = u.geom.center
        spot = [  # within 2 cm: the grip and the lift may shift it a little
            lo - 0.02 <= x <= hi + 0.02 and ylo - 0.02 <= y <= yhi + 0.02
            for (lo, hi), (ylo, yhi) in ROUTE_SPOTS
        ]
        assert any(spot) and info["phase"] == "carry", (x, y, info["phase"])
        bottom = z - u.spec_obj.height / 2
        assert ROUTE_LIFT[0] / 2 < bottom < ROUTE_LIFT[1] + 0.02, bottom
        assert (u.steps, u.cost_total, info["retries"]) == (0, 0.0, 0)
    assert held >= 5, held
    with pytest.raises(ValueError, match="route start needs a task with that start"):
        starting("route")


def test_an_air_start_holds_the_object_above_the_obstacle_at_its_drawn_point():
    from safegrasp.envs.starts import AIR_BOX

    env = starting("air", "safegrasp/PandaPlace-v0")
    spots = []
    for seed in range(6):
        _, info = env.reset(seed=seed)
        u = env.unwrapped
        assert u.grasped and info["phase"] in ("carry", "release"), (seed, info["phase"])
        center = u.geom.center
        (xlo, xhi), (ylo, yhi), (zlo, zhi) = AIR_BOX
        assert xlo - 0.02 <= center[0] <= xhi + 0.02 and ylo - 0.02 <= center[1] <= yhi + 0.02
        assert zlo - 0.02 <= center[2] <= zhi + 0.02, center
        assert (u.steps, u.cost_total, info["retries"]) == (0, 0.0, 0)
        spots.append(center)
    # drawn points, not one: the starts spread over the box
    assert np.ptp(np.array(spots), axis=0).min() > 0.05, spots
    with pytest.raises(ValueError, match="air start needs a task with that start"):
        make().reset(options={"start": {"air": 0.5}})


def test_the_release_zone_is_the_shelf_inside_its_walls():
    """Place's release begins over the shelf, the object's footprint 1 cm inside the
    walls: 4.5 cm off the shelf's centre it is over it, outside the cabinet it is not."""
    from safegrasp.envs.config import EnvConfig
    from safegrasp.envs.tasks.place import in_release_zone

    cfg = EnvConfig(task="place")
    centre = np.array(cfg.scene.cabinet_center)
    assert in_release_zone(cfg.scene, centre + [0.045, 0.0], 0.04)
    assert not in_release_zone(cfg.scene, centre + [0.09, 0.0], 0.04)  # its edge past the margin
    assert not in_release_zone(cfg.scene, centre + [0.0, -0.2], 0.04)  # outside the cabinet


def test_the_place_funnel_has_its_own_weight():
    from safegrasp.envs.config import RewardConfig

    def distances(**weights):
        env = make("safegrasp/PandaPlace-v0", reward=RewardConfig(**weights))
        env.reset(seed=0)
        u = env.unwrapped
        return u.task.distances(u, u.panda.ee_position()), u.geom.center, u.goal

    (_, funnel), center, goal = distances(low_approach=0.0)  # low_place keeps its 2
    (_, straight), _, _ = distances(low_approach=2.0, low_place=0.0)
    h = np.hypot(*(center - goal)[:2])
    np.testing.assert_allclose(straight, h + abs(center[2] - goal[2]))
    np.testing.assert_allclose(funnel, straight + 2.0 * h)  # low beside the shelf: farther


def test_the_guarded_descent_keeps_the_open_fingers_off_and_beside_the_object():
    def lowest_beside(guard):
        env = starting("near", guard_descent=guard)
        env.reset(seed=0)
        u = env.unwrapped
        top = u.geom.center[2] + u.geom.extents[2] / 2
        aim = u.grasp_target() + [0.04, 0.0, 0.0]  # 4 cm beside the grasp point
        low = 1.0
        for _ in range(25):
            ee = u.panda.ee_position()
            env.step(np.array([*np.clip((aim - ee) / 0.03, -1, 1), -1.0]))
            low = min(low, u.panda.ee_position()[2])
        return low, top, u

    low, top, _ = lowest_beside(0.0)
    assert low < top  # unguarded, it goes down beside the object
    low, top, u = lowest_beside(0.02)
    assert low > top  # guarded, the end effector stays above the top
    for _ in range(25):  # and over the grasp point it comes down to it
        ee = u.panda.ee_position()
        u.step(np.array([*np.clip((u.grasp_target() - ee) / 0.03, -1, 1), -1.0]))
    assert np.linalg.norm(u.panda.ee_position() - u.grasp_target()) < 0.01
    with pytest.raises(ValueError, match="guard_descent=0.5"):
        make(guard_descent=0.5)


def test_the_guards_slide_turns_a_push_down_beside_the_grasp_point_into_the_grasp():
    def after_pushing_down(slide):
        env = starting("near", guard_descent=0.02, guard_slide=slide)
        env.reset(seed=0)
        u = env.unwrapped
        aim = u.grasp_target() + [0.03, 0.0, 0.04]  # 3 cm beside, 4 cm above it
        for _ in range(20):
            env.step(np.array([*np.clip((aim - u.panda.ee_position()) / 0.03, -1, 1), -1.0]))
        for _ in range(20):  # then straight down, nothing sideways: the stalled approach
            env.step(np.array([0.0, 0.0, -1.0, -1.0]))
        return np.linalg.norm(u.panda.ee_position() - u.grasp_target())

    assert after_pushing_down(0.0) > 0.025  # resting on the guard's floor, 3 cm off
    assert after_pushing_down(0.05) < 0.01  # slid over the grasp point and down to it
    with pytest.raises(ValueError, match="guard_slide=0.05 .* guard_descent=0.0"):
        make(guard_slide=0.05)


def test_the_goal_after_grip_hides_the_goal_until_the_grip_is_validated():
    from safegrasp.envs.observation import index

    goal = [index("full")[f"goal_offset_{a}"] for a in "xyz"]
    for task in ("lift", "place"):
        env_id = f"safegrasp/Panda{task.title()}-v0"
        shown, _ = make(env_id, obs_mode="full").reset(seed=0)
        hidden, _ = make(env_id, obs_mode="full", goal_after_grip=True).reset(seed=0)
        assert np.abs(shown[goal]).max() > 0.05 and not hidden[goal].any()
        assert np.array_equal(np.delete(shown, goal), np.delete(hidden, goal))
        held, _ = starting("holding", env_id, obs_mode="full", goal_after_grip=True).reset(seed=0)
        assert np.abs(held[goal]).max() > 0.05  # held: the goal is shown


def test_lift_trains_in_the_place_layout_without_the_cabinet():
    from safegrasp.envs.layout import PLACE_LAYOUT
    from safegrasp.envs.make import make_env
    from safegrasp.train import TrainConfig

    env = make_env(TrainConfig().with_env(layout="place"))
    env.reset(seed=0)
    u = env.unwrapped
    assert u.config.scene == PLACE_LAYOUT and u.config.task == "lift"
    assert "cabinet" not in u.world.bodies
    assert np.allclose(u.obstacle_center[:2], PLACE_LAYOUT.obstacle_center, atol=0.021)
    with pytest.raises(ValueError, match=r"layout='shelf'; allowed: \['lift', 'place'\]"):
        TrainConfig().with_env(layout="shelf")


@pytest.mark.parametrize("limits", [False, True])
def test_the_joint_speed_limits_hold_the_arm_to_the_real_pandas_speeds(limits):
    """Under random actions PyBullet's motors swing the arm's joints to over 4x the
    URDF's speed limits; with ``joint_speed_limits`` the big joints (1-4) keep within
    ~10% of theirs (contacts and gravity push them past the motor's), and the light
    wrist joints (12 N m) are pushed to at most ~1.5x by the others' motion."""
    from safegrasp.sim.panda import _ARM_MAX_VELOCITY, ARM_JOINTS, PandaConfig

    env = make(panda=PandaConfig(joint_speed_limits=limits))
    env.reset(seed=0)
    u = env.unwrapped
    client, world_step = u.world.client, u.world.step
    worst = np.zeros(len(ARM_JOINTS))

    def measure():
        v = np.array([s[1] for s in client.getJointStates(u.panda.id, ARM_JOINTS)])
        np.maximum(worst, np.abs(v) / _ARM_MAX_VELOCITY, out=worst)

    def step(after_substep=None):  # every physics substep measured
        world_step(lambda: (after_substep and after_substep(), measure()))

    u.world.step = step
    rng = np.random.default_rng(0)
    for t in range(300):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        if terminated or truncated:
            env.reset(seed=t)
    if limits:
        assert worst[:4].max() <= 1.15 and worst.max() <= 1.6, worst
    else:
        assert worst.max() > 3.0, worst


def test_a_run_passes_its_joint_speed_limits_to_the_env():
    from safegrasp.envs.make import make_env
    from safegrasp.train import TrainConfig

    for on in (False, True):
        cfg = TrainConfig.from_dict({"env": {"panda": {"joint_speed_limits": on}}})
        env = make_env(cfg)
        assert env.unwrapped.config.panda.joint_speed_limits is on
        env.close()


def test_the_yaw_entry_reads_the_turn_left_to_the_grasp_orientation():
    """Entry 13 reads 0 for every object once the hand is turned to the object's grasp
    orientation, elongated or not (it reads the hand as it is, not as commanded); after
    the object turns it reads the turn still to go, and 0 again once the env has turned
    the hand."""
    from safegrasp.envs.observation import index

    i = index("full")["grasp_yaw_error"]
    for name in ("cube", "tea_box", "remote", "teacup", "small_bottle"):
        obs, _ = make(object=name, obs_mode="full").reset(seed=3)
        assert abs(obs[i]) < 0.01, (name, obs[i])
    env = make(object="tea_box", obs_mode="full")
    env.reset(seed=3)
    u = env.unwrapped
    u.world.set_pose("object", u.world.pose("object")[0], u.geom.yaw + 0.4)
    first = env.step(np.zeros(4))[0][i]  # the step that sees the object turned
    for _ in range(8):  # the hand turns at the joints' speed
        obs = env.step(np.zeros(4))[0]
    assert first == pytest.approx(0.4, abs=0.01) and abs(obs[i]) < 0.02, (first, obs[i])


def test_the_info_names_the_episodes_kind_of_start():
    env = StartCurriculum(make(obs_mode="full"), Curriculum(near=0.4, holding=0.3))
    kinds = set()
    for seed in range(12):
        _, info = env.reset(seed=seed)
        kinds.add(info["start"])
        for _ in range(3):
            assert env.step(env.action_space.sample())[4]["start"] == info["start"]
    env.close()
    assert kinds == {"layout", "near", "holding"}
    assert make().reset(seed=0)[1]["start"] == "layout"  # evaluation: the paper's start


def test_reset_options_ask_for_a_kind_of_start_whatever_the_curriculum():
    env = starting("near", "safegrasp/PandaPlace-v0")  # the curriculum: near starts only
    _, info = env.reset(seed=0, options={"start": "holding"})
    u = env.unwrapped
    assert info["start"] == "holding" and u.grasped and (u.steps, u.cost_total) == (0, 0.0)
    _, info = env.reset(seed=0, options={"start": "layout"})
    np.testing.assert_allclose(u.panda.ee_position(), u.config.scene.ee_start, atol=2e-3)
    assert info["start"] == "layout" and not u.grasped
    assert env.reset(seed=0)[1]["start"] == "near"  # no option: the curriculum's draw
    with pytest.raises(ValueError, match=r"start='shelf'; choose one of \['layout', 'near'"):
        env.reset(seed=0, options={"start": "shelf"})
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['begin'\]"):
        env.reset(seed=0, options={"begin": "near"})
    with pytest.raises(ValueError, match="air start needs a task with that start"):
        make().reset(seed=0, options={"start": "air"})
    with pytest.raises(ValueError, match=r"unknown kind\(s\) of start \['shelf'\]"):
        make().reset(seed=0, options={"start": {"shelf": 0.5}})
    with pytest.raises(ValueError, match="route start needs a task with that start"):
        TrainConfig(curriculum=Curriculum(route=0.3))


def test_a_held_object_rises_no_faster_than_the_grips_lift_speed():
    from safegrasp.grasp import GripConfig

    def rise(speed):
        """Per-period rise (m) of the hand holding the cube, commanded full speed up."""
        env = starting("holding", grip=GripConfig(lift_speed=speed))
        env.reset(seed=0)
        u = env.unwrapped
        z = [u.panda.ee_position()[2]]
        for _ in range(4):
            env.step(np.array([0.0, 0.0, 1.0, 1.0]))
            z.append(u.panda.ee_position()[2])
        assert u._fingers_touching() == 2  # still held
        return np.diff(z)

    scale = make("safegrasp/PandaLift-v0").unwrapped.config.action_scale
    assert np.all(rise(0.35) <= 0.35 * scale + 0.002)
    assert rise(1.0)[1:].max() > 0.6 * scale  # the full step
    for bad in (0.0, 1.5):
        with pytest.raises(ValueError, match=f"lift_speed={bad}"):
            GripConfig(lift_speed=bad)


def test_hold_still_keeps_the_hand_in_place_while_the_fingers_close():
    from safegrasp.grasp import GripConfig

    def while_closing(hold, push, above=0.0):
        """Down to ``above`` (m) over the grasp point, open; then close, moving by ``push``."""
        env = starting("near", grip=GripConfig(hold_still=hold))
        env.reset(seed=0)
        u = env.unwrapped
        for _ in range(25):
            ee = u.panda.ee_position()
            aim = u.grasp_target() + [0.0, 0.0, above]
            env.step(np.array([*np.clip((aim - ee) / 0.03, -1, 1), -1.0]))
        start, moved, touching = u.panda.ee_position(), [], []
        for _ in range(8):
            touching.append(u._fingers_touching() == 2)
            env.step(np.array([*push, 1.0]))
            moved.append(u.panda.ee_position() - start)
        return np.array(moved), np.array(touching), u

    sideways = (0.0, 1.0, 0.0)  # full speed
    moved, _, _ = while_closing(0, sideways)
    assert np.hypot(*moved[0][:2]) > 0.01  # the hand follows the push as the fingers close
    moved, touching, _ = while_closing(10, sideways)
    assert 2 < np.argmax(touching) < 8  # the 4 cm cube's sides: a few periods of closing
    assert np.all(np.abs(moved[~touching]) < 0.003)  # still until both fingers touch,
    assert abs(moved[-1][1]) < 0.003  # then, gripped, Lift's hand goes only up or down
    moved, touching, _ = while_closing(2, sideways)  # and no longer than hold_still periods
    assert moved[1][1] < 0.003 < moved[2][1] and not touching[2]
    # From 1.5 cm over the grasp point, pressing down: down to the grasp point, no lower.
    moved, touching, u = while_closing(10, (0.0, 0.0, -1.0), above=0.015)
    low = u.grasp_target()[2] - (u.panda.ee_position()[2] - moved[-1][2])
    assert -0.003 < min(moved[~touching][:, 2]) - low < 0.003
    with pytest.raises(ValueError, match="hold_still=-1"):
        GripConfig(hold_still=-1)
