"""The training runner: vector-env rollouts, the learner's update, logs, checkpoints, resume.

Each epoch starts by resetting every environment with seeds drawn from
``(seed, epoch, env index)``, as the reference resets at the end of each
epoch; an epoch therefore depends only on the policy and RNG state that the
checkpoint holds, and a resumed run equals the uninterrupted one. With the
default 2 envs x 500 steps and the 500-step episode cap, no episode is cut
by the epoch's end.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode

import safegrasp
from safegrasp.algos import ALGOS, PPOConfig, PPOLagrangian, RolloutBuffer, RunningNormalizer
from safegrasp.checkpoint import CheckpointError, load_checkpoint, save_checkpoint, write_json
from safegrasp.envs.config import START_OPTIONS, RewardConfig
from safegrasp.grasp import PROCESSES
from safegrasp.logger import EpochLogger
from safegrasp.reuse import reuse_phases
from safegrasp.rollout import collect_epoch

CHECKPOINT = "checkpoint.pt"
FINAL = "final.pt"
POLICIES = ("flat", "hierarchical")


@dataclass(frozen=True)
class TrainConfig:
    """One training run."""

    algo: str = "cppo"
    """ppo, cppo (PPO-Lagrangian, the paper's cPPO) or pid (PID-Lagrangian)."""
    env: str = "safegrasp/PandaLift-v0"
    """Gymnasium id; any env that puts a cost in info["cost"] trains."""
    object: str = "cube"
    """Training object (safegrasp envs only)."""
    obs_mode: str = "paper"
    """paper (8-dim) or full (safegrasp envs only)."""
    seed: int = 0
    """Seeds the networks, the action noise and every environment reset."""
    epochs: int = 200
    """Epochs of training (paper: 200)."""
    steps_per_epoch: int = 1000
    """Environment steps per epoch over all envs (paper: 1000)."""
    max_ep_len: int = 500
    """Episode cap, steps (paper: 500)."""
    num_envs: int = 2
    """Parallel environments (one per core here); must divide steps_per_epoch."""
    vector: str = "async"
    """async (one worker process per env) or sync (all in this process)."""
    run_dir: str = ""
    """Output directory; empty means runs/<algo>-<object>-s<seed>."""
    grasp_mechanics: tuple[str, ...] = PROCESSES
    """Grasp Mechanics processes switched on (safegrasp envs only)."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """Learner hyperparameters (paper defaults)."""
    tensorboard: bool = True
    """Also write TensorBoard events under run_dir/tb."""
    torch_threads: int = 0
    """Threads for torch's updates; 0: the cores the env workers leave (sweeps set it)."""
    normalize_obs: bool = False
    """Normalise observations with running statistics (kept in the checkpoint); the paper does not."""
    policy: str = "flat"
    """flat (one network) or hierarchical (one network per phase, chosen by the
    coordinator's phase; each phase rewarded by its own terms; needs obs_mode full)."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Reward weights of the safegrasp envs (``--reward.precision-scale 0.05``, ...)."""
    guard_descent: float = 0.0
    """The env's guarded descent (``EnvConfig.guard_descent``, m; in training and
    evaluation alike, as it is part of the env): 0, the paper's, is off."""
    retry_stall: int = 0
    """The env's retry of a stalled approach (``EnvConfig.retry_stall``, steps; in
    training and evaluation alike): 0, the paper's, is off."""
    start_near: float = 0.0
    """Training envs only: probability of starting an episode with the gripper just
    above the object (``EnvConfig.start_near``); evaluation always starts at the
    layout's start. 0: the paper's single start."""
    start_holding: float = 0.0
    """Training envs only: probability of starting with the object already held
    (``EnvConfig.start_holding``; the lift of Lift, the carry and release of Place
    get data)."""
    start_shelf: float = 0.0
    """Training envs only, Place: probability of starting with the object held just
    above the cabinet's shelf (``EnvConfig.start_shelf``; the release gets data)."""
    start_near_end: float | None = None
    """If set, ``start_near`` changes linearly over the epochs from ``start_near`` (first
    epoch) to this (last epoch): a curriculum that ends at the evaluation's start."""
    init_from: str = ""
    """Skill reuse, hierarchical policies: a run directory (another hierarchical run,
    e.g. of Lift) whose networks of the phases both tasks have (approach, grasp, ...)
    and observation normaliser start this run's; those phases then train on as the
    others do. Empty: every network starts fresh."""

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"unknown algorithm {self.algo!r}; choose one of {list(ALGOS)}")
        if self.vector not in ("async", "sync"):
            raise ValueError(f"vector={self.vector!r}; allowed: 'async', 'sync'")
        if not (isinstance(self.torch_threads, int) and self.torch_threads >= 0):
            raise ValueError(f"torch_threads={self.torch_threads!r} must be an integer >= 0")
        for name in ("epochs", "steps_per_epoch", "max_ep_len", "num_envs"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise ValueError(f"{name}={getattr(self, name)!r} must be an integer >= 1")
        if self.steps_per_epoch % self.num_envs:
            raise ValueError(
                f"steps_per_epoch={self.steps_per_epoch} must be a multiple of num_envs={self.num_envs}"
            )
        if self.policy not in POLICIES:
            raise ValueError(f"policy={self.policy!r}; allowed: {list(POLICIES)}")
        if self.policy == "hierarchical" and not (
            self.env.startswith("safegrasp/") and self.obs_mode == "full"
        ):
            raise ValueError(
                f"policy='hierarchical' needs a safegrasp env with obs_mode='full' (the phase "
                f"is in the full observation); got env={self.env!r}, obs_mode={self.obs_mode!r}"
            )
        if self.init_from and self.policy != "hierarchical":
            raise ValueError(
                f"init_from={self.init_from!r} reuses phase networks: it needs "
                f"policy='hierarchical', got {self.policy!r}"
            )
        if self.env.startswith("safegrasp/"):
            from safegrasp.envs import EnvConfig, task_of

            EnvConfig.from_kwargs(  # validates object, obs_mode and the options now
                task=task_of(self.env),
                object=self.object,
                obs_mode=self.obs_mode,
                grasp_mechanics=tuple(self.grasp_mechanics),
                guard_descent=self.guard_descent,
                retry_stall=self.retry_stall,
                **self.starts(),
            )
            if self.start_near_end is not None:
                end = {**self.starts(), "start_near": self.start_near_end}
                EnvConfig.from_kwargs(task=task_of(self.env), **end)

    def starts(self) -> dict[str, float]:
        """The training envs' start curricula (``EnvConfig.start_*``) at the first epoch."""
        return {name: getattr(self, name) for name in START_OPTIONS}

    def start_near_at(self, epoch: int) -> float:
        """The training envs' ``start_near`` in ``epoch`` (0-based)."""
        if self.start_near_end is None:
            return self.start_near
        frac = epoch / max(1, self.epochs - 1)
        return self.start_near + (self.start_near_end - self.start_near) * frac

    @property
    def experts(self) -> tuple[int, int]:
        """(networks, observation column that selects one): (1, -1) for a flat
        policy, (phases of the task, the phase entry) for a hierarchical one."""
        if self.policy == "flat":
            return 1, -1
        from safegrasp.envs import task_of
        from safegrasp.envs.observation import index
        from safegrasp.envs.phases import TASK_PHASES

        return len(TASK_PHASES[task_of(self.env)]), index("full")["phase"]

    def normalizer(self, obs_dim: int) -> RunningNormalizer | None:
        """The run's observation normaliser (the expert-selecting entry passes through)."""
        if not self.normalize_obs:
            return None
        column = self.experts[1]
        return RunningNormalizer(obs_dim, passthrough=(column,) if column >= 0 else ())

    @property
    def path(self) -> Path:
        return Path(self.run_dir or f"runs/{self.algo}-{self.object}-s{self.seed}")

    def to_dict(self) -> dict:
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        """Rebuild from ``to_dict`` output; unknown keys are an error naming them."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown training option(s) {unknown}; valid: {sorted(known)}")
        data = dict(data)
        if "ppo" in data:
            ppo_known = {f.name for f in fields(PPOConfig)}
            bad = sorted(set(data["ppo"]) - ppo_known)
            if bad:
                raise ValueError(f"unknown ppo option(s) {bad}; valid: {sorted(ppo_known)}")
            ppo = dict(data["ppo"])
            for name in ("hidden_sizes", "log_std_init_dims"):
                if name in ppo:
                    ppo[name] = tuple(ppo[name])
            data["ppo"] = PPOConfig(**ppo)
        if "grasp_mechanics" in data:
            data["grasp_mechanics"] = tuple(data["grasp_mechanics"])
        if "reward" in data:
            reward_known = {f.name for f in fields(RewardConfig)}
            bad = sorted(set(data["reward"]) - reward_known)
            if bad:
                raise ValueError(f"unknown reward option(s) {bad}; valid: {sorted(reward_known)}")
            data["reward"] = RewardConfig(**data["reward"])
        return cls(**data)

    @classmethod
    def from_file(cls, path: str | Path) -> TrainConfig:
        """Read a JSON (``.json``) or TOML file of config fields (``[ppo]`` as a table)."""
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"config file {path} does not exist")
        text = path.read_text()
        if path.suffix == ".toml":
            import tomllib

            return cls.from_dict(tomllib.loads(text))
        return cls.from_dict(json.loads(text))


def make_env(
    cfg: TrainConfig, render_mode: str | None = None, training: bool = False, **overrides
) -> gym.Env:
    """One environment of the run (``overrides`` change safegrasp options, e.g. object);
    ``training`` adds the training-only start curricula (``TrainConfig.starts``)."""
    kwargs: dict = {"max_episode_steps": cfg.max_ep_len}
    if cfg.env.startswith("safegrasp/"):
        kwargs.update(
            object=cfg.object,
            obs_mode=cfg.obs_mode,
            grasp_mechanics=tuple(cfg.grasp_mechanics),
            phase_rewards=cfg.policy == "hierarchical",
            reward=cfg.reward,
            guard_descent=cfg.guard_descent,
            retry_stall=cfg.retry_stall,
            **(cfg.starts() if training else {}),
        )
        kwargs.update(overrides)
        if render_mode:
            kwargs["render_mode"] = render_mode
    return gym.make(cfg.env, **kwargs)


def _make_vector(cfg: TrainConfig) -> gym.vector.VectorEnv:
    fns = [lambda: make_env(cfg, training=True) for _ in range(cfg.num_envs)]
    vec_cls = gym.vector.AsyncVectorEnv if cfg.vector == "async" else gym.vector.SyncVectorEnv
    return vec_cls(fns, autoreset_mode=AutoresetMode.SAME_STEP)


def check_same_run(cfg: TrainConfig, saved: dict, path: Path, finished: bool = False) -> None:
    """Raise unless ``saved`` (a run's stored config) is ``cfg`` up to what a resume may
    change (output options, and the epochs unless the run is ``finished`` and reused)."""
    mine, theirs = cfg.to_dict(), TrainConfig.from_dict(saved).to_dict()  # defaults filled in
    may_change = ("run_dir", "tensorboard", "vector", "torch_threads")
    for key in may_change if finished else (*may_change, "epochs"):
        mine.pop(key, None)
        theirs.pop(key, None)
    diff = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
    if diff:
        raise ValueError(
            f"{path} belongs to another config (differs in {diff}); use another run directory"
        )


def train(cfg: TrainConfig, resume: bool = False, progress: bool = True) -> Path:
    """Train ``cfg`` into ``cfg.path``; with ``resume``, continue from its checkpoint."""
    run_dir = cfg.path
    ckpt_path = run_dir / CHECKPOINT
    start_epoch, state = 0, None
    if resume:
        state = load_checkpoint(ckpt_path)
        check_same_run(cfg, state["config"], run_dir)
        start_epoch = int(state["epoch"])
    elif ckpt_path.exists():
        raise ValueError(f"{run_dir} already holds a run; pass --resume to continue it")
    run_dir.mkdir(parents=True, exist_ok=True)
    write_json(run_dir / "config.json", cfg.to_dict())

    torch.manual_seed(cfg.seed)
    left = (os.cpu_count() or 1) - (cfg.num_envs if cfg.vector == "async" else 0)
    torch.set_num_threads(cfg.torch_threads or max(1, left))
    envs = _make_vector(cfg)
    obs_dim = int(np.prod(envs.single_observation_space.shape))
    act_dim = int(np.prod(envs.single_action_space.shape))
    learner = PPOLagrangian(obs_dim, act_dim, cfg.algo, cfg.ppo, *cfg.experts)
    norm = cfg.normalizer(obs_dim)
    totals = {"steps": 0, "cost": 0.0, "faults": 0}
    if state is None and cfg.init_from:
        reuse_phases(cfg, learner, norm, obs_dim, act_dim)
    elif state is not None:
        learner.load_state_dict(state["learner"])
        if norm is not None:
            norm.load_state_dict(state["obs_norm"])
        torch.set_rng_state(state["torch_rng"])
        totals = dict(state["totals"])
    logger = EpochLogger(run_dir, start_epoch, tensorboard=cfg.tensorboard)
    T, N = cfg.steps_per_epoch // cfg.num_envs, cfg.num_envs
    buf = RolloutBuffer(T, N, obs_dim, act_dim)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=cfg.epochs, initial=start_epoch, desc=f"{cfg.algo} {cfg.object}", unit="epoch"
        )
    try:
        for epoch in range(start_epoch, cfg.epochs):
            t0 = time.perf_counter()
            if cfg.start_near_end is not None:
                envs.call("set_start_near", cfg.start_near_at(epoch))
            stats = collect_epoch(cfg, envs, learner, buf, epoch, totals, norm)
            t_roll = time.perf_counter() - t0
            info = learner.update(
                buf.finish(cfg.ppo.gamma, cfg.ppo.lam, cfg.ppo.cost_gamma, cfg.ppo.cost_lam),
                stats.pop("episode_costs"),
            )
            metrics = {
                **stats,
                **info,
                "TotalEnvInteracts": totals["steps"],
                "CumulativeCost": totals["cost"],
                "CostRate": totals["cost"] / totals["steps"],
                "SimFaults": totals["faults"],
                "StartNear": cfg.start_near_at(epoch),
                "StepsPerSec": cfg.steps_per_epoch / t_roll,
                "Time": time.perf_counter() - t0,
            }
            logger.log(epoch, metrics)
            save_checkpoint(
                ckpt_path,
                {
                    "epoch": epoch + 1,
                    "config": cfg.to_dict(),
                    "learner": learner.state_dict(),
                    "torch_rng": torch.get_rng_state(),
                    "totals": totals,
                    "version": safegrasp.__version__,
                    "env_id": cfg.env,
                    "obs_dim": obs_dim,
                    "act_dim": act_dim,
                    "obs_norm": norm.state_dict() if norm is not None else None,
                },
            )
            if bar is not None:
                bar.update(1)
                bar.set_postfix(
                    ret=f"{metrics['AverageEpRet']:.1f}",
                    cost=f"{metrics['AverageEpCost']:.1f}",
                    success=f"{metrics['SuccessRate']:.0%}",
                    penalty=f"{metrics['Penalty']:.2f}",
                )
        save_policy(run_dir / FINAL, cfg, learner, obs_dim, act_dim, norm)
    except KeyboardInterrupt:
        print(
            f"\nInterrupted. The last finished epoch is checkpointed; resume with:\n"
            f"  safegrasp train --resume {run_dir}"
        )
        raise
    finally:
        if bar is not None:
            bar.close()
        logger.close()
        envs.close()
    return run_dir


def save_policy(
    path: Path,
    cfg: TrainConfig,
    learner: PPOLagrangian,
    obs_dim: int,
    act_dim: int,
    norm: RunningNormalizer | None = None,
) -> None:
    """The final policy: what evaluation needs to act, and the config that trained it."""
    save_checkpoint(
        path,
        {
            "config": cfg.to_dict(),
            "actor": learner.ac.pi.state_dict(),
            "obs_dim": obs_dim,
            "act_dim": act_dim,
            "env_id": cfg.env,
            "version": safegrasp.__version__,
            "penalty": learner.penalty,
            "obs_norm": norm.state_dict() if norm is not None else None,
        },
    )


def load_config(run_dir: Path) -> TrainConfig:
    """The config a run was trained with, from its checkpoint (or config.json)."""
    run_dir = Path(run_dir)
    for name in (FINAL, CHECKPOINT):
        if (run_dir / name).is_file():
            return TrainConfig.from_dict(load_checkpoint(run_dir / name)["config"])
    if (run_dir / "config.json").is_file():
        return TrainConfig.from_dict(json.loads((run_dir / "config.json").read_text()))
    raise CheckpointError(f"{run_dir} holds no run (no {FINAL}, {CHECKPOINT} or config.json)")
