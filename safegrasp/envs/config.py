"""Typed, validated configuration of the safe-manipulation environments.

One :class:`Layout` per task holds the scene and its randomisation ranges;
:class:`RewardConfig` names every reward weight; :class:`EnvConfig` ties them
together. A wrong value raises ``ValueError`` naming the field and what is
allowed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from safegrasp.envs.hazard import HAZARDS, PersonConfig
from safegrasp.envs.randomize import Randomize
from safegrasp.grasp import PROCESSES
from safegrasp.grasp.gripping import GripConfig
from safegrasp.grasp.validation import ValidationConfig
from safegrasp.sim.objects import get_spec
from safegrasp.sim.panda import PandaConfig
from safegrasp.sim.world import GRAVITY, PhysicsConfig

TASKS = ("reach", "lift", "place")
OBS_MODES = ("paper", "full")
START_OPTIONS = ("start_near", "start_holding", "start_route", "start_air")
"""The start-state curricula (:mod:`safegrasp.envs.starts`): probabilities of one draw."""

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Layout:
    """Where things are at reset (world frame, m) and how much they vary (uniform +-)."""

    ee_start: Vec3 = (0.45, -0.25, 0.28)
    """End-effector position at reset."""
    object_center: Vec2 = (0.50, 0.08)
    """Centre of the object's spawn region (x, y)."""
    object_range: Vec2 = (0.04, 0.04)
    """Half-widths of the object's spawn region (x, y)."""
    object_yaw_range: float = 1.5707963
    """Object yaw is uniform in +- this, rad (a half turn in all)."""
    obstacle_center: Vec2 = (0.48, -0.08)
    """Centre of the obstacle's footprint (x, y): between the start and the object."""
    obstacle_range: Vec2 = (0.02, 0.02)
    """Half-widths of the obstacle's random shift (x, y)."""
    obstacle_size: Vec3 = (0.10, 0.03, 0.18)
    """Obstacle extents (x, y, height): a forearm-sized plate the straight path crosses."""
    cabinet_center: Vec2 = (0.42, 0.34)
    """Centre of the cabinet's shelf (x, y); only built for the place task."""
    cabinet_inner: Vec2 = (0.22, 0.2)
    """Inner extents of the shelf (x, y)."""
    shelf_height: float = 0.06
    """Height of the shelf's surface above the table."""
    cabinet_wall: float = 0.04
    """Height of the cabinet's walls above the shelf."""

    def __post_init__(self) -> None:
        for name in ("object_range", "obstacle_range", "obstacle_size", "cabinet_inner"):
            if any(v < 0 for v in getattr(self, name)):
                raise ValueError(f"layout.{name}={getattr(self, name)!r} must be >= 0")
        if min(self.obstacle_size) <= 0:
            raise ValueError(f"layout.obstacle_size={self.obstacle_size!r} must be > 0")
        if not (0 <= self.object_yaw_range <= 3.1416):
            raise ValueError(
                f"layout.object_yaw_range={self.object_yaw_range!r} must be in [0, pi]"
            )


LIFT_LAYOUT = Layout()
PLACE_LAYOUT = Layout(
    ee_start=(0.45, -0.20, 0.28),
    object_center=(0.50, -0.02),
    object_range=(0.04, 0.03),
    obstacle_center=(0.46, 0.17),
    obstacle_size=(0.12, 0.03, 0.15),
)
"""In the place task the obstacle stands between the object and the cabinet."""
LAYOUTS = {"lift": LIFT_LAYOUT, "place": PLACE_LAYOUT}
"""The layouts by name (``TrainConfig.layout``): a task can be trained in another's
scene (Lift in Place's: the pick of Place, without the cabinet)."""


