"""The networks' speed against another revision's, in one process, as CPU-time ratios.

Loads ``safegrasp/algos/networks.py`` of git revision ``--against`` (it imports only
torch) beside this checkout's, builds both ``ActorCritic`` on the same seed (the same
weights) for the flat policy and the hierarchical one (the recipe's sizes), checks that
they compute the same values, and times, interleaved ``--repeats`` times on one
thread:
  * a rollout step on one row (``ac.step``) and the values of one row (``ac.values``);
  * one update's pass on 1000 rows of mixed phases: the policy's log-likelihood, both
    critics' values, and their backward pass.
CPU time (``time.process_time``), not wall time: the ratio then holds on a machine that
other jobs share. Printed: each median and the median of the per-repeat ratios.

    python benchmarks/network_speed.py --against REV [--repeats 15]
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

from safegrasp.algos import networks
from safegrasp.config import TrainConfig
from safegrasp.envs.observation import index

ROOT = Path(__file__).resolve().parent.parent


def load_networks(rev: str):
    """``safegrasp/algos/networks.py`` of revision ``rev``, as a module of its own."""
    source = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{rev}:safegrasp/algos/networks.py"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    path = Path(tempfile.mkdtemp()) / "networks_then.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("networks_then", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["networks_then"] = module
    spec.loader.exec_module(module)
    return module


def cpu_us(fn, ac, n: int) -> float:
    """CPU microseconds per call of ``fn(ac)`` over ``n`` calls."""
    t0 = time.process_time()
    for _ in range(n):
        fn(ac)
    return (time.process_time() - t0) / n * 1e6


def update_pass(ac, obs: torch.Tensor, act: torch.Tensor) -> None:
    ac.zero_grad()
    loss = ac.pi.distribution(obs).log_prob(act).sum(-1).mean()
    loss = loss + (ac.v(obs) ** 2).mean() + (ac.vc(obs) ** 2).mean()
    loss.backward()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", required=True, help="a git revision")
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats} must be >= 1")
    then = load_networks(args.against)
    torch.set_num_threads(1)
    cfg, dim = TrainConfig(), len(index("full"))
    column = cfg.experts[1]
    gen = torch.Generator().manual_seed(0)
    obs = torch.randn(1000, dim, generator=gen)
    obs[:, column] = torch.randint(0, 3, (1000,), generator=gen).float()
    act, row = torch.randn(1000, 4, generator=gen), obs[:1].clone()
    print(f"this checkout against {args.against}, {args.repeats} interleaved repeats, CPU time:")
    for experts in (1, cfg.experts[0]):
        nets = {}
        for name, module in (("then", then), ("now", networks)):
            torch.manual_seed(0)
            nets[name] = module.ActorCritic(dim, 4, cfg.ppo.hidden_sizes, -1.0, experts, column)
        same = torch.equal(nets["then"].values(obs)[0], nets["now"].values(obs)[0])
        jobs = {
            "step (1 row)": (lambda ac: ac.step(row), 2000),
            "values (1 row)": (lambda ac: ac.values(row), 2000),
            "update pass (1000 rows)": (lambda ac: update_pass(ac, obs, act), 20),
        }
        for what, (job, n) in jobs.items():
            times: dict[str, list[float]] = {"then": [], "now": []}
            for name in times:  # warm-up
                cpu_us(job, nets[name], n // 4)
            for _ in range(args.repeats):
                for name in times:
                    times[name].append(cpu_us(job, nets[name], n))
            ratios = [b / a for a, b in zip(times["then"], times["now"], strict=True)]
            print(
                f"  {'flat' if experts == 1 else 'hierarchical'} {what}: then "
                f"{statistics.median(times['then']):.0f} us, now {statistics.median(times['now']):.0f}"
                f" us; now / then {statistics.median(ratios):.2f} "
                f"({min(ratios):.2f}-{max(ratios):.2f}){'' if same else '  (values differ)'}"
            )


if __name__ == "__main__":
    main()
