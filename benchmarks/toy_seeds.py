"""The runner's toy learning test over many seeds: how far from its bounds it passes.

Trains ``tests/test_learning.py``'s toy configuration (``toy_config``: 400 steps an
epoch, 2 envs in this process) once per seed and prints each run's mean episode cost
after the warm-up, then the spread over seeds, against the test's bounds (0.6-1.2x
the limit for cPPO, above 2.5x for PPO)::

    python benchmarks/toy_seeds.py --algo cppo --seeds 40 --epochs 60
    python benchmarks/toy_seeds.py --algo cppo --seeds 12 --epochs 60 --indicator-cost

``--indicator-cost`` trains on the toy's first cost (1 whenever a > 0), whose
multiplier cycles (docs/results.md). Runs go to ``--out`` (a temporary
directory by default).
"""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import test_learning  # noqa: E402
import toy_env  # noqa: E402

from safegrasp.logger import read_csv  # noqa: E402
from safegrasp.train import train  # noqa: E402


def use_indicator_cost() -> None:
    """Give the toy its first cost: 1 whenever the action (its reward) is positive."""
    smooth = toy_env.ToyCostEnv.step

    def step(self, action):
        obs, reward, terminated, truncated, info = smooth(self, action)
        return obs, reward, terminated, truncated, {**info, "cost": float(reward > 0.0)}

    toy_env.ToyCostEnv.step = step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algo", default="cppo", choices=["ppo", "cppo", "pid"])
    parser.add_argument("--seeds", type=int, default=12, help="seeds 0..N-1")
    parser.add_argument("--epochs", type=int, default=60)
    parser.add_argument("--warmup", type=int, default=10, help="epochs left out of the mean")
    parser.add_argument("--indicator-cost", action="store_true")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    if args.indicator_cost:
        use_indicator_cost()
    out = Path(args.out or tempfile.mkdtemp(prefix="toy-seeds-"))
    limit = test_learning.COST_LIMIT
    means = []
    for seed in range(args.seeds):
        run = out / f"s{seed}"
        train(
            test_learning.toy_config(args.algo, run, args.epochs, seed),
            progress=False,
        )
        means.append(test_learning.mean_cost(run, args.warmup))
        costs = [row["AverageEpCost"] for row in read_csv(run / "progress.csv")]
        swing = float(np.std(costs[args.warmup :]))
        print(f"seed {seed}: mean cost {means[-1]:.2f}, sd within the run {swing:.2f}", flush=True)
    m = np.array(means)
    print(
        f"{args.algo}, {args.seeds} seeds, epochs {args.warmup}-{args.epochs - 1}: mean cost "
        f"{m.min():.2f}-{m.max():.2f} (mean {m.mean():.2f}, sd {m.std():.2f}); limit {limit}; "
        f"within 0.6-1.2x: {int(((m >= 0.6 * limit) & (m <= 1.2 * limit)).sum())}, "
        f"above 2.5x: {int((m > 2.5 * limit).sum())}"
    )


if __name__ == "__main__":
    main()
