"""The configuration of one training run (``TrainConfig``) and its run directory's files.

Validated when built (a wrong value names the field and what is allowed), saved
as ``config.json`` in the run directory and in every checkpoint, and read back
from JSON or TOML (``safegrasp train --config FILE``).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from safegrasp.algos import ALGOS, PPOConfig, RunningNormalizer
from safegrasp.envs.config import START_OPTIONS, RewardConfig
from safegrasp.grasp import PROCESSES, GripConfig
from safegrasp.grasp.validation import ValidationConfig
from safegrasp.sim.panda import PandaConfig

CHECKPOINT = "checkpoint.pt"
FINAL = "final.pt"
POLICIES = ("flat", "hierarchical")
VECTORS = ("async", "sync", "workers")
CONSTRAIN = ("all", "layout")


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
    """async (one worker process per env, stepped in lockstep), sync (all in this
    process) or workers (each worker process runs its env's share of the epoch with a
    copy of the policy: 1.2-1.4x as fast on 2 cores, a 200k-step lift_slide run in
    4.6-4.7 min; a different run from the other two, see ``safegrasp.rollout``)."""
    run_dir: str = ""
    """Output directory; empty means runs/<algo>-<object>-s<seed>."""
    grasp_mechanics: tuple[str, ...] = PROCESSES
    """Grasp Mechanics processes switched on (safegrasp envs only)."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """Learner hyperparameters (paper defaults)."""
    tensorboard: bool = True
    """Also write TensorBoard events under run_dir/tb."""
    torch_threads: int = 0
    """Threads for torch's ops in each of the update's loops; 0: the cores the env workers
    leave (``async``), or all of them (``sync``, ``workers``: the envs wait during the
    update), halved with ``concurrent_update``; sweeps set it."""
    concurrent_update: bool = True
    """Fit the two critics each in a thread of its own while the policy takes its steps:
    the same update to the bit in 0.7-0.8 of the time (``safegrasp.algos.ppo``). Off
    (with ``torch_threads`` 2) reproduces a ``workers`` run trained before session 21
    to the digit; the update's threads change its rounding (docs/results.md, session 21)."""
    numpy_rollout: bool = False
    """Run the rollouts' networks in numpy (:class:`~safegrasp.algos.networks.ArrayPolicy`):
    a step of the policy in 0.3-0.4 of torch's time, but not the same bits, so a
    different run from one without it (docs/results.md, session 24). Off: every run before
    session 24 reproduces."""
    normalize_obs: bool = False
    """Normalise observations with running statistics (kept in the checkpoint); the paper does not."""
    policy: str = "flat"
    """flat (one network) or hierarchical (one network per phase, chosen by the
    coordinator's phase; each phase rewarded by its own terms; needs obs_mode full)."""
    phase_groups: tuple[int, ...] = ()
    """Hierarchical policies: the network of each of the task's phases, in order, e.g.
    ``(0, 0, 1)`` on Lift: the approach and the grasp share one network (which sees the
    phase in its input), the lift has its own. Empty: one network per phase. Phases
    rewarded by their own terms either way; a shared network has no hand-over at
    the phases' boundary for two networks to take turns at. ``(0, 0, 1)`` measured
    no better on fresh seeds (docs/results.md, session 18)."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Reward weights of the safegrasp envs (``--reward.precision-scale 0.05``, ...)."""
    guard_descent: float = 0.0
    """The env's guarded descent (``EnvConfig.guard_descent``, m; in training and
    evaluation alike, as it is part of the env): 0, the paper's, is off."""
    guard_slide: float = 0.0
    """The guard's slide toward the grasp point (``EnvConfig.guard_slide``, m; in
    training and evaluation alike): 0 is off."""
    align_grasp: float = 0.0
    """The env's final alignment onto the grasp point (``EnvConfig.align_grasp``, m; in
    training and evaluation alike): 0 is off."""
    auto_close: bool = False
    """The env's adaptive gripper closes by itself in the grasp phase once the grasp point
    lies between the fingers (``GripConfig.auto_close``; in training and evaluation
    alike): False, the policy's command decides."""
    grasp_exit: float = 0.0
    """The env's hysteresis at the grasp phase's edge (``EnvConfig.grasp_exit``, m; in
    training and evaluation alike): 0, one boundary at 3 cm."""
    release_steps: int = 2
    """The env's adaptive gripper: consecutive "open" commands that stop a closing grip
    (``GripConfig.release_steps``; in training and evaluation alike); 2, as before."""
    retry_stall: int = 0
    """The env's retry of a stalled approach (``EnvConfig.retry_stall``, steps; in
    training and evaluation alike): 0, the paper's, is off."""
    hold_drift: float = 0.0
    """The env's grip validation, once validated: how far (m) the object may move in the
    hand before the grip counts as lost (``ValidationConfig.hold_drift``; in training and
    evaluation alike); 0, the paper's reading: one step's 4 mm slip ends the grip."""
    joint_speed_limits: bool = False
    """The arm's joints held to the real Panda's speed limits (``PandaConfig.
    joint_speed_limits``; in training and evaluation alike). Off, as before."""
    release_zone: str = "goal"
    """Place: where the hierarchy's release phase begins (``EnvConfig.release_zone``:
    ``goal``, within 3 cm of the shelf's centre, or ``shelf``, anywhere over it)."""
    goal_after_grip: bool = False
    """The env's ``EnvConfig.goal_after_grip``: the goal offsets read 0 until the grip is
    validated (in training and evaluation alike)."""
    layout: str = ""
    """The scene (``safegrasp.envs.config.LAYOUTS``: ``lift`` or ``place``); empty: the
    task's own. ``--layout place`` on Lift learns Place's pick, for reuse."""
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
    start_route: float = 0.0
    """Training envs only, Place: probability of starting with the object held beside
    the cabinet, past the obstacle (``EnvConfig.start_route``; the carry's last part)."""
    start_air: float = 0.0
    """Training envs only, Place: probability of starting with the object held anywhere
    in the air above the obstacle (``EnvConfig.start_air``; the carry's exploring starts)."""
    start_over: float = 0.0
    """Training envs only: probability of starting with the open gripper anywhere between
    the layout's start and the object, above the obstacle (``EnvConfig.start_over``; the
    approach's exploring starts)."""
    start_near_end: float | None = None
    """If set, ``start_near`` changes linearly over the epochs from ``start_near`` (first
    epoch) to this (last epoch): a curriculum that ends at the evaluation's start."""
    init_from: str = ""
    """Skill reuse, hierarchical policies: a run directory (e.g. of Lift) whose networks
    of the phases both tasks have (approach, grasp, ...; a flat run's one network for
    each of them) and observation normaliser start this run's; those phases then
    train on as the others do (see ``freeze_reused``). Empty: every network starts fresh."""
    freeze_reused: bool = False
    """With ``init_from``: the reused phases' policies stay as that run learned them
    (the update leaves them; their critics still learn), and their observations are
    scaled by that run's normaliser, never updated, so they act on the inputs they
    were trained on (``RunningNormalizer.fix_rows``); the other phases' statistics
    run on. Only the phases the source task lacks (Place's carry and release) learn
    their policies."""
    demos: int = 0
    """Behaviour cloning first (ours; 0, the paper's, is off): episodes of the scripted
    controller, run in the training envs, whose actions the policy's mean is fitted to
    before the first epoch (:mod:`safegrasp.demos`; safegrasp envs, obs_mode full). Their
    steps and cost count as the run's."""
    demo_noise: float = 0.2
    """Noise (std, action units) on the actions the demonstrations execute; the labels are
    the controller's noise-free actions."""
    demo_iters: int = 2000
    """Full-batch Adam steps of the behaviour cloning."""
    demo_weight: float = 0.0
    """Weight of the demonstrations' squared error in every later policy update (0: the
    cloning only starts the policy); it is multiplied by ``demo_decay`` each epoch."""
    demo_decay: float = 1.0
    """Per-epoch factor on ``demo_weight`` (1: constant; DAPG's 0.95 fades it out)."""
    critic_warmup: int = 0
    """Epochs at the start in which only the critics (and the multiplier) learn, the policy
    left as it is (with ``demos``: as cloned)."""
    constrain: str = "all"
    """Which training episodes' costs the multiplier constrains (their mean is J_c):
    "all" (the reference's: every finished episode), or "layout": only those from the
    layout's start (the paper's initial state, the one evaluation uses). With start
    curricula most episodes start near or holding the object at almost no cost, so
    "all" averages a costly approach down below the limit. Either way every episode
    trains the policy and both critics. At Lift's limit of 25 "layout" changed nothing:
    that cost too stays under it (docs/results.md, session 18)."""

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ValueError(f"unknown algorithm {self.algo!r}; choose one of {list(ALGOS)}")
        ValidationConfig(hold_drift=self.hold_drift)  # refuses a bad value now, not at make
        if self.constrain not in CONSTRAIN:
            raise ValueError(f"constrain={self.constrain!r}; allowed: {list(CONSTRAIN)}")
        if self.vector not in VECTORS:
            raise ValueError(f"vector={self.vector!r}; allowed: {', '.join(map(repr, VECTORS))}")
        if not isinstance(self.numpy_rollout, bool):
            raise ValueError(f"numpy_rollout={self.numpy_rollout!r} must be true or false")
        if not (isinstance(self.torch_threads, int) and self.torch_threads >= 0):
            raise ValueError(f"torch_threads={self.torch_threads!r} must be an integer >= 0")
        for name in ("demos", "critic_warmup"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be an integer >= 0")
        for name in ("demo_noise", "demo_weight"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if not 0 <= self.demo_decay <= 1:
            raise ValueError(f"demo_decay={self.demo_decay!r} must be in [0, 1]")
        if self.demos and not (self.env.startswith("safegrasp/") and self.obs_mode == "full"):
            raise ValueError(
                f"demos={self.demos} needs a safegrasp env with obs_mode='full' (the scripted "
                f"controller reads it); got env={self.env!r}, obs_mode={self.obs_mode!r}"
            )
        for name in ("epochs", "steps_per_epoch", "max_ep_len", "num_envs", "demo_iters"):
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
        if self.phase_groups:
            self._check_phase_groups()
        if self.init_from and self.policy != "hierarchical":
            raise ValueError(
                f"init_from={self.init_from!r} reuses phase networks: it needs "
                f"policy='hierarchical', got {self.policy!r}"
            )
        if self.freeze_reused and not self.init_from:
            raise ValueError("freeze_reused=True freezes reused phases: it needs init_from")
        if self.env.startswith("safegrasp/"):
            from safegrasp.envs import EnvConfig, task_of

            # validates object, obs_mode and the options now
            EnvConfig.from_kwargs(task=task_of(self.env), **self.env_options(), **self.starts())
            if self.start_near_end is not None:
                end = {**self.starts(), "start_near": self.start_near_end}
                EnvConfig.from_kwargs(task=task_of(self.env), **end)

    def _check_phase_groups(self) -> None:
        from safegrasp.envs import task_of
        from safegrasp.envs.phases import TASK_PHASES

        groups, phases = list(self.phase_groups), TASK_PHASES[task_of(self.env)]
        if self.policy != "hierarchical" or self.init_from:
            raise ValueError(
                f"phase_groups={groups!r} groups a hierarchical policy's phases: it needs "
                f"policy='hierarchical' and no init_from (got {self.policy!r}, "
                f"init_from={self.init_from!r})"
            )
        if len(groups) != len(phases) or sorted(set(groups)) != list(range(max(groups) + 1)):
            raise ValueError(
                f"phase_groups={groups!r} must give each of the phases {list(phases)} a "
                f"network, numbered 0, 1, ... without gaps"
            )

    def env_options(self) -> dict:
        """The safegrasp env options (``EnvConfig`` fields) of this run, but the start
        curricula (:meth:`starts`, training envs only)."""
        from safegrasp.envs.config import LAYOUTS

        if self.layout and self.layout not in LAYOUTS:
            raise ValueError(f"layout={self.layout!r}; allowed: '' (the task's), {list(LAYOUTS)}")
        return {
            "object": self.object,
            "obs_mode": self.obs_mode,
            "grasp_mechanics": tuple(self.grasp_mechanics),
            "guard_descent": self.guard_descent,
            "guard_slide": self.guard_slide,
            "align_grasp": self.align_grasp,
            "retry_stall": self.retry_stall,
            "validation": ValidationConfig(hold_drift=self.hold_drift),
            "grasp_exit": self.grasp_exit,
            "grip": GripConfig(auto_close=self.auto_close, release_steps=self.release_steps),
            "panda": PandaConfig(joint_speed_limits=self.joint_speed_limits),
            "release_zone": self.release_zone,
            "goal_after_grip": self.goal_after_grip,
            **({"layout": LAYOUTS[self.layout]} if self.layout else {}),
        }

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
    def experts(self) -> tuple[int, int, tuple[int, ...]]:
        """(networks, observation column that selects one, each phase's network): (1,
        -1, ()) for a flat policy, (phases of the task or of ``phase_groups``, the phase
        entry, ``phase_groups``) for a hierarchical one."""
        if self.policy == "flat":
            return 1, -1, ()
        from safegrasp.envs import task_of
        from safegrasp.envs.observation import index
        from safegrasp.envs.phases import TASK_PHASES

        groups = tuple(self.phase_groups)
        count = max(groups) + 1 if groups else len(TASK_PHASES[task_of(self.env)])
        return count, index("full")["phase"], groups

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
        for name in ("grasp_mechanics", "phase_groups"):
            if name in data:
                data[name] = tuple(data[name])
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
