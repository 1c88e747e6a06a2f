"""Typed, validated configuration of the safe-manipulation environments.

:class:`EnvConfig` ties together the task (:mod:`safegrasp.envs.tasks`), its scene
(:class:`~safegrasp.envs.layout.Layout`), the reward's weights
(:class:`~safegrasp.envs.rewards.RewardConfig`) and the rest. A wrong value raises ``ValueError`` naming the field and what is
allowed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from safegrasp.envs.hazard import HAZARDS, PersonConfig
from safegrasp.envs.layout import LAYOUTS, Layout, Vec3
from safegrasp.envs.randomize import Randomize
from safegrasp.envs.rewards import RewardConfig
from safegrasp.envs.tasks import get_task
from safegrasp.files import FileOnly
from safegrasp.grasp import PROCESSES
from safegrasp.grasp.gripping import GripConfig
from safegrasp.grasp.validation import ValidationConfig
from safegrasp.sim.objects import get_spec
from safegrasp.sim.panda import PandaConfig
from safegrasp.sim.world import GRAVITY, PhysicsConfig

OBS_MODES = ("paper", "full")


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines one environment instance."""

    task: str = "lift"
    """A registered task (``safegrasp.envs.tasks.TASKS``): "reach", "lift", "place"."""
    object: str = "cube"
    """A shipped object's name (cube, tea_box, teacup, soap, remote, the household
    objects of ``safegrasp/objects``) or the path of an object file (``.toml``)."""
    obs_mode: str = "paper"
    """"paper": the 8-dim vector; "full": plus the Grasp Mechanics features."""
    grasp_mechanics: tuple[str, ...] = PROCESSES
    """Processes switched on; geometry off also turns off orientation and targeting."""
    action_scale: FileOnly[float] = 0.03
    """End-effector displacement per unit action per step, m (0.72 m/s at most)."""
    workspace_low: FileOnly[Vec3] = (0.25, -0.40, 0.012)
    """Lower corner of the end-effector's allowed box, m."""
    workspace_high: FileOnly[Vec3] = (0.75, 0.45, 0.45)
    """Upper corner of the end-effector's allowed box, m."""
    lift_height: FileOnly[float] = 0.08
    """The object's lowest point must rise this far above the table, m."""
    reach_tolerance: FileOnly[float] = 0.02
    """Reach succeeds within this distance of the grasp point, m."""
    layout: FileOnly[Layout | str | None] = None
    """Scene layout: a :class:`Layout`, the name of one (``LAYOUTS``: a task can be
    trained in another's scene, as Place's pick learns Lift in Place's), or None for
    the task's own; :attr:`scene` is the one built."""
    guard_descent: float = 0.0
    """If > 0: while the object is not held and the fingers are not closing, the
    end-effector target stays above the object's top (fingertips clear) unless it
    is within this horizontal distance (m) of the grasp point, so the fingers come
    down around the object, not onto or beside it
    (:func:`safegrasp.grasp.targeting.guard_descent`). 0: off, the paper's."""
    guard_slide: float = 0.0
    """If > 0 (needs ``guard_descent``): a target below the guard's floor within this
    horizontal distance (m) of the grasp point also moves toward it horizontally, as
    far as it lies below the floor, so a hand pushing down beside the grasp point
    slides over it and centres itself going down
    (:func:`safegrasp.grasp.targeting.guard_descent`). 0: off."""
    retry_stall: int = 0
    """If > 0: an approach that has stalled for this many steps before any grip (the
    open hand below the pre-grasp height, nothing held, no closer by 5 mm, and no
    person's arm in the workspace to wait for;
    :meth:`safegrasp.envs.phases.Coordinator.stalled`) is given up within the step:
    the end effector backs off, up and over to ``RETRY_HEIGHT`` above the grasp point
    (position targeting's), and the coordinator counts a retry. The back-off's control
    periods count in ``info["control_periods"]``. 0: off, the paper's."""
    goal_after_grip: FileOnly[bool] = False
    """The goal offsets of the full observation (``goal_offset_*``) read 0 while the
    grip is not validated: the approach and the grasp then see nothing of where the object
    is to go, so a pick learned on one task's goal works unchanged on another's
    (frozen skill reuse, ``TrainConfig.freeze_reused``). False: always shown."""
    randomize: FileOnly[Randomize] = field(default_factory=Randomize)
    """Domain randomisation of every reset (off by default; a training option)."""
    hazard: FileOnly[str] = "static"
    """What the cost keeps the robot from: "static", the plate of ``layout.obstacle_*``
    (a touch costs), or "moving", a person's arm reaching in and out
    (:mod:`safegrasp.envs.hazard`; coming within its separation distance costs too)."""
    person: FileOnly[PersonConfig] = field(default_factory=PersonConfig)
    """The moving arm's path and separation (``hazard = "moving"`` only)."""
    phase_rewards: FileOnly[bool] = False
    """Reward only the terms of the phase that acted (hierarchical training; see
    :data:`safegrasp.envs.rewards.PHASE_TERMS`); False: the paper's flat sum."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    physics: FileOnly[PhysicsConfig] = field(default_factory=PhysicsConfig)
    panda: FileOnly[PandaConfig] = field(default_factory=PandaConfig)
    grip: FileOnly[GripConfig] = field(default_factory=GripConfig)
    validation: FileOnly[ValidationConfig] = field(default_factory=ValidationConfig)

    def __post_init__(self) -> None:
        get_task(self.task)  # a clear error for an unknown one
        spec = get_spec(self.object)  # a shipped name or a file; a clear error otherwise
        hold = 2 * spec.friction * self.grip.max_force  # the fingers' friction at full force
        if spec.mass * GRAVITY > hold:
            raise ValueError(
                f"object {self.object!r}: mass={spec.mass!r} kg weighs {spec.mass * GRAVITY:.1f} N; "
                f"the gripper holds at most {hold:.1f} N (2 x friction {spec.friction:g} x "
                f"max_force {self.grip.max_force:g} N)"
            )
        if self.hazard not in HAZARDS:
            raise ValueError(f"unknown hazard {self.hazard!r}; choose one of {list(HAZARDS)}")
        if self.obs_mode not in OBS_MODES:
            raise ValueError(f"unknown obs_mode {self.obs_mode!r}; choose one of {list(OBS_MODES)}")
        if isinstance(self.grasp_mechanics, str):
            raise ValueError(
                f"grasp_mechanics={self.grasp_mechanics!r} must be a tuple of names from {list(PROCESSES)}"
            )
        bad = [g for g in self.grasp_mechanics if g not in PROCESSES]
        if bad:
            raise ValueError(f"unknown grasp_mechanics {bad}; allowed: {list(PROCESSES)}")
        object.__setattr__(self, "grasp_mechanics", tuple(self.grasp_mechanics))
        if not (0.0 < self.action_scale <= 0.1):
            raise ValueError(f"action_scale={self.action_scale!r} must be in (0, 0.1] m")
        if any(lo >= hi for lo, hi in zip(self.workspace_low, self.workspace_high, strict=True)):
            raise ValueError(
                f"workspace_low={self.workspace_low!r} must be below workspace_high={self.workspace_high!r}"
            )
        if not (0.0 < self.lift_height < self.workspace_high[2]):
            raise ValueError(
                f"lift_height={self.lift_height!r} must be in (0, {self.workspace_high[2]})"
            )
        if not (isinstance(self.retry_stall, int) and 0 <= self.retry_stall <= 100):
            raise ValueError(
                f"retry_stall={self.retry_stall!r} must be an integer in [0, 100] steps"
            )
        if not (0.0 <= self.guard_descent <= 0.1):
            raise ValueError(f"guard_descent={self.guard_descent!r} must be in [0, 0.1] m")
        if not (0.0 <= self.guard_slide <= 0.1) or (self.guard_slide and not self.guard_descent):
            raise ValueError(
                f"guard_slide={self.guard_slide!r} must be in [0, 0.1] m, and > 0 only with "
                f"guard_descent > 0 (got guard_descent={self.guard_descent!r})"
            )
        if isinstance(self.layout, str) and self.layout not in LAYOUTS:
            raise ValueError(f"layout={self.layout!r}; allowed: {list(LAYOUTS)} or a table")

    @property
    def scene(self) -> Layout:
        """The :class:`Layout` the env builds: ``layout``, the one it names, or the task's."""
        if isinstance(self.layout, Layout):
            return self.layout
        return LAYOUTS[self.layout] if self.layout else get_task(self.task).layout

    @property
    def trained_on(self) -> str:
        """What a training run on this config sees: the object's name, or "randomised
        objects" when each reset draws a new one (none of the named ones)."""
        return "randomised objects" if self.randomize.active else self.object

    def uses(self, process: str) -> bool:
        """True if Grasp Mechanics process ``process`` is on (after its dependencies)."""
        if process in ("orientation", "targeting") and "geometry" not in self.grasp_mechanics:
            return False
        return process in self.grasp_mechanics

    @classmethod
    def from_kwargs(cls, **kwargs) -> EnvConfig:
        """Build from keyword arguments; an unknown name is an error listing the valid ones."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(kwargs) - names)
        if unknown:
            raise ValueError(f"unknown environment option(s) {unknown}; valid: {sorted(names)}")
        return cls(**kwargs)
