"""The reward terms on hand-made cases."""

import numpy as np
import pytest

from safegrasp.envs.rewards import (
    DISTANCE_CAP,
    PHASE_TERMS,
    ContactMemory,
    RewardConfig,
    StepSignals,
    approach_distance,
    phase_reward_terms,
    precision_term,
    reward_terms,
)

GRASP = np.array([0.5, 0.0, 0.02])


def test_approach_distance_is_a_funnel_from_above():
    def d(offset):
        return approach_distance(GRASP + np.array(offset), GRASP, 0.05, 2.0)

    assert d([0, 0, 0.05]) == pytest.approx(0.05)  # straight above: the height
    assert d([0.03, 0, 0.05]) == pytest.approx(0.08)  # at pre-grasp height: no extra
    assert d([0.03, 0, 0.0]) == pytest.approx(0.03 + 2.0 * 0.03)  # low beside: extra
    assert d([0.05, 0, 0.0]) > d([0.0, 0, 0.05])  # beside is farther than above
    # Continuous (no jump anywhere on a line through the funnel's edge) ...
    xs = np.linspace(0.0, 0.06, 601)
    values = np.array([d([x, 0, 0.01]) for x in xs])
    assert np.max(np.abs(np.diff(values))) < 0.001
    # ... and coming down pays inside pregrasp_height / low_approach = 2.5 cm, not outside.
    assert d([0.02, 0, 0.02]) < d([0.02, 0, 0.03])
    assert d([0.04, 0, 0.02]) > d([0.04, 0, 0.03])


def terms_of(cfg, mem=None, **signals):
    return reward_terms(cfg, mem if mem is not None else ContactMemory(), StepSignals(**signals))


def test_distance_terms_are_capped():
    cfg = RewardConfig(distance_weight=10.0)
    assert terms_of(cfg, approach=2.0)["approach"] == -DISTANCE_CAP == -5.0
    assert terms_of(cfg, approach=0.1)["approach"] == pytest.approx(-1.0)
    assert terms_of(cfg, task=0.05)["task"] == pytest.approx(-0.5)


def test_contact_terms_follow_the_paper():
    cfg, mem = RewardConfig(), ContactMemory()
    seq = [  # (fingers touching, validated) -> expected contact term
        (2, False, 2.0),  # first two-finger contact
        (2, True, 3.0),  # first validated grip
        (2, True, 0.0),  # holding pays nothing more
        (0, False, -1.0),  # established grip lost
        (2, True, 0.0),  # regrasp: the one-off bonuses are not paid again
        (1, False, -1.0),
        (1, False, 0.0),
        (1, False, -2.0),  # third step of one-finger contact: persistent slip
        (1, False, -2.0),
    ]
    for touching, validated, expected in seq:
        terms = terms_of(cfg, mem, fingers_touching=touching, validated=validated)
        assert terms["contact"] == expected
    # an open hand brushing the object with one finger is not a slip
    mem = ContactMemory()
    for _ in range(5):
        assert terms_of(cfg, mem, fingers_touching=1, closing=False)["contact"] == 0.0


def test_success_pays_once_per_call_that_reports_it():
    cfg = RewardConfig()
    done = terms_of(cfg, fingers_touching=2, validated=True, success=True)
    assert done["success"] == 5.0
    assert terms_of(cfg, fingers_touching=2, validated=True)["success"] == 0.0


def test_a_positive_per_step_term_is_refused():
    with pytest.raises(ValueError, match="slip=1.0"):
        RewardConfig(slip=1.0)
    with pytest.raises(ValueError, match="push=1.0"):
        RewardConfig(push=1.0)


def test_each_phase_is_paid_its_own_terms():
    cfg = RewardConfig()
    approach = phase_reward_terms(
        "approach", cfg, ContactMemory(), StepSignals(0.2, 0.08, fingers_touching=2)
    )
    near = -0.5 * np.tanh(0.2 / 0.02)  # touching on the way earns nothing
    assert approach == {"approach": pytest.approx(-0.2), "precision": near, "push": 0.0}
    mem = ContactMemory()
    grasp = phase_reward_terms("grasp", cfg, mem, StepSignals(0.01, 0.08, 2, True, pushed=0.05))
    assert grasp["push"] == pytest.approx(-0.025) and grasp["contact"] == 2.0 + 3.0
    # at the grasp point with the fingers open: free, unless phase_task makes waiting cost
    at_grasp = StepSignals(0.0, 0.08, 0, False)
    assert sum(phase_reward_terms("grasp", cfg, ContactMemory(), at_grasp).values()) == 0.0
    waiting = phase_reward_terms("grasp", RewardConfig(phase_task=True), ContactMemory(), at_grasp)
    assert sum(waiting.values()) == pytest.approx(-0.08) and "task" in waiting
    lift = phase_reward_terms("lift", cfg, mem, StepSignals(0.0, 0.03, 2, True, True, 0.05))
    assert lift == {"task": pytest.approx(-0.03), "contact": 0.0, "success": 5.0}
    for phase, names in PHASE_TERMS.items():
        assert set(phase_reward_terms(phase, cfg, ContactMemory(), StepSignals())) == set(names)
    with pytest.raises(ValueError, match="'hover'"):
        phase_reward_terms("hover", cfg, ContactMemory(), StepSignals())


def test_pushing_the_object_costs_until_the_first_validated_grip():
    cfg, mem = RewardConfig(push=-2.0), ContactMemory()
    assert terms_of(cfg, mem, pushed=0.1)["push"] == pytest.approx(-0.2)
    assert terms_of(cfg, mem, pushed=100.0)["push"] == -5.0  # capped
    terms_of(cfg, mem, fingers_touching=2, validated=True, pushed=0.1)  # the grip is validated
    assert terms_of(cfg, mem, fingers_touching=2, validated=True, pushed=0.3)["push"] == 0.0


def test_the_precision_term_is_steep_near_the_grasp_and_flat_far_away():
    cfg = RewardConfig(precision=0.5, precision_scale=0.02)
    assert precision_term(cfg, 0.0) == 0.0
    near = precision_term(cfg, 0.0) - precision_term(cfg, 0.01)
    far = precision_term(cfg, 0.30) - precision_term(cfg, 0.31)
    assert near > 0.2 and 0 <= far < 1e-6
    assert near > 10 * cfg.distance_weight * 0.01  # ten times the linear term's pull


def test_the_task_precision_adds_a_near_goal_pull_to_the_task_term():
    def task(cfg, d):
        return reward_terms(cfg, ContactMemory(), StepSignals(task=d))["task"]

    plain, pulled = RewardConfig(), RewardConfig(task_precision=1.0, task_precision_scale=0.05)
    assert task(plain, 0.2) == pytest.approx(-0.2)  # the default: the linear distance only
    assert task(pulled, 0.2) == pytest.approx(-0.2 - np.tanh(4.0))
    assert task(pulled, 0.0) == 0.0
    assert task(pulled, 0.0) - task(pulled, 0.01) > 10 * (task(plain, 0.0) - task(plain, 0.01))
    with pytest.raises(ValueError, match="task_precision=-1"):
        RewardConfig(task_precision=-1.0)
