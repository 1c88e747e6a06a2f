"""Learning benchmark: PPO and cPPO on PandaLift-v0 (cube) at the paper's budget, and SB3's PPO.

Trains (or reuses) ``--out/<algo>-s<seed>`` for seeds F..F+N-1 (``--first-seed F``,
0 by default; judge a setting on seeds it was not tuned on) with Lift's recipe, or
``--config FILE`` (200 epochs x 1000 steps; the same runs as ``safegrasp compare``),
then, if stable-baselines3 is installed (bench-only: ``pip install
stable-baselines3``), SB3's PPO on the same env, budget and worker count.
Prints per algorithm: final training success rate, AverageEpCost (last 10
epochs, and over the whole run: with a limit that never binds, cPPO's multiplier
decays to 0 halfway and the last epochs are PPO's, so the whole run is where the
two differ), CostRate, wall time and steps/s, the
evaluated success of the final mean policy from the paper's start (``--episodes``
seeded episodes on the cube, as ``safegrasp eval``: the training success is not it
when a start curriculum is on),
and the steps/s ratio ours / SB3
(overall: rollouts and updates; ``--sb3-steps`` gives SB3 a shorter budget
when only its speed is wanted).

    python benchmarks/learning.py [--seeds 3] [--first-seed 0] [--steps 200000] [--out runs/compare]
        [--config FILE]   (a TrainConfig file, as for ``safegrasp train --config``)
        [--policy flat|hierarchical] [--vector async|sync|workers]   (instead of the config's)
        [--episodes 40] [--algos ppo cppo pid]
        [--retry-stall 15]   (also evaluate each run with the coordinator's retry of a
                              stalled approach, ``safegrasp eval --retry-stall``)
        [--sb3-learn N]   (also SB3's PPO trained at --steps on N seeds, from --first-seed,
                           as a row of the table: its flat MlpPolicy on the raw observation,
                           whatever the config's policy and normaliser)
    python benchmarks/learning.py --speed-only --sb3-steps 10000 --repeats 3
        (the speed alone: SB3's PPO, ours with each ``vector`` (async and workers, the
        default) and the envs without a learner, interleaved,
        medians; each learner timed
        from its first update's rollout, its envs made: SB3's ``learn()``, our epochs'
        ``Time``)
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace
from functools import partial
from pathlib import Path
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import torch

from safegrasp.checkpoint import write_json
from safegrasp.config import merged_tables, read_table
from safegrasp.envs.make import make_env
from safegrasp.evaluate import deployed, load_policy, run_episodes
from safegrasp.logger import read_csv
from safegrasp.metrics import summarize
from safegrasp.report.compare import ensure_run
from safegrasp.sim import OBJECT_NAMES
from safegrasp.train import TrainConfig, _make_vector, train


def ours(
    base: TrainConfig,
    algo: str,
    seed: int,
    steps: int,
    out: Path,
    episodes: int,
    retry: int,
    objects: list[str],
) -> dict:
    cfg = replace(
        base,
        algo=algo,
        seed=seed,
        epochs=steps // 1000,
        run_dir=str(out / f"{algo}-s{seed}"),
    )
    ensure_run(cfg, objects, episodes, eval_seed=10_000, progress=False)
    rows = read_csv(cfg.path / "progress.csv")
    timing = read_csv(cfg.path / "timing.csv")
    last = rows[-10:]
    # a recipe's every stage: Place's pick too (and the attempts a check turned down)
    stages = [cfg.path / "pick", *sorted((cfg.path / "failed").glob("*"))]
    wall = float(sum(t["Time"] for t in timing))
    wall += sum(
        float(sum(t["Time"] for t in read_csv(d / "timing.csv")))
        for d in stages
        if (d / "timing.csv").is_file()
    )
    evaluated = json.loads((cfg.path / "eval.json").read_text())["objects"]
    cube = evaluated[cfg.env.object]
    extra = {}
    if retry:  # the same episodes with the stall retry; eval.json stays the run's own
        actor, trained = load_policy(cfg.path)
        records = run_episodes(actor, deployed(trained, retry), "cube", episodes, 10_000)
        m = summarize(records)
        extra = {"eval_success_retry": m["success_rate"], "eval_cost_retry": m["mean_episode_cost"]}
    return {
        **extra,
        "objects": {name: evaluated[name]["success_rate"] for name in objects},
        "attempts": len([d for d in stages if d.parent.name == "failed"]) + 1,
        "eval_success": cube["success_rate"],
        "eval_cost": cube["mean_episode_cost"],
        "success": float(np.nanmean([r["SuccessRate"] for r in last])),
        "ep_cost": float(np.nanmean([r["AverageEpCost"] for r in last])),
        "ep_cost_all": float(np.nanmean([r["AverageEpCost"] for r in rows])),
        "cost_rate": rows[-1]["CostRate"],
        "wall": wall,
        "sps": float(np.median([t["StepsPerSec"] for t in timing])),
        "sps_all": steps / wall,
    }


class EpisodeLog(gym.Wrapper):
    """A training env that keeps each finished episode's return, cost, success and the
    env's step count at its end (SB3's row of the table)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.steps, self.cost, self.log = 0, 0.0, []
        self._ret = self._cost = 0.0

    def reset(self, **kwargs):
        self._ret = self._cost = 0.0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        cost = float(info.get("cost", 0.0))
        self.steps, self.cost = self.steps + 1, self.cost + cost
        self._ret, self._cost = self._ret + float(reward), self._cost + cost
        if terminated or truncated:
            success = float(info.get("is_success", False))
            self.log.append((self._ret, self._cost, success, self.steps))
        return obs, reward, terminated, truncated, info

    def record(self) -> dict:
        return {"steps": self.steps, "cost": self.cost, "episodes": self.log}


