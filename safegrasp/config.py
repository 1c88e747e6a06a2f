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
import typing
from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from pathlib import Path

from safegrasp.algos import ALGOS, PPOConfig, RunningNormalizer
from safegrasp.checkpoint import CheckpointError, load_checkpoint
from safegrasp.envs import EnvConfig, task_of
from safegrasp.envs.observation import index
from safegrasp.envs.randomize import RANDOM_SHAPES, Randomize
from safegrasp.envs.rewards import RewardConfig
from safegrasp.envs.starts import Curriculum
from safegrasp.envs.tasks import get_task
from safegrasp.files import FileOnly, read_toml
from safegrasp.grasp import HOLD_STILL, GripConfig
from safegrasp.grasp.validation import ValidationConfig
from safegrasp.groups import DemosConfig, RuntimeConfig, SelectConfig

CHECKPOINT = "checkpoint.pt"
FINAL = "final.pt"
POLICIES = ("flat", "hierarchical")

LIFT_REWARD = RewardConfig(
    low_approach=0.0, precision=1.0, precision_scale=0.05, task_precision=1.0
)
"""The recipe's reward weights: the plain distance without the funnel (its
``low_approach`` 0), a wider precision term, and the lift's near-goal term."""
RECIPE_PPO = PPOConfig(log_std_init=-1.0)
"""The paper's hyperparameters with a smaller initial action noise (std 0.37)."""
LIFT_ENV = EnvConfig(
    task="lift",
    obs_mode="full",
    guard_descent=0.02,
    guard_slide=0.05,
    phase_rewards=True,
    reward=LIFT_REWARD,
    grip=GripConfig(auto_close=True, hold_still=HOLD_STILL),
    randomize=Randomize(shapes=RANDOM_SHAPES),
)
"""Lift's recipe's env: the full observation; the guarded descent with its slide; each
phase paid its own reward terms; the gripper closing by itself at the grasp point and
the hand waiting over it while the fingers close (``GripConfig.hold_still``); in
training, a new object at every reset (a box, a cylinder or a cup within
:class:`~safegrasp.envs.randomize.Randomize`'s ranges of size, mass and friction, the
obstacle shifted and scaled; evaluation uses the named object). The joints keep the
real Panda's speed limits (``PandaConfig``'s default)."""
LIFT_STARTS = Curriculum(near=0.4, holding=0.2)
"""Lift's recipe's training starts: just above the object (40%) and holding it (20%)."""


