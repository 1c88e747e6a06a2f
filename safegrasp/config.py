"""The configuration of one training run (``TrainConfig``) and its run directory's files.

The defaults are the recipe that learns Lift (:func:`recipe` gives each task's):
constrained PPO with one network per phase of the coordinator, the full observation,
normalised, 100-step episodes, a start curriculum, and the env's guarded descent
and auto-close. ``configs/paper.toml`` holds the paper's literal setting.

Validated when built (a wrong value names the field and what is allowed), saved
as ``config.json`` in the run directory and in every checkpoint, and read back
from JSON or TOML (``safegrasp train --config FILE``; a TOML file may start from
another with ``base = "other.toml"``).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import tyro

from safegrasp.algos import ALGOS, PPOConfig, RunningNormalizer
from safegrasp.checkpoint import CheckpointError, load_checkpoint
from safegrasp.envs import EnvConfig, task_of
from safegrasp.envs.config import START_OPTIONS
from safegrasp.envs.hazard import PersonConfig
from safegrasp.envs.layout import LAYOUTS
from safegrasp.envs.observation import index
from safegrasp.envs.randomize import Randomize
from safegrasp.envs.rewards import RewardConfig
from safegrasp.envs.tasks import get_task
from safegrasp.files import read_toml
from safegrasp.grasp import PROCESSES, GripConfig
from safegrasp.grasp.validation import ValidationConfig
from safegrasp.sim.panda import PandaConfig

CHECKPOINT = "checkpoint.pt"
FINAL = "final.pt"
POLICIES = ("flat", "hierarchical")
VECTORS = ("async", "sync", "workers")
CURRICULUM = tuple(name.removeprefix("start_") for name in START_OPTIONS)
"""The kinds of start a training curriculum can draw (``EnvConfig.start_<kind>``)."""

LIFT_REWARD = RewardConfig(
    low_approach=0.0, precision=1.0, precision_scale=0.05, task_precision=1.0
)
"""The recipe's reward weights: the plain distance without the funnel (its
``low_approach`` 0), a wider precision term, and the lift's near-goal term."""
RECIPE_PPO = PPOConfig(log_std_init=-1.0)
"""The paper's hyperparameters with a smaller initial action noise (std 0.37)."""

FileOnly = tyro.conf.Suppress
"""A key of config files, not a flag of ``safegrasp train``: what the recipes' stages
set (Place's pick, skill reuse) and what a preset sets (the moving hazard)."""