class SB3Actor:
    """SB3's trained policy as :func:`run_episodes` takes an actor: its Gaussian's mean,
    clipped into the action box as SB3's ``predict`` clips it."""

    def __init__(self, model) -> None:
        self.policy = model.policy

    def distribution(self, obs: torch.Tensor):
        dist = self.policy.get_distribution(obs).distribution
        return SimpleNamespace(mean=dist.mean.clamp(-1.0, 1.0), stddev=dist.stddev)


def sb3_row(base: TrainConfig, seed: int, steps: int, out: Path, episodes: int) -> dict:
    """SB3's PPO trained on ``steps`` (seed ``seed``) and judged as :func:`ours` judges our
    runs: the training episodes of the last 10 epochs' steps, the whole run, and the mean
    policy on the cube's ``episodes`` seeded layouts (10000 on). Kept in
    ``out/sb3-s<seed>.json`` and read from there next time."""
    path = out / f"sb3-s{seed}.json"
    if path.is_file():
        return json.loads(path.read_text())
    run = sb3(base, seed, steps, keep=True)
    if run is None:
        raise SystemExit("--sb3-learn needs stable-baselines3: pip install stable-baselines3")
    logs = run["logs"]
    tail = 10 * base.steps_per_epoch // len(logs)  # each env's share of the last 10 epochs
    last = [e for log in logs for e in log["episodes"] if e[3] > log["steps"] - tail]
    every = [e for log in logs for e in log["episodes"]]
    records = run_episodes(SB3Actor(run["model"]), base, "cube", episodes, 10_000)
    m = summarize(records)
    row = {
        "success": float(np.mean([e[2] for e in last])) if last else float("nan"),
        "ep_cost": float(np.mean([e[1] for e in last])) if last else float("nan"),
        "ep_cost_all": float(np.mean([e[1] for e in every])) if every else float("nan"),
        "cost_rate": sum(log["cost"] for log in logs) / sum(log["steps"] for log in logs),
        "wall": run["wall"],
        "sps": float("nan"),  # SB3 times no rollout apart from its update
        "sps_all": run["sps"],
        "eval_success": m["success_rate"],
        "eval_cost": m["mean_episode_cost"],
    }
    write_json(path, row)
    return row


