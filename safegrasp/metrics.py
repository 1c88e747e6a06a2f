"""The paper's metrics (§5.4) with confidence intervals, from per-episode records.

A record is a dict with at least ``success`` (bool), ``steps`` (int),
``sim_seconds`` (float), ``cost`` (float, the episode's total) and
``return`` (float); ``end_phase`` and ``fault_reason`` (str), where they are
recorded, say how a failure ended. Nothing here runs the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Z95 = 1.959963984540054
"""Two-sided 95% quantile of the standard normal."""


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion; (0, 1) when n = 0."""
    if n < 0 or not (0 <= successes <= n):
        raise ValueError(f"need 0 <= successes <= n, got successes={successes}, n={n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At none or all successes the bound is exactly 0 or 1; computed, it can miss by
    # a rounding error and leave the observed rate outside its own interval.
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


def mean_ci(
    values: Sequence[float], z: float = Z95, bounds: tuple[float, float] = (-math.inf, math.inf)
) -> tuple[float, float, float]:
    """Mean and a normal-approximation 95% interval (mean +- z * standard error), the
    interval clipped to ``bounds``, the values the quantity can take (a rate's [0, 1]).

    With one value the interval is the value itself; with none, all NaN.
    """
    x = np.asarray([v for v in values if v is not None and not math.isnan(v)], dtype=float)
    if x.size == 0:
        return float("nan"), float("nan"), float("nan")
    m = float(x.mean())
    if x.size == 1:
        return m, m, m
    half = z * float(x.std(ddof=1)) / math.sqrt(x.size)
    return m, max(m - half, bounds[0]), min(m + half, bounds[1])


def summarize(records: Sequence[dict]) -> dict:
    """Success rate (Wilson 95% CI), completion time of the successes, violations, cost, regret.

    A statistic with nothing to average (no successful episode for the
    completion time) is None.
    """
    n = len(records)
    wins = [r for r in records if r["success"]]
    lo, hi = wilson_interval(len(wins), n)
    steps = [r["steps"] for r in wins]
    seconds = [r["sim_seconds"] for r in wins]
    costs = [float(r["cost"]) for r in records]
    total_steps = sum(int(r["steps"]) for r in records)

    def stat(f, xs):  # None, not NaN, where there is nothing to average: JSON-safe
        return float(f(xs)) if xs else None

    return {
        "episodes": n,
        "successes": len(wins),
        "success_rate": len(wins) / n if n else None,
        "success_ci95": [lo, hi],
        "mean_steps": stat(np.mean, steps),
        "median_steps": stat(np.median, steps),
        "mean_seconds": stat(np.mean, seconds),
        "median_seconds": stat(np.median, seconds),
        "episodes_with_violation": sum(1 for c in costs if c > 0),
        "total_cost": float(sum(costs)),
        "mean_episode_cost": stat(np.mean, costs),
        "average_regret": float(sum(costs)) / total_steps if total_steps else None,
        "mean_return": stat(np.mean, [float(r["return"]) for r in records]),
        "retries_per_episode": stat(np.mean, [r.get("retries", 0) for r in records]),
        "sim_faults": sum(1 for r in records if r.get("sim_fault")),
        "failures": failures(records),
    }


def failures(records: Sequence[dict]) -> dict[str, int]:
    """The failed episodes counted by how they ended, most frequent first: the fault's
    reason (``fault_reason``) for a fault, else ``"time out in PHASE"`` with the phase
    that ran out of time (``end_phase``: approach, grasp, ...); ``"unrecorded"`` for
    records written before these fields were."""
    counts: dict[str, int] = {}
    for r in records:
        if not r["success"]:
            phase = r.get("end_phase")
            how = r.get("fault_reason") or (f"time out in {phase}" if phase else "unrecorded")
            counts[how] = counts.get(how, 0) + 1
    return dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def failure_text(counts: dict[str, int]) -> str:
    """:func:`failures` as one line, most frequent first (a JSON file keeps them sorted by
    name): ``"3 time out in approach, 1 object off the table"``."""
    ranked = sorted(counts.items(), key=lambda item: -item[1])
    return ", ".join(f"{n} {how}" for how, n in ranked) or "none"


def fmt(value: float | None, spec: str = ".2f") -> str:
    """``value`` formatted with ``spec``, or "-" for a missing (None or NaN) value."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return format(value, spec)