@dataclass(frozen=True)
class TrainConfig:
    """One training run; the defaults are Lift's recipe."""

    algo: str = "cppo"
    """ppo, cppo (PPO-Lagrangian, the paper's cPPO) or pid (PID-Lagrangian)."""
    env: str = "safegrasp/PandaLift-v0"
    """Gymnasium id; any env that puts a cost in info["cost"] trains. A safegrasp id
    starts from that task's recipe (:func:`recipe`)."""
    object: str = "cube"
    """Training object (safegrasp envs only)."""
    obs_mode: str = "full"
    """paper (8-dim) or full (safegrasp envs only)."""
    seed: int = 0
    """Seeds the networks, the action noise and every environment reset."""
    epochs: int = 200
    """Epochs of training (paper: 200); each stage of a recipe gets at most this many."""
    steps_per_epoch: int = 1000
    """Environment steps per epoch over all envs (paper: 1000)."""
    max_ep_len: int = 100
    """Episode cap, steps (paper: 500)."""
    num_envs: int = 2
    """Parallel environments (one per core here); must divide steps_per_epoch."""
    vector: str = "workers"
    """workers (each worker process runs its env's share of the epoch with a copy of the
    policy), async (one worker process per env, stepped in lockstep) or sync (all in
    this process); see ``safegrasp.rollout``."""
    run_dir: str = ""
    """Output directory; empty means runs/<algo>-<object>-s<seed>."""
    grasp_mechanics: tuple[str, ...] = PROCESSES
    """Grasp Mechanics processes switched on (safegrasp envs only)."""
    ppo: PPOConfig = field(default_factory=lambda: RECIPE_PPO)
    """Learner hyperparameters."""
    tensorboard: bool = True
    """Also write TensorBoard events under run_dir/tb."""
    torch_threads: int = 0
    """Threads for torch's ops in each of the update's loops; 0: the cores the env workers
    leave (``async``), or all of them (``sync``, ``workers``), halved for the update's
    two concurrent loops; sweeps set it."""
    normalize_obs: bool = True
    """Normalise observations with running statistics (kept in the checkpoint); the paper
    does not. Entries that never varied in training (the training object's sizes) are
    only centred when the policy acts after training (``safegrasp.algos.normalizer``)."""
    policy: str = "hierarchical"
    """flat (one network) or hierarchical (one network per phase, chosen by the
    coordinator's phase; each phase rewarded by its own terms; needs obs_mode full)."""
    reward: RewardConfig = field(default_factory=lambda: LIFT_REWARD)
    """Reward weights of the safegrasp envs (``--reward.precision-scale 0.05``, ...)."""
    guard_descent: float = 0.02
    """The env's guarded descent (``EnvConfig.guard_descent``, m; in training and
    evaluation alike, as it is part of the env): 0, the paper's, is off."""
    guard_slide: float = 0.05
    """The guard's slide toward the grasp point (``EnvConfig.guard_slide``, m): 0 is off."""
    auto_close: bool = True
    """The adaptive gripper closes by itself in the grasp phase once the grasp point lies
    between the fingers (``GripConfig.auto_close``): False, the policy's command decides."""
    retry_stall: int = 0
    """The coordinator's retry of a stalled approach (``EnvConfig.retry_stall``, steps):
    0, the paper's, is off. ``safegrasp eval --retry-stall`` sets it for an evaluation."""
    hold_drift: float = 0.0
    """Grip validation, once validated: how far (m) the object may move in the hand
    before the grip counts as lost (``ValidationConfig.hold_drift``); 0, the paper's
    reading: one step's 4 mm slip ends the grip."""
    joint_speed_limits: bool = True
    """The arm's joints held to the real Panda's speed limits (``PandaConfig.
    joint_speed_limits``)."""
    curriculum: dict[str, float] = field(default_factory=lambda: {"near": 0.4, "holding": 0.2})
    """Training envs only: the probability of each kind of start (``--curriculum near 0.4
    holding 0.2``; kinds: near, holding, route, air; see ``safegrasp.envs.starts``); the
    rest start at the layout's start, as evaluation always does."""
    demos: int = 0
    """Behaviour cloning first (0: off): episodes of the scripted controller, run in the
    training envs, whose actions the policy's mean is fitted to before the first epoch;
    then ``CRITIC_WARMUP`` epochs train only the critics, and every later policy update
    also descends the squared error to the demonstrated actions, weighted
    ``DEMO_WEIGHT`` (:mod:`safegrasp.demos`; safegrasp envs, obs_mode full). Their steps
    and cost count as the run's."""
    randomize: FileOnly[Randomize] = field(default_factory=Randomize)
    """Training envs only: domain randomisation of every reset (``[randomize]`` in a config
    file, ``safegrasp.envs.config.Randomize``; off by default)."""
    phase_rewards: FileOnly[bool] = True
    """The env pays each phase of the coordinator only its own reward terms
    (``EnvConfig.phase_rewards``), as the recipe's hierarchical policy learns them;
    False: the paper's flat sum (``configs/paper.toml``)."""
    hazard: FileOnly[str] = "static"
    """The env's hazard (``EnvConfig.hazard``): the static plate, or "moving", a person's
    arm (``configs/lift_person.toml``)."""
    person: FileOnly[PersonConfig] = field(default_factory=PersonConfig)
    """The moving arm's path and separation (``[person]`` in a config file;
    ``safegrasp.envs.hazard.PersonConfig``)."""
    check_stages: FileOnly[bool] = True
    """Check each stage's policy after training and train a stage that did not learn
    again on a new seed stream (``safegrasp.stages``); off for a setting that is run to
    be measured as it is, such as the paper's (a config-file key)."""
    layout: FileOnly[str] = ""
    """The scene (``safegrasp.envs.layout.LAYOUTS``: ``lift`` or ``place``); empty: the
    task's own. Place's recipe learns its pick as Lift in Place's scene."""
    goal_after_grip: FileOnly[bool] = False
    """The env's ``EnvConfig.goal_after_grip``: the goal offsets read 0 until the grip is
    validated, so a pick learned under one goal works under another."""
    init_from: FileOnly[str] = ""
    """Skill reuse, hierarchical policies: a run directory whose networks of the phases
    both tasks have (approach, grasp, ...) and observation normaliser start this run's.
    Empty: every network starts fresh (Place's recipe sets it to its pick)."""
    freeze_reused: FileOnly[bool] = False
    """With ``init_from``: the reused phases' policies stay as that run learned them
    (their critics still learn), and their observations are scaled by that run's
    normaliser, never updated (``RunningNormalizer.fix_rows``)."""

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"unknown algorithm {self.algo!r}; choose one of {list(ALGOS)}")
        ValidationConfig(hold_drift=self.hold_drift)  # refuses a bad value now, not at make
        if self.vector not in VECTORS:
            raise ValueError(f"vector={self.vector!r}; allowed: {', '.join(map(repr, VECTORS))}")
        if not (isinstance(self.torch_threads, int) and self.torch_threads >= 0):
            raise ValueError(f"torch_threads={self.torch_threads!r} must be an integer >= 0")
        if not (isinstance(self.demos, int) and self.demos >= 0):
            raise ValueError(f"demos={self.demos!r} must be an integer >= 0")
        bad = sorted(set(self.curriculum) - set(CURRICULUM))
        if bad:
            raise ValueError(f"unknown curriculum start(s) {bad}; choose from {list(CURRICULUM)}")
        if self.demos and self.algo == "cpo":
            raise ValueError(f"demos={self.demos}: CPO has no behaviour-cloning term (use cppo)")
        if self.demos and not (self.env.startswith("safegrasp/") and self.obs_mode == "full"):
            raise ValueError(
                f"demos={self.demos} needs a safegrasp env with obs_mode='full' (the scripted "
                f"controller reads it); got env={self.env!r}, obs_mode={self.obs_mode!r}"
            )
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
        if self.freeze_reused and not self.init_from:
            raise ValueError("freeze_reused=True freezes reused phases: it needs init_from")
        if self.env.startswith("safegrasp/"):
            # validates object, obs_mode and the options now
            EnvConfig.from_kwargs(
                task=task_of(self.env), **self.env_options(), **self.training_options()
            )

    def env_options(self) -> dict:
        """The safegrasp env options (``EnvConfig`` fields) of this run, but the start
        curricula (:meth:`starts`, training envs only)."""
        if self.layout and self.layout not in LAYOUTS:
            raise ValueError(f"layout={self.layout!r}; allowed: '' (the task's), {list(LAYOUTS)}")
        return {
            "object": self.object,
            "obs_mode": self.obs_mode,
            "grasp_mechanics": tuple(self.grasp_mechanics),
            "guard_descent": self.guard_descent,
            "guard_slide": self.guard_slide,
            "retry_stall": self.retry_stall,
            "validation": ValidationConfig(hold_drift=self.hold_drift),
            "grip": GripConfig(auto_close=self.auto_close),
            "panda": PandaConfig(joint_speed_limits=self.joint_speed_limits),
            "goal_after_grip": self.goal_after_grip,
            "phase_rewards": self.phase_rewards,
            "hazard": self.hazard,
            "person": self.person,
            **({"layout": LAYOUTS[self.layout]} if self.layout else {}),
        }

    def training_options(self) -> dict:
        """The env options of training envs only: the start curricula and the
        randomisation (evaluation starts at the layout's start, unrandomised)."""
        return {**self.starts(), "randomize": self.randomize}

    def starts(self) -> dict[str, float]:
        """The training envs' start curricula (``EnvConfig.start_*``)."""
        return {
            name: float(self.curriculum.get(name.removeprefix("start_"), 0.0))
            for name in START_OPTIONS
        }

    @property
    def experts(self) -> tuple[int, int, tuple[int, ...]]:
        """(networks, observation column that selects one, each phase's network): (1,
        -1, ()) for a flat policy, (the task's phases, the phase entry, ()) for a
        hierarchical one."""
        if self.policy == "flat":
            return 1, -1, ()
        return len(get_task(task_of(self.env)).phases), index("full")["phase"], ()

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
    def from_dict(cls, data: dict, default: TrainConfig | None = None) -> TrainConfig:
        """Build from ``to_dict`` output or a config file's table, on top of ``default``
        (the recipe of the file's env if not given): a nested table (``ppo``,
        ``reward``) changes only the keys it names. An unknown key is an error naming it."""
        data = dict(data)
        default = default or recipe(data.get("env", cls.env))
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown training option(s) {unknown}; valid: {sorted(known)}")
        tables = {"ppo": PPOConfig, "reward": RewardConfig, "randomize": Randomize}
        for name, kind in {**tables, "person": PersonConfig}.items():
            if name in data:
                table = dict(data[name])
                valid = {f.name for f in fields(kind)}
                bad = sorted(set(table) - valid)
                if bad:
                    raise ValueError(f"unknown {name} option(s) {bad}; valid: {sorted(valid)}")
                table = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
                data[name] = replace(getattr(default, name), **table)
        if "grasp_mechanics" in data:
            data["grasp_mechanics"] = tuple(data["grasp_mechanics"])
        return replace(default, **data)

    @classmethod
    def from_file(cls, path: str | Path) -> TrainConfig:
        """Read a JSON (``.json``) or TOML file of config fields (``[ppo]`` as a table).
        A TOML file's ``base = "FILE"`` (relative to it) is read first and this file's
        keys change it; tables merge key by key."""
        return cls.from_dict(read_table(Path(path)))


