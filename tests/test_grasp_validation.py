"""Process 5: grip validation rejects one-finger touches and slipping grips."""

import numpy as np

from safegrasp.grasp import GripValidator, ValidationConfig


def feed(v, forces, rels):
    return [v.update(np.array(f), np.array(r)) for f, r in zip(forces, rels, strict=True)]


def test_a_steady_two_finger_grip_validates_after_the_window():
    v = GripValidator(ValidationConfig(min_force=1.0, slip_tolerance=0.004, steps=3))
    out = feed(v, [(5, 5)] * 5, [(0, 0, 0.01)] * 5)
    assert out == [False, False, True, True, True]


def test_one_finger_touch_never_validates():
    v = GripValidator(ValidationConfig(steps=3))
    assert not any(feed(v, [(5, 0)] * 10, [(0, 0, 0)] * 10))


def test_weak_contact_never_validates():
    v = GripValidator(ValidationConfig(min_force=1.0, steps=2))
    assert not any(feed(v, [(0.5, 0.8)] * 10, [(0, 0, 0)] * 10))


def test_slipping_grip_is_rejected_and_flagged():
    v = GripValidator(ValidationConfig(slip_tolerance=0.004, steps=3))
    rels = [(0, 0, -0.01 * k) for k in range(10)]  # object sliding 1 cm a step
    assert not any(feed(v, [(5, 5)] * 10, rels))
    assert v.slipping


def test_losing_contact_resets_validation():
    v = GripValidator(ValidationConfig(steps=2))
    feed(v, [(5, 5)] * 3, [(0, 0, 0)] * 3)
    assert v.valid
    v.update(np.array([0.0, 5.0]), np.zeros(3))
    assert not v.valid


def test_a_jolt_ends_a_validated_grip_unless_the_grip_is_held():
    """One step's 6 mm shift of the object in the hand (a quick move down): by default
    the grip is lost and must validate again; with ``hold_drift`` it holds, until the
    object has drifted more than ``hold_drift`` in all, or a finger lets go."""
    rels = [(0, 0, 0)] * 3 + [(0, 0, 0.006)] * 3
    default = feed(GripValidator(ValidationConfig(steps=3)), [(5, 5)] * 6, rels)
    assert default == [False, False, True, False, False, False]
    v = GripValidator(ValidationConfig(steps=3, hold_drift=0.02))
    assert feed(v, [(5, 5)] * 4, rels[:4]) == [False, False, True, True]
    assert v.slipping  # the jolt is still seen (adaptive gripping squeezes harder)
    assert feed(v, [(5, 5)] * 2, rels[4:]) == [True, True]
    drift = [(0, 0, 0.006 * k) for k in range(4)]  # 6, 12, 18 mm: within 2 cm
    assert all(feed(v, [(5, 5)] * 4, drift))
    assert not v.update(np.array([5.0, 5.0]), np.array([0.0, 0.0, 0.025]))  # 2.5 cm: lost
    assert feed(v, [(5, 5)] * 3, [(0, 0, 0.025)] * 3) == [False, False, True]  # re-validates
    assert not v.update(np.array([5.0, 0.0]), np.array([0.0, 0.0, 0.025]))  # one finger


def test_in_the_simulator_a_lifted_cube_validates(tmp_path):
    import gymnasium as gym

    from safegrasp.envs.scripted import ScriptedGrasp

    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full")
    obs, _ = env.reset(seed=0)
    policy = ScriptedGrasp("full")
    flags = []
    for _ in range(120):
        obs, _, term, trunc, info = env.step(policy(obs))
        flags.append(info["grasped"])
        if term:
            break
    assert term and info["is_success"] and flags[-1]
    # Validation comes a few steps after first contact, not at once.
    assert flags.index(True) >= 3


def test_a_run_sets_the_held_grip_and_a_negative_drift_is_refused():
    import pytest

    from safegrasp.config import TrainConfig

    held = TrainConfig.from_dict({"env": {"validation": {"hold_drift": 0.02}}})
    assert held.env.validation.hold_drift == 0.02
    with pytest.raises(ValueError, match=r"hold_drift=-0.01 must be >= 0"):
        TrainConfig.from_dict({"env": {"validation": {"hold_drift": -0.01}}})