def sb3(base: TrainConfig, seed: int, steps: int, keep: bool = False) -> dict | None:
    """SB3's PPO on ``steps`` steps: its wall time and steps/s; ``keep``: also the model
    and each env's :class:`EpisodeLog` record."""
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import SubprocVecEnv
    except ImportError:
        return None
    # SB3 with the torch threads its 2 env workers leave, as our async runner: its
    # fastest here (with torch's default of one per core it ran at 0.7x of this)
    torch.set_num_threads(max(1, (os.cpu_count() or 1) - 2))
    # The same training envs as ours (options, episode cap, start curricula).
    venv = make_vec_env(
        partial(make_env, base, training=True),
        n_envs=2,
        seed=seed,
        vec_env_cls=SubprocVecEnv,
        wrapper_class=EpisodeLog if keep else None,
    )
    # The paper's network, rollout size and learning rate; SB3's own minibatch update.
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=500,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.97,
        ent_coef=0.01,
        # the config's initial log std (one for every dimension; SB3's default is 0)
        policy_kwargs={"net_arch": [64, 64], "log_std_init": base.ppo.log_std_init},
        seed=seed,
        verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    kept = {"model": model, "logs": venv.env_method("record")} if keep else {}
    venv.close()
    return {"wall": wall, "sps": steps / wall, **kept}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=0, help="seed of the first run")
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--out", default="runs/compare")
    parser.add_argument(
        "--algos",
        nargs="+",
        choices=("ppo", "cppo", "pid", "cpo"),
        default=["ppo", "cppo"],
        help="our learners to train (or reuse) and tabulate",
    )
    parser.add_argument("--no-sb3", action="store_true")
    parser.add_argument(
        "--speed-only",
        action="store_true",
        help="only the speed against SB3 (no training runs, no table)",
    )
    parser.add_argument("--repeats", type=int, default=3, help="speed measurement repeats")
    parser.add_argument("--episodes", type=int, default=40, help="evaluation episodes per run")
    parser.add_argument("--config", default="", help="base TrainConfig file (default: the recipe)")
    parser.add_argument(
        "--task", default="", help="the task's recipe (default: Lift's, or the config's)"
    )
    parser.add_argument(
        "--objects",
        nargs="+",
        default=["cube"],
        help="evaluation objects of every run ('all': the five); success per seed for each",
    )
    parser.add_argument(
        "--policy",
        choices=("flat", "hierarchical"),
        default="",
        help="the policy of every run (default: the config's)",
    )
    parser.add_argument(
        "--vector",
        choices=("async", "sync", "workers"),
        default="",
        help="how the training runs' rollouts run (default: the config's)",
    )
    parser.add_argument(
        "--retry-stall",
        type=int,
        default=0,
        help="also evaluate with the coordinator's stall retry after this many steps",
    )
    parser.add_argument(
        "--sb3-learn",
        type=int,
        default=0,
        help="also train SB3's PPO at --steps on this many seeds (from --first-seed) and "
        "tabulate it as ours",
    )
    parser.add_argument(
        "--sb3-steps",
        type=int,
        default=0,
        help="SB3's budget for the speed ratio (default: --steps)",
    )
    args = parser.parse_args()
    out = Path(args.out)
    keys = read_table(Path(args.config)) if args.config else {}
    if args.task:
        keys = merged_tables(keys, {"env": {"task": args.task}})
    base = TrainConfig.from_dict(keys)
    runtime = replace(base.runtime, vector=args.vector or base.runtime.vector)
    base = replace(base, policy=args.policy or base.policy, runtime=runtime)
    objects = list(OBJECT_NAMES) if "all" in args.objects else args.objects
    table = {}
    for algo in [] if args.speed_only else args.algos:
        table[algo] = [
            ours(base, algo, s, args.steps, out, args.episodes, args.retry_stall, objects)
            for s in range(args.first_seed, args.first_seed + args.seeds)
        ]
    if args.sb3_learn and not args.speed_only:
        table["sb3 ppo"] = [
            sb3_row(base, s, args.steps, out, args.episodes)
            for s in range(args.first_seed, args.first_seed + args.sb3_learn)
        ]
    if table:
        print(
            f"{base.env_id}, {base.env.object}, {base.policy} policy, {args.steps} steps, "
            f"seeds {args.first_seed}..{args.first_seed + args.seeds - 1}, 2 envs\n"
        )
        print(
            "| algorithm | final success (last 10 epochs) | AverageEpCost (last 10) | "
            "AverageEpCost (all epochs) | CostRate | wall time (s) | steps/s (rollout) | "
            "steps/s (all) | eval success | eval mean cost |"
        )
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for algo, rs in table.items():

            def ms(key, spec, rs=rs):
                v = np.array([r.get(key, np.nan) for r in rs])  # sps_all: not in older rows
                return "-" if np.isnan(v).all() else f"{v.mean():{spec}} +- {v.std():{spec}}"

            print(
                f"| {algo} | {ms('success', '.2f')} | {ms('ep_cost', '.1f')} | "
                f"{ms('ep_cost_all', '.1f')} | {ms('cost_rate', '.4f')} | "
                f"{ms('wall', '.0f')} | {ms('sps', '.0f')} | {ms('sps_all', '.0f')} | "
                f"{ms('eval_success', '.2f')} | "
                f"{ms('eval_cost', '.1f')} |"
            )
            print(f"|   per seed | eval success {pct(rs, 'eval_success')} |")
            if "objects" in rs[0] and len(objects) > 1:
                for name in objects:
                    each = ", ".join(f"{r['objects'][name]:.0%}" for r in rs)
                    pooled = np.mean([r["objects"][name] for r in rs])
                    print(f"|   {name} | per seed {each}; mean {pooled:.1%} |")
            if any(r.get("attempts", 1) > 1 for r in rs):
                print(f"|   attempts | {', '.join(str(r.get('attempts', 1)) for r in rs)} |")
            if args.retry_stall and algo in args.algos:
                print(
                    f"|   with --retry-stall {args.retry_stall} | eval success "
                    f"{pct(rs, 'eval_success_retry')}, mean "
                    f"{ms('eval_success_retry', '.2f')}; eval mean cost "
                    f"{ms('eval_cost_retry', '.1f')} |"
                )
    result = {"ours": table}
    if not args.no_sb3:
        speed = speed_ratio(base, args.sb3_steps or args.steps, args.repeats)
        if speed is None:
            print("\nstable-baselines3 not installed: `pip install stable-baselines3` to compare")
        else:
            result["sb3"] = speed
    write_json(out / "learning_bench.json", result)