@dataclass(frozen=True)
class TrainConfig:
    """One training run; the defaults are Lift's recipe. The environment's settings are
    one :class:`~safegrasp.envs.EnvConfig` (``env``), the learner's one
    :class:`~safegrasp.algos.PPOConfig` (``ppo``), the behaviour cloning's one
    :class:`DemosConfig` (``demos``) and the machine's one :class:`RuntimeConfig`
    (``runtime``); the top-level fields say what is trained, for how long, where."""

    algo: str = "cppo"
    """ppo, cppo (PPO-Lagrangian, the paper's cPPO), pid (PID-Lagrangian) or cpo."""
    env: EnvConfig = LIFT_ENV
    """The safegrasp environment (``--env.task place``, ``--env.object teacup``, ...;
    ``[env]`` in a config file). A task starts from its recipe (:func:`recipe`). Its
    randomisation reaches training envs only (:meth:`eval_env`)."""
    curriculum: Curriculum = LIFT_STARTS
    """Where training episodes start (``--curriculum.near``, ``[curriculum]``;
    ``safegrasp.envs.starts``); evaluation starts every episode at the layout's start."""
    gym_id: str = ""
    """Another Gymnasium id to train on instead (any env that puts a cost in
    info["cost"]; ``env`` is then unused); empty: the safegrasp env of ``env.task``."""
    seed: int = 0
    """Seeds the networks, the action noise and every environment reset."""
    epochs: int = 200
    """Epochs of training (paper: 200); each stage of a recipe gets at most this many."""
    steps_per_epoch: int = 1000
    """Environment steps per epoch over all envs (paper: 1000)."""
    max_ep_len: int = 100
    """Episode cap, steps (paper: 500)."""
    run_dir: str = ""
    """Output directory; empty means runs/<algo>-<object>-s<seed>."""
    ppo: PPOConfig = field(default_factory=lambda: RECIPE_PPO)
    """Learner hyperparameters."""
    runtime: RuntimeConfig = RuntimeConfig()
    """How the run uses the machine (``--runtime.num-envs``, ``[runtime]``)."""
    normalize_obs: bool = True
    """Normalise observations with running statistics (kept in the checkpoint); the paper
    does not. Entries that never varied in training (the training object's sizes) are
    only centred when the policy acts after training (``safegrasp.algos.normalizer``)."""
    policy: str = "hierarchical"
    """flat (one network) or hierarchical (one network per phase, chosen by the
    coordinator's phase; needs the full observation; ``env.phase_rewards`` pays each
    phase its own reward terms)."""
    demos: DemosConfig = DemosConfig()
    """Behaviour cloning from the scripted controller first (``--demos.episodes``,
    ``[demos]``; off by default, on in Place's recipe)."""
    select: SelectConfig = SelectConfig()
    """The final policy: the best on validation objects of the last 50 epochs' (every
    10th), or the last epoch's with ``--select.last 0`` (Place's and Reach's recipes)."""
    check_stages: FileOnly[bool] = True
    """Check each stage's policy after training and train a stage that did not learn
    again on a new seed stream (``safegrasp.stages``); off for a setting that is run to
    be measured as it is, such as the paper's (a config-file key)."""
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
        if not isinstance(self.env, EnvConfig):
            raise ValueError(f"env={self.env!r} must be an EnvConfig (a table in a file)")
        if self.gym_id.startswith("safegrasp/"):
            raise ValueError(
                f"gym_id={self.gym_id!r}: a safegrasp env is chosen by env.task "
                f"({task_of(self.gym_id)!r}), not by gym_id"
            )
        groups = (
            ("curriculum", Curriculum),
            ("runtime", RuntimeConfig),
            ("demos", DemosConfig),
            ("select", SelectConfig),
        )
        for name, kind in groups:
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a {kind.__name__}")
        demos = self.demos.episodes
        if demos and self.algo == "cpo":
            raise ValueError(
                f"demos.episodes={demos}: CPO has no behaviour-cloning term (use cppo)"
            )
        if not self.gym_id:
            self.curriculum.check_task(self.env.task)
        full = not self.gym_id and self.env.obs_mode == "full"
        if demos and not full:
            raise ValueError(
                f"demos.episodes={demos} needs a safegrasp env with obs_mode='full' (the "
                f"scripted controller reads it); got {self._env_name()}"
            )
        for name in ("epochs", "steps_per_epoch", "max_ep_len"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 1):
                raise ValueError(f"{name}={getattr(self, name)!r} must be an integer >= 1")
        if self.steps_per_epoch % self.runtime.num_envs:
            raise ValueError(
                f"steps_per_epoch={self.steps_per_epoch} must be a multiple of "
                f"runtime.num_envs={self.runtime.num_envs}"
            )
        if self.policy not in POLICIES:
            raise ValueError(f"policy={self.policy!r}; allowed: {list(POLICIES)}")
        if self.policy == "hierarchical" and not full:
            raise ValueError(
                f"policy='hierarchical' needs a safegrasp env with obs_mode='full' (the phase "
                f"is in the full observation); got {self._env_name()}"
            )
        if self.init_from and self.policy != "hierarchical":
            raise ValueError(
                f"init_from={self.init_from!r} reuses phase networks: it needs "
                f"policy='hierarchical', got {self.policy!r}"
            )
        if self.freeze_reused and not self.init_from:
            raise ValueError("freeze_reused=True freezes reused phases: it needs init_from")

    def _env_name(self) -> str:
        return f"gym_id={self.gym_id!r}" if self.gym_id else f"env.obs_mode={self.env.obs_mode!r}"

    @property
    def env_id(self) -> str:
        """The Gymnasium id the run trains on."""
        return self.gym_id or get_task(self.env.task).env_id

    def with_env(self, **changes) -> TrainConfig:
        """This config with ``changes`` to its ``env`` (``cfg.with_env(object="teacup")``)."""
        return replace(self, env=replace(self.env, **changes))

    def eval_env(self) -> EnvConfig:
        """The env a trained policy is evaluated in: ``env`` without the randomisation."""
        return replace(self.env, randomize=Randomize())

    @property
    def experts(self) -> tuple[int, int, tuple[int, ...]]:
        """(networks, observation column that selects one, each phase's network): (1,
        -1, ()) for a flat policy, (the task's phases, the phase entry, ()) for a
        hierarchical one."""
        if self.policy == "flat":
            return 1, -1, ()
        return len(get_task(self.env.task).phases), index("full")["phase"], ()

    def normalizer(self, obs_dim: int) -> RunningNormalizer | None:
        """The run's observation normaliser (the expert-selecting entry passes through)."""
        if not self.normalize_obs:
            return None
        column = self.experts[1]
        return RunningNormalizer(obs_dim, passthrough=(column,) if column >= 0 else ())

    @property
    def path(self) -> Path:
        return Path(self.run_dir or f"runs/{self.algo}-{self.env.object}-s{self.seed}")

    def to_dict(self) -> dict:
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, data: dict, default: TrainConfig | None = None) -> TrainConfig:
        """Build from ``to_dict`` output or a config file's table, on top of ``default``
        (the recipe of the table's ``env.task`` or ``gym_id`` if not given): a nested
        table (``env``, ``env.reward``, ``ppo``, ...) changes only the keys it names. An
        unknown key at any depth is an error naming it."""
        if default is None:
            env = data.get("env", {})
            task = env.get("task", "lift") if isinstance(env, dict) else "lift"
            default = recipe(data.get("gym_id") or get_task(task).env_id)
        return build(default, data)

    @classmethod
    def from_file(cls, path: str | Path) -> TrainConfig:
        """Read a JSON (``.json``) or TOML file of config fields (``[env]``, ``[ppo]`` as
        tables). A TOML file's ``base = "FILE"`` (relative to it) is read first and this
        file's keys change it; tables merge key by key."""
        return cls.from_dict(read_table(Path(path)))


