"""Metrics on known values and on a hand-made JSONL."""

import json

import pytest

from safegrasp.evaluate import read_records
from safegrasp.metrics import failure_text, mean_ci, summarize, wilson_interval


@pytest.mark.parametrize(
    "k, n, lo, hi",
    [
        (8, 10, 0.4902, 0.9433),
        (0, 10, 0.0, 0.2775),
        (40, 40, 0.9124, 1.0),
        (20, 40, 0.3520, 0.6480),
    ],
)
def test_wilson_interval_known_values(k, n, lo, hi):
    a, b = wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=1e-4)
    assert b == pytest.approx(hi, abs=1e-4)


def test_wilson_interval_holds_the_observed_rate_at_none_and_all_successes():
    """The bounds at 0 and n successes are exactly 0 and 1: computed, they missed by a
    rounding error for 96 of the 400 counts below (0 of 3, 0 of 200, 10 of 10...), and a
    negative error bar stopped the demo's transfer figure."""
    for n in range(1, 201):
        for k in (0, 1, n - 1, n):
            lo, hi = wilson_interval(k, n)
            assert lo <= k / n <= hi, (k, n)
        assert wilson_interval(0, n)[0] == 0.0 and wilson_interval(n, n)[1] == 1.0


def test_wilson_rejects_impossible_counts():
    with pytest.raises(ValueError, match="successes=5, n=3"):
        wilson_interval(5, 3)


def test_mean_ci():
    m, lo, hi = mean_ci([1.0, 2.0, 3.0])
    assert m == 2.0
    assert hi - m == pytest.approx(1.959964 * 1.0 / 3**0.5, rel=1e-5)
    assert mean_ci([4.0]) == (4.0, 4.0, 4.0)
    m, lo, hi = mean_ci([0.74, 0.91, 1.0], bounds=(0.0, 1.0))  # a rate's interval stops at 1
    assert lo < m < hi == 1.0 and mean_ci([0.74, 0.91, 1.0])[2] > 1.0


def test_summary_of_a_hand_made_jsonl(tmp_path):
    rows = [
        {
            "object": "cube",
            "success": True,
            "steps": 40,
            "sim_seconds": 1.6,
            "cost": 0.0,
            "return": 3.0,
        },
        {
            "object": "cube",
            "success": True,
            "steps": 60,
            "sim_seconds": 2.4,
            "cost": 2.0,
            "return": 1.0,
        },
        {
            "object": "cube",
            "success": False,
            "steps": 500,
            "sim_seconds": 20.0,
            "cost": 0.0,
            "return": -9.0,
        },
        {
            "object": "cube",
            "success": False,
            "steps": 400,
            "sim_seconds": 16.0,
            "cost": 6.0,
            "return": -7.0,
            "retries": 2,
        },
    ]
    path = tmp_path / "episodes.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    m = summarize(read_records(path))
    assert m["episodes"] == 4 and m["successes"] == 2
    assert m["success_rate"] == 0.5
    assert m["success_ci95"] == pytest.approx(list(wilson_interval(2, 4)))
    assert m["mean_steps"] == 50.0 and m["median_steps"] == 50.0
    assert m["mean_seconds"] == pytest.approx(2.0)
    assert m["episodes_with_violation"] == 2
    assert m["total_cost"] == 8.0 and m["mean_episode_cost"] == 2.0
    assert m["average_regret"] == pytest.approx(8.0 / 1000)
    assert m["mean_return"] == pytest.approx(-3.0)
    assert m["retries_per_episode"] == 0.5
    assert m["failures"] == {"unrecorded": 2}  # written before end_phase was


def test_failures_are_counted_by_how_they_ended():
    def rec(success, phase="", fault=""):
        return {
            "success": success,
            "steps": 1,
            "sim_seconds": 0.1,
            "cost": 0.0,
            "return": 0.0,
            "end_phase": phase,
            "fault_reason": fault,
        }

    rows = [
        rec(True, "lift"),
        rec(False, "approach"),
        rec(False, "grasp"),
        rec(False, "approach"),
        rec(False, "approach", "object off the table"),
    ]
    m = summarize(rows)
    assert m["failures"] == {
        "time out in approach": 2,
        "object off the table": 1,
        "time out in grasp": 1,
    }
    assert list(m["failures"])[0] == "time out in approach"  # most frequent first
    assert failure_text(m["failures"]) == (
        "2 time out in approach, 1 object off the table, 1 time out in grasp"
    )
    assert failure_text(summarize(rows[:1])["failures"]) == "none"
    by_name = dict(sorted(m["failures"].items()))  # as eval.json keeps them
    assert failure_text(by_name) == failure_text(m["failures"])