DISTANCE_CAP = 5.0
"""The distance terms are ``-min(distance_weight * dis, DISTANCE_CAP)`` (the paper's 5)."""
PREGRASP_HEIGHT = 0.05
"""Height (m) above the grasp point from which coming down is free (see
:func:`safegrasp.envs.rewards.approach_distance`)."""
SLIP_STEPS = 3
"""Steps of one-finger contact before it counts as persistent slip."""


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the paper's multi-step dense reward (§5.1), all named.

    Why finishing beats stalling: every per-step term is <= 0 (the distance
    term, the slip and push penalties) and every positive term is paid at most once per
    episode (first two-finger contact, first validated grip, success), and
    success ends the episode. Any policy that stalls collects the same one-off
    bonuses at best, minus a non-positive amount each step, and never the
    success bonus; so finishing the task as soon as possible is the optimum.
    """

    distance_weight: float = 1.0
    """Per metre of remaining distance; the paper's 0.1 with distance in cm."""
    low_approach: float = 2.0
    """Extra distance per metre of horizontal offset at the grasp point's height
    (fading to 0 at ``PREGRASP_HEIGHT``): the approach from above."""
    precision: float = 0.5
    """Weight of the near-goal term ``-precision * tanh(dis_approach / precision_scale)``
    (ours): the linear distance alone changes by a hundredth per centimetre, too little
    against the action noise to pull a policy the last few centimetres onto the grasp."""
    precision_scale: float = 0.02
    """Distance (m) over which the near-goal term rises to 76% of its weight."""
    task_precision: float = 0.0
    """Weight of a near-goal term for the object, added to the ``task`` term:
    ``-task_precision * tanh(dis_task / task_precision_scale)`` (ours, like
    ``precision`` for the end effector; for Place's carry, whose linear distance
    alone is a hundredth per centimetre). 0: the paper's linear distance only."""
    task_precision_scale: float = 0.05
    """Distance (m) over which the object's near-goal term rises to 76% of its weight."""
    place_height: float = 0.06
    """Place: height (m) above the goal from which the object comes down onto the
    shelf; its distance to the goal is the same funnel (over the cabinet's wall)."""
    low_place: float = 2.0
    """Place: the funnel's ``low_approach`` for the object's way to the goal, so that
    the approach can go without its funnel (``low_approach 0``) while the object
    still comes down onto the shelf from above rather than through the wall."""
    first_contact: float = 2.0
    """Paid once, the first time both fingers touch the object (paper: +2)."""
    stable_contact: float = 3.0
    """Paid once, the first time the grip is validated (paper: +3)."""
    slip: float = -2.0
    """Per step of persistent one-finger contact while the fingers close (paper: -2)."""
    contact_lost: float = -1.0
    """When an established (validated) grip is lost (paper: -1)."""
    success: float = 5.0
    """Paid once when the task is done: lifted above the threshold (paper: +5) or placed."""
    push: float = -0.5
    """Per step and per metre the object has been pushed (horizontally) from where it
    stood, until the first validated grip (ours, not the paper's: without it the
    policies came down beside the object and shoved it away, where the moving grasp
    point kept the distance term from ever saying so)."""

    phase_task: bool = False
    """Hierarchical training: the approach and grasp phases also pay the ``task``
    distance, so that waiting costs in every phase. Without it their terms are all 0
    at the grasp point, and some learned grasp networks waited there with the
    fingers open for the rest of the episode (Place's recipe sets it)."""

    def __post_init__(self) -> None:
        if min(self.distance_weight, self.low_approach, self.low_place) < 0:
            raise ValueError(
                f"distance_weight={self.distance_weight!r}, low_approach="
                f"{self.low_approach!r} and low_place={self.low_place!r} must be >= 0"
            )
        if self.slip > 0 or self.contact_lost > 0 or self.push > 0:
            raise ValueError(
                f"slip={self.slip!r}, contact_lost={self.contact_lost!r} and push="
                f"{self.push!r} must be <= 0 "
                "(a positive per-step term would pay for stalling)"
            )
        if self.precision < 0 or self.precision_scale <= 0:
            raise ValueError(
                f"precision={self.precision!r} must be >= 0 and precision_scale="
                f"{self.precision_scale!r} > 0"
            )
        if self.task_precision < 0 or self.task_precision_scale <= 0:
            raise ValueError(
                f"task_precision={self.task_precision!r} must be >= 0 and "
                f"task_precision_scale={self.task_precision_scale!r} > 0"
            )


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines one environment instance."""

    task: str = "lift"
    """One of "reach", "lift", "place"."""
    object: str = "cube"
    """A shipped object's name (cube, tea_box, teacup, soap, remote, the household
    objects of ``safegrasp/objects``) or the path of an object file (``.toml``)."""
    obs_mode: str = "paper"
    """"paper": the 8-dim vector; "full": plus the Grasp Mechanics features."""
    grasp_mechanics: tuple[str, ...] = PROCESSES
    """Processes switched on; geometry off also turns off orientation and targeting."""
    action_scale: float = 0.03
    """End-effector displacement per unit action per step, m (0.72 m/s at most)."""
    workspace_low: Vec3 = (0.25, -0.40, 0.012)
    """Lower corner of the end-effector's allowed box, m."""
    workspace_high: Vec3 = (0.75, 0.45, 0.45)
    """Upper corner of the end-effector's allowed box, m."""
    lift_height: float = 0.08
    """The object's lowest point must rise this far above the table, m."""
    reach_tolerance: float = 0.02
    """Reach succeeds within this distance of the grasp point, m."""
    layout: Layout | None = None
    """Scene layout; None takes the task's default."""
    start_near: float = 0.0
    """Probability that a reset puts the open gripper just above the object instead
    of at ``layout.ee_start``: a start-state curriculum for training, so the last
    centimetres of the approach and the grasp get data before the learner finds
    its way over the obstacle. 0 (the paper's single start) for evaluation. The
    start curricula (``START_OPTIONS``) are one draw and sum to at most 1; see
    :mod:`safegrasp.envs.starts`."""
    start_holding: float = 0.0
    """Probability that a reset starts with the object already held: picked up where it
    stands by the env's own steps and lifted ``HOLD_LIFT`` (the episode's counters and
    cost then start from zero; the one-off contact bonuses count as paid). A
    curriculum for the lift of Lift and the carry and
    release of Place; 0 for evaluation."""
    start_route: float = 0.0
    """Place only: probability that a reset starts with the object held beside the
    cabinet, past the obstacle's ends, 6-16 cm above the table (the carry's last
    part; a reverse curriculum for the carry); 0 for evaluation."""
    start_air: float = 0.0
    """Place only: probability that a reset starts with the object held anywhere in the
    air above the obstacle, between the pick and the cabinet and past both
    (:data:`safegrasp.envs.starts.AIR_BOX`): picked up where it stands and carried
    there by the env's own steps. Exploring starts for the carry: its whole field, the
    overshoots too, gets data, not only the states its own policy visits; 0 for
    evaluation."""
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
    open hand below the pre-grasp height, nothing held, no closer by 5 mm;
    :meth:`safegrasp.envs.phases.Coordinator.stalled`) is given up within the step:
    the end effector backs off, up and over to ``RETRY_HEIGHT`` above the grasp point
    (position targeting's), and the coordinator counts a retry. The back-off's control
    periods count in ``info["control_periods"]``. 0: off, the paper's."""
    goal_after_grip: bool = False
    """The goal offsets of the full observation (``goal_offset_*``) read 0 while the
    grip is not validated: the approach and the grasp then see nothing of where the object
    is to go, so a pick learned on one task's goal works unchanged on another's
    (frozen skill reuse, ``TrainConfig.freeze_reused``). False: always shown."""
    randomize: Randomize = field(default_factory=Randomize)
    """Domain randomisation of every reset (off by default; a training option)."""
    hazard: str = "static"
    """What the cost keeps the robot from: "static", the plate of ``layout.obstacle_*``
    (a touch costs), or "moving", a person's arm reaching in and out
    (:mod:`safegrasp.envs.hazard`; coming within its separation distance costs too)."""
    person: PersonConfig = field(default_factory=PersonConfig)
    """The moving arm's path and separation (``hazard = "moving"`` only)."""
    phase_rewards: bool = False
    """Reward only the terms of the phase that acted (hierarchical training; see
    :data:`safegrasp.envs.rewards.PHASE_TERMS`); False: the paper's flat sum."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    panda: PandaConfig = field(default_factory=PandaConfig)
    grip: GripConfig = field(default_factory=GripConfig)
    validation: ValidationConfig = field(default_factory=ValidationConfig)

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ValueError(f"unknown task {self.task!r}; choose one of {list(TASKS)}")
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
        starts = {n: getattr(self, n) for n in START_OPTIONS}
        for name, p in starts.items():
            if not (0.0 <= p <= 1.0):
                raise ValueError(f"{name}={p!r} must be a probability in [0, 1]")
        if sum(starts.values()) > 1.0:
            given = " + ".join(f"{n}={p!r}" for n, p in starts.items())
            raise ValueError(f"{given} must be <= 1 (they are probabilities of one draw)")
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
        for name in ("start_route", "start_air"):
            if getattr(self, name) and self.task != "place":
                raise ValueError(
                    f"{name}={getattr(self, name)!r} needs the place task (got {self.task!r})"
                )
        if self.layout is None:
            object.__setattr__(
                self, "layout", PLACE_LAYOUT if self.task == "place" else LIFT_LAYOUT
            )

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