def build(default, data: dict, where: str = ""):
    """``default`` (a dataclass instance) with the keys of ``data`` changed, nested
    tables into nested dataclasses, lists into tuples: the one reader of config files,
    sweep grids and saved configs (flags go through tyro onto the same dataclasses, and
    every value through their validation). An unknown key is an error naming its path."""
    if not isinstance(data, dict):
        raise ValueError(f"{where or 'config'} must be a table, got {data!r}")
    kind = type(default)
    known = {f.name for f in fields(kind)}
    unknown = sorted(set(data) - known)
    if unknown:
        name = f"{where.rstrip('.')} " if where else "training "
        raise ValueError(f"unknown {name}option(s) {unknown}; valid: {sorted(known)}")
    changes = {}
    for key, value in data.items():
        current = getattr(default, key)
        if isinstance(value, dict):
            if not is_dataclass(current):  # an optional one, unset: ``Layout | None``
                current = _dataclass_of(typing.get_type_hints(kind)[key])
            if current is not None:
                value = build(current, value, f"{where}{key}.")
        elif isinstance(value, list):
            value = _tuples(value)
        changes[key] = value
    return replace(default, **changes)


def _dataclass_of(hint) -> object | None:
    """A default instance of the dataclass a field's type names, if any."""
    return next((arg() for arg in typing.get_args(hint) or (hint,) if is_dataclass(arg)), None)