def read_table(path: Path, seen: tuple[Path, ...] = ()) -> dict:
    """A config file's keys, its ``base`` chain merged in (TOML only)."""
    if path.suffix == ".json" and path.is_file():
        return json.loads(path.read_text())
    data = read_toml(path, "config file")
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ValueError(f"{path}: base={base!r} must be the path of another config file")
    base_path = (path.parent / base).resolve()
    if base_path in seen or base_path == path.resolve():
        raise ValueError(f"{path}: base={base!r} makes a cycle of config files")
    if not base_path.is_file():
        raise ValueError(f"{path}: base={base!r} names no file ({base_path} does not exist)")
    merged = read_table(base_path, (*seen, path.resolve()))
    for key, value in data.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict) and key != "curriculum":
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    return merged


PLACE_RECIPE = {
    "max_ep_len": 150,
    "curriculum": {"holding": 0.25, "route": 0.3, "air": 0.2},
    "hold_drift": 0.02,
    "goal_after_grip": True,
    "demos": 100,
    "reward": RewardConfig(
        low_approach=0.0,
        precision=1.0,
        precision_scale=0.05,
        phase_task=True,
        place_height=0.15,
    ),
    "ppo": replace(RECIPE_PPO, mean_penalty=1.0, penalty_init=0.1, reward_scale=0.1),
}
"""Place's recipe, the stage after its pick (:func:`safegrasp.train.run` trains the pick
first, Lift's recipe in Place's scene, and reuses it frozen): 150-step episodes; starts
holding the object, beside the cabinet and in the air above the obstacle; a held grip
that tolerates 2 cm of drift; the carry and release cloned from the scripted controller
and the cloning kept in every update; the task's distance paid in every phase; the
rewards scaled by 0.1 for the carry's critic."""
REACH_RECIPE = {"curriculum": {"near": 0.4}}
"""Reach's recipe: Lift's, with near starts only (nothing is held in Reach)."""


def recipe(env: str = "safegrasp/PandaLift-v0") -> TrainConfig:
    """The default config of ``env``: Lift's recipe (the field defaults), Place's
    (:data:`PLACE_RECIPE`) or Reach's; another Gymnasium id trains a flat policy on its
    raw observation."""
    recipes = {"safegrasp/PandaPlace-v0": PLACE_RECIPE, "safegrasp/PandaReach-v0": REACH_RECIPE}
    if env.startswith("safegrasp/"):
        return TrainConfig(env=env, **recipes.get(env, {}))
    return TrainConfig(env=env, policy="flat", obs_mode="paper", normalize_obs=False, curriculum={})


def load_config(run_dir: Path) -> TrainConfig:
    """The config a run was trained with, from its checkpoint (or config.json)."""
    run_dir = Path(run_dir)
    for name in (FINAL, CHECKPOINT):
        if (run_dir / name).is_file():
            return TrainConfig.from_dict(load_checkpoint(run_dir / name)["config"])
    if (run_dir / "config.json").is_file():
        return TrainConfig.from_dict(json.loads((run_dir / "config.json").read_text()))
    raise CheckpointError(f"{run_dir} holds no run (no {FINAL}, {CHECKPOINT} or config.json)")