def pct(rs: list[dict], key: str) -> str:
    """Per-seed success rates as percentages."""
    return ", ".join(f"{r[key]:.0%}" for r in rs)


def env_alone(base: TrainConfig, seed: int, budget: int) -> float:
    """Steps/s of the training envs alone, 2 asynchronous workers on random actions and
    no learner: what a learner that cost nothing would reach (the speed ratios' bound)."""
    runtime = replace(base.runtime, num_envs=2, vector="async")
    envs = _make_vector(replace(base, runtime=runtime))  # the runner's own
    try:
        envs.reset(seed=seed)
        envs.action_space.seed(seed)
        t0 = time.perf_counter()
        for _ in range(budget // 2):
            envs.step(envs.action_space.sample())
        return budget / (time.perf_counter() - t0)
    finally:
        envs.close()


def speed_ratio(base: TrainConfig, budget: int, repeats: int) -> dict | None:
    """SB3's PPO, ours (ppo) with each way of running the rollouts (``vector`` async, the
    and workers, the default) and the envs
    alone (:func:`env_alone`) on ``budget`` steps each, interleaved ``repeats`` times
    (seed r in repeat r), rollouts and updates; prints and returns the medians, the
    median ratios ours / SB3, and each one's fraction of the envs-alone speed. None
    without stable-baselines3."""
    import tempfile

    modes = {m: replace(base.runtime, vector=m, tensorboard=False) for m in ("async", "workers")}
    theirs, bare = [], []
    mine: dict[str, list[float]] = {m: [] for m in modes}
    for r in range(repeats):
        s = sb3(base, r, budget)
        if s is None:
            return None
        theirs.append(s["sps"])
        for mode, runtime in modes.items():
            with tempfile.TemporaryDirectory() as tmp:
                cfg = replace(
                    base,
                    algo="ppo",
                    seed=r,
                    epochs=budget // 1000,
                    run_dir=tmp,
                    runtime=runtime,
                )
                train(cfg, progress=False)  # timed as SB3's learn(): its envs made already
                epochs = read_csv(Path(tmp) / "timing.csv")
                mine[mode].append(budget / sum(t["Time"] for t in epochs))
        bare.append(env_alone(base, r, budget))
        print(
            f"repeat {r}: SB3 {theirs[-1]:.0f} steps/s, "
            + ", ".join(f"ours ({m}) {mine[m][-1]:.0f}" for m in modes)
            + f", envs alone {bare[-1]:.0f}",
            flush=True,
        )
    out = {
        "sb3_sps": theirs,
        "env_alone_sps": bare,
        "sb3_of_env_alone": float(np.median(np.divide(theirs, bare))),
    }
    print(f"\n{budget} steps x {repeats} repeats, 2 workers, rollouts and updates (medians):")
    print(
        f"SB3 PPO {np.median(theirs):.0f} steps/s; the envs alone (random actions, no learner, "
        f"async) {np.median(bare):.0f} steps/s, SB3 reaches {out['sb3_of_env_alone']:.2f} of it"
    )
    for mode in modes:
        ratios = np.divide(mine[mode], theirs)
        out[mode] = {
            "ours_sps": mine[mode],
            "ratio_median": float(np.median(ratios)),
            "ours_of_env_alone": float(np.median(np.divide(mine[mode], bare))),
        }
        print(
            f"ours (ppo, {mode}) {np.median(mine[mode]):.0f} steps/s; ratio ours / SB3 "
            f"{' / '.join(f'{x:.2f}' for x in ratios)}, median {out[mode]['ratio_median']:.2f}; "
            f"{out[mode]['ours_of_env_alone']:.2f} of the envs alone"
        )
    return out


if __name__ == "__main__":
    main()
