"""A scripted controller on the observation alone proves the physics holds a grasp."""

from dataclasses import replace

import numpy as np
import pytest

from safegrasp.envs.scripted import ScriptedGrasp, run_scripted
from safegrasp.sim import OBJECT_NAMES


@pytest.mark.parametrize("obj", OBJECT_NAMES)
def test_scripted_lift_succeeds_on_every_object(obj):
    result = run_scripted("safegrasp/PandaLift-v0", obj, episodes=10, seed=100)
    assert result["success_rate"] >= 0.9, result
    assert result["mean_cost"] == 0.0, result


@pytest.mark.parametrize("obj", ["cube", "remote"])
def test_scripted_place_puts_the_object_in_the_cabinet(obj):
    result = run_scripted("safegrasp/PandaPlace-v0", obj, episodes=4, seed=200)
    assert result["success_rate"] >= 0.75, result


def test_catalogue_objects_fit_the_gripper():
    from safegrasp.sim import catalogue

    for spec in catalogue().values():
        assert spec.fits_gripper(), spec.name


def test_action_noise_is_seeded_and_costs_return():
    clean = run_scripted("safegrasp/PandaLift-v0", "cube", episodes=2, seed=0)
    noisy = run_scripted("safegrasp/PandaLift-v0", "cube", episodes=2, seed=0, action_noise=0.4)
    again = run_scripted("safegrasp/PandaLift-v0", "cube", episodes=2, seed=0, action_noise=0.4)
    np.testing.assert_equal(noisy, again)  # NaN mean_steps when nothing succeeded
    assert clean["success_rate"] == 1.0 and noisy["mean_return"] < clean["mean_return"]
    with pytest.raises(ValueError, match="action_noise=-0.1"):
        run_scripted("safegrasp/PandaLift-v0", "cube", episodes=1, action_noise=-0.1)


def test_scripted_place_carries_from_a_held_start():
    result = run_scripted("safegrasp/PandaPlace-v0", "cube", episodes=2, seed=300, start="holding")
    assert result["success_rate"] == 1.0, result


class NeverOpens:
    """The scripted controller with its gripper command held at "close": it carries the
    object onto the shelf and would hold it there to the end."""

    def __init__(self):
        self.inner = ScriptedGrasp("full", "place")

    def reset(self):
        self.inner.reset()

    def __call__(self, obs):
        return np.array([*self.inner(obs)[:3], 1.0])


def test_place_s_recipe_lets_go_over_the_goal_once_the_object_is_low():
    """Place's recipe opens the fingers by themselves over the shelf (``auto_release``):
    a controller that never commands "open" places the cube with it, never without."""
    from safegrasp.config import PLACE_ENV

    assert PLACE_ENV.grip.auto_release > 0
    runs = {
        release: run_scripted(
            "safegrasp/PandaPlace-v0",
            "cube",
            episodes=2,
            seed=300,
            start="holding",
            policy=NeverOpens(),
            grip=replace(PLACE_ENV.grip, auto_release=release),
        )
        for release in (0.0, PLACE_ENV.grip.auto_release)
    }
    assert runs[0.0]["success_rate"] == 0.0, runs  # off: the held cube is never placed
    assert runs[PLACE_ENV.grip.auto_release]["success_rate"] == 1.0, runs
