"""The reward terms on hand-made cases."""

import numpy as np
import pytest

from safegrasp.envs.config import RewardConfig
from safegrasp.envs.rewards import ContactMemory, approach_distance, reward_terms

GRASP = np.array([0.5, 0.0, 0.02])


def test_approach_distance_goes_through_the_pregrasp_point():
    above = GRASP + [0, 0, 0.05]
    assert approach_distance(above, GRASP, 0.05, 0.015) == pytest.approx(0.05)
    # Aligned: straight line.
    assert approach_distance(GRASP + [0.01, 0, 0.03], GRASP, 0.05, 0.015) == pytest.approx(
        np.hypot(0.01, 0.03)
    )
    # Low and beside the object: farther than hovering above it.
    beside = GRASP + [0.05, 0, 0.0]
    assert approach_distance(beside, GRASP, 0.05, 0.015) > approach_distance(
        above, GRASP, 0.05, 0.015
    )
    assert approach_distance(beside, GRASP, 0.05, 0.015) == pytest.approx(
        np.hypot(0.05, 0.05) + 0.05
    )


def test_distance_term_is_capped():
    cfg = RewardConfig(distance_weight=10.0, distance_cap=5.0)
    assert reward_terms(cfg, ContactMemory(), 2.0, 0, False, False)["distance"] == -5.0
    assert reward_terms(cfg, ContactMemory(), 0.1, 0, False, False)["distance"] == pytest.approx(
        -1.0
    )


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
        assert reward_terms(cfg, mem, 0.0, touching, validated, False)["contact"] == expected


def test_success_pays_once_per_call_that_reports_it():
    cfg = RewardConfig()
    assert reward_terms(cfg, ContactMemory(), 0.0, 2, True, True)["success"] == 5.0
    assert reward_terms(cfg, ContactMemory(), 0.0, 2, True, False)["success"] == 0.0


def test_a_positive_per_step_term_is_refused():
    with pytest.raises(ValueError, match="slip=1.0"):
        RewardConfig(slip=1.0)