def _tuples(value):
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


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
    return merged_tables(read_table(base_path, (*seen, path.resolve())), data)


def leaves(table: dict, where: str = "") -> dict:
    """A nested table's values by dotted key (``ppo.cost_lim``)."""
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(leaves(value, f"{where}{key}."))
        else:
            out[f"{where}{key}"] = value
    return out


def merged_tables(base: dict, data: dict) -> dict:
    """``base`` with ``data``'s keys, tables merged key by key at every depth."""
    out = dict(base)
    for key, value in data.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged_tables(out[key], value)
        else:
            out[key] = value
    return out


PLACE_ENV = replace(
    LIFT_ENV,
    task="place",
    goal_after_grip=True,
    reward=replace(LIFT_REWARD, task_precision=0.0, phase_task=True, place_height=0.15),
    validation=ValidationConfig(hold_drift=0.02),
    grip=replace(LIFT_ENV.grip, auto_release=0.03, hold_still=0),
    randomize=Randomize(),
)
"""Place's recipe's env, the stage after its pick; Lift's but for: the cube alone in
training and no hold while the fingers close (Place's recipe is measured so, deployed
with the hold; its pick follows it); a held grip that tolerates 2 cm of drift; the
fingers opening by themselves 3 cm over the shelf; the task's distance paid in every
phase; the goal hidden until the grip (the frozen pick learned without it)."""
PLACE_RECIPE = {
    "env": PLACE_ENV,
    "curriculum": Curriculum(holding=0.25, route=0.3, air=0.2),
    "max_ep_len": 150,
    "demos": DemosConfig(episodes=100),
    "select": SelectConfig(last=0),
    "ppo": replace(RECIPE_PPO, mean_penalty=1.0, penalty_init=0.1, reward_scale=0.1),
}
"""Place's recipe (:func:`safegrasp.stages.stages` trains the pick first, Lift's recipe
in Place's scene, and reuses it frozen): :data:`PLACE_ENV`, 150-step episodes, the
carry and release cloned from the scripted controller and the cloning kept in every
update, the rewards scaled by 0.1 for the carry's critic; the training starts holding
the object (25%), beside the cabinet (30%) and in the air above the obstacle (20%); the
last epoch's policy the final one (the choice among the last epochs' is measured on Lift
alone)."""
REACH_RECIPE = {
    "env": replace(LIFT_ENV, task="reach", randomize=Randomize()),
    "curriculum": Curriculum(near=0.4),
    "select": SelectConfig(last=0),
}
"""Reach's recipe: Lift's on the cube alone, with near starts only (nothing is held in
Reach), and the last epoch's policy the final one."""


def recipe(env: str = "safegrasp/PandaLift-v0") -> TrainConfig:
    """The default config of Gymnasium id ``env``: Lift's recipe (the field defaults),
    Place's (:data:`PLACE_RECIPE`) or Reach's; another Gymnasium id trains a flat policy
    on its raw observation."""
    recipes = {"lift": {}, "place": PLACE_RECIPE, "reach": REACH_RECIPE}
    if env.startswith("safegrasp/"):
        return TrainConfig(**recipes[task_of(env)])
    return TrainConfig(gym_id=env, policy="flat", normalize_obs=False)


def load_config(run_dir: Path) -> TrainConfig:
    """The config a run was trained with, from its checkpoint (or config.json)."""
    run_dir = Path(run_dir)
    for name in (FINAL, CHECKPOINT):
        if (run_dir / name).is_file():
            return TrainConfig.from_dict(load_checkpoint(run_dir / name)["config"])
    if (run_dir / "config.json").is_file():
        return TrainConfig.from_dict(json.loads((run_dir / "config.json").read_text()))
    raise CheckpointError(f"{run_dir} holds no run (no {FINAL}, {CHECKPOINT} or config.json)")
