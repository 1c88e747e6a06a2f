"""Process 4: the adaptive grip force stays in its bounds and follows need and slip."""

import numpy as np
import pytest

from safegrasp.grasp import AdaptiveGripper, GripConfig


def test_closing_on_empty_space_uses_the_full_bound():
    g = AdaptiveGripper(GripConfig(min_force=5, max_force=40))
    assert g.force(np.zeros(2), mass=0.1, friction=0.5, slipping=False) == 40
    assert g.force(np.array([3.0, 0.0]), mass=0.1, friction=0.5, slipping=False) == 40


@pytest.mark.parametrize(
    "mass, friction", [(0.06, 0.6), (0.12, 0.5), (0.2, 0.6), (2.0, 0.3), (1e-4, 1.0)]
)
def test_holding_force_is_bounded_and_grows_with_need(mass, friction):
    cfg = GripConfig(min_force=5, max_force=40, safety=4)
    f = AdaptiveGripper(cfg).force(np.array([10.0, 10.0]), mass, friction, slipping=False)
    assert cfg.min_force <= f <= cfg.max_force
    need = 4 * mass * 9.81 / (2 * friction)
    assert f == pytest.approx(np.clip(need, 5, 40))


def test_slip_raises_the_force_up_to_the_bound():
    g = AdaptiveGripper(GripConfig(min_force=5, max_force=40, slip_step=5))
    touching = np.array([8.0, 8.0])
    base = g.force(touching, 0.12, 0.5, slipping=False)
    raised = [g.force(touching, 0.12, 0.5, slipping=True) for _ in range(20)]
    assert raised[0] == pytest.approx(g.config.safety * 0.12 * 9.81 / (2 * 0.5) + 5)
    assert raised[0] > base
    assert all(b >= a for a, b in zip(raised, raised[1:], strict=False))
    assert max(raised) == 40
    g.reset()
    assert g.force(touching, 0.12, 0.5, slipping=False) == pytest.approx(base)


def test_bad_bounds_are_refused():
    with pytest.raises(ValueError, match="min_force=50"):
        GripConfig(min_force=50, max_force=40)


def test_close_command_waits_for_proximity_then_latches():
    g = AdaptiveGripper(GripConfig(proximity_xy=0.02, proximity_z=0.025, release_steps=1))
    far = np.array([0.1, 0.0, 0.0])
    near = np.array([0.01, 0.01, -0.01])
    assert not g.should_close(True, far)  # too far: stay open
    assert g.should_close(True, near)
    assert g.should_close(True, far)  # closing continues once begun (object lifted away)
    assert not g.should_close(False, near)  # open command opens
    assert not g.should_close(True, np.array([0.0, 0.0, 0.05]))  # above the object


def test_fingers_close_no_higher_than_the_object_allows():
    # 2 cm over the grasp point is within proximity_z, but over a thin object the
    # closing fingertips would pass above it: max_above (targeting's close_above) binds.
    high = np.array([0.0, 0.0, -0.02])
    assert AdaptiveGripper(GripConfig(proximity_z=0.025)).should_close(True, high)
    assert not AdaptiveGripper(GripConfig()).should_close(True, high, max_above=0.009)
    assert AdaptiveGripper(GripConfig()).should_close(True, high * 0.4, max_above=0.009)
    below = np.array([0.0, 0.0, 0.02])  # below the grasp point: proximity_z alone
    assert AdaptiveGripper(GripConfig()).should_close(True, below, max_above=0.009)


def test_release_debounce_needs_consecutive_open_commands():
    g = AdaptiveGripper(GripConfig(release_steps=3))
    near = np.zeros(3)
    assert g.should_close(True, near)
    assert g.should_close(False, near) and g.should_close(False, near)  # 2 opens: still closed
    assert g.should_close(True, near)  # a close in between restarts the count
    assert g.should_close(False, near) and g.should_close(False, near)
    assert not g.should_close(False, near)  # the third consecutive open releases
    with pytest.raises(ValueError, match="release_steps=0"):
        GripConfig(release_steps=0)


def test_auto_close_closes_in_the_grasp_phase_once_in_proximity_whatever_the_command():
    near, far = np.array([0.005, 0.0, 0.0]), np.array([0.05, 0.0, 0.0])
    auto = AdaptiveGripper(GripConfig(auto_close=True))
    assert not auto.should_close(False, far, grasping=True)  # not yet between the fingers
    assert not auto.should_close(False, near, grasping=False)  # another phase: the command
    assert auto.should_close(False, near, grasping=True)
    plain = AdaptiveGripper(GripConfig())
    assert not plain.should_close(False, near, grasping=True)  # off: the command decides


def test_auto_release_opens_in_the_release_phase_once_low_over_the_goal():
    near = np.zeros(3)
    auto = AdaptiveGripper(GripConfig(auto_release=0.03, release_steps=1))
    assert auto.should_close(True, near)
    assert auto.should_close(True, near, above_goal=0.05)  # still high: the command
    assert not auto.should_close(True, near, above_goal=0.02)
    assert auto.should_close(True, near, above_goal=None)  # not the release phase
    plain = AdaptiveGripper(GripConfig(release_steps=1))
    assert plain.should_close(True, near) and plain.should_close(True, near, above_goal=0.0)
    with pytest.raises(ValueError, match="auto_release=-0.01"):
        GripConfig(auto_release=-0.01)
