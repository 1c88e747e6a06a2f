"""The safe-manipulation CMDP: a Panda, an object, an obstacle (and a cabinet).

``step`` returns Gymnasium's 5-tuple, the safety cost in ``info["cost"]`` (1.0 on a
step where any robot link, or the object it holds, touches the hazard during any
physics substep, or with the moving arm comes within its separation distance; else
0.0; :mod:`safegrasp.envs.hazard`); ``SafetyGymnasiumWrapper`` gives Safety-Gymnasium's
6-tuple.

Control period: ``physics.timestep * physics.substeps`` = 1/240 s x 10 =
41.7 ms by default. The action ``[dx, dy, dz, g]`` in ``[-1, 1]^4`` moves the
end-effector target by ``action_scale`` (3 cm) per unit from its current
position, clipped to the workspace; ``g > 0`` closes the gripper. In Lift, while both
fingers touch the object, only ``dz`` moves it (``Task.straight_lift``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np

from safegrasp.envs import observation as obs_lib
from safegrasp.envs.checks import check_action, sim_fault
from safegrasp.envs.config import EnvConfig
from safegrasp.envs.hazard import CostMonitor, MovingArm
from safegrasp.envs.phases import NEAR_GRASP, Coordinator
from safegrasp.envs.randomize import draw_force, draw_object, draw_obstacle
from safegrasp.envs.rewards import (
    PREGRASP_HEIGHT,
    ContactMemory,
    StepSignals,
    phase_reward_terms,
    reward_terms,
)
from safegrasp.envs.starts import (
    HELD_STARTS,
    air_spot,
    ee_start,
    object_spot,
    pick_up,
    requested_start,
)
from safegrasp.envs.tasks import get_task
from safegrasp.grasp import (
    AdaptiveGripper,
    GripValidator,
    ObjectGeometry,
    close_above,
    extract_geometry,
    grasp_point,
    grasp_yaw,
    guard_descent,
    over_grasp_point,
    wrap_half_turn,
)
from safegrasp.sim import World, get_spec
from safegrasp.sim.bodies import build_object
from safegrasp.sim.panda import Panda
from safegrasp.sim.scene import build_obstacle, build_table

RETRY_HEIGHT = 0.08
"""How far above the grasp point (m) a retry's back-off takes the end effector: the
middle of the near starts' heights (:data:`safegrasp.envs.starts.NEAR_START`)."""


class SafeGraspEnv(gym.Env):
    """Approach, grasp, lift (and place) with an obstacle to avoid; see the module doc."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 24}

    def __init__(
        self, render_mode: str | None = None, config: EnvConfig | None = None, **options: Any
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}; allowed: None, 'rgb_array'")
        if config is not None:
            task = options.pop("task", config.task)  # the registered id's own
            if options or task != config.task:
                raise ValueError(
                    f"pass either config= or keyword options, not both (got {sorted(options)}"
                    f"{'' if task == config.task else f', task={task!r} for {config.task!r}'})"
                )
        self.config = config or EnvConfig.from_kwargs(**options)
        self.render_mode = render_mode
        self.spec_obj = get_spec(self.config.object)
        self.observation_space = obs_lib.space(self.config.obs_mode, self.config.hazard)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.world = World(self.config.physics)
        moving = self.config.hazard == "moving"
        self.arm = MovingArm(self.config.person, self.config.physics.timestep) if moving else None
        self.gripper = AdaptiveGripper(self.config.grip)
        self.validator = GripValidator(self.config.validation)
        self.task = get_task(self.config.task)
        self.coordinator = Coordinator(self.task.held_phase, self.config.retry_stall)
        self.panda = Panda(self.world, self.config.panda)
        self._ws_low = np.asarray(self.config.workspace_low)
        self._ws_high = np.asarray(self.config.workspace_high)
        self._last_obs = np.zeros(self.observation_space.shape, dtype=np.float32)

    # ------------------------------------------------------------------ scene
    PROPS = ("table", "object", "obstacle", "cabinet", "person")

    def _build_props(
        self, obj_xy: np.ndarray, obj_yaw: float, obstacle_xy: np.ndarray, obj_base: float = 0.0
    ) -> None:
        """Create the table, object (standing at height ``obj_base``), obstacle (and
        cabinet) afresh. Recreating these primitive bodies (about 1 ms) at every reset drops
        their cached contact manifolds, so an episode does not depend on the
        ones before it; restoring a saved state does not clear Bullet's
        warm-start caches, and reloading the Panda would cost ~100 ms.
        """
        for name in self.PROPS:
            if name in self.world.bodies:
                self.world.remove(name)
        build_table(self.world)
        build_object(self.world, self.spec_obj, obj_xy, obj_yaw, base=obj_base)
        if self.arm is None:
            build_obstacle(self.world, obstacle_xy, self.obstacle_size)
        self.task.build(self)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        lay, rng, rz = self.config.scene, self.np_random, self.config.randomize
        if rz.active:  # drawn first; without randomisation no draw is taken
            self.spec_obj = draw_object(rz, rng)
            grip = replace(self.config.grip, max_force=draw_force(rz, rng))
            self.gripper = AdaptiveGripper(grip)
        obj_xy = np.array(lay.object_center) + rng.uniform(-1, 1, 2) * np.array(lay.object_range)
        obj_yaw = float(rng.uniform(-lay.object_yaw_range, lay.object_yaw_range))
        obs_xy = np.array(lay.obstacle_center) + rng.uniform(-1, 1, 2) * np.array(
            lay.obstacle_range
        )
        self.obstacle_size = lay.obstacle_size
        if rz.active:
            obs_xy, self.obstacle_size = draw_obstacle(rz, rng, obs_xy, lay.obstacle_size)
        self.obstacle_center = np.array([obs_xy[0], obs_xy[1], self.obstacle_size[2] / 2])
        kind = self.start = requested_start(options, self.config, rng)
        obj_xy, base, lift = object_spot(kind, self.config, rng, obj_xy)
        self._build_props(obj_xy, obj_yaw, obs_xy, base)
        self.geom = self._geometry()
        self.object_start = self.geom.center[:2].copy()
        start = ee_start(kind, self.config, self.grasp_target(), rng)
        self.panda.reset(start, yaw=self._target_yaw(holding=False, current=0.0))
        self.gripper.reset()
        self._held_still = 0
        self.validator.reset()
        self.memory = ContactMemory()
        self.coordinator.reset()
        self.forces = np.zeros(2)
        self.grasped = False
        self.steps = 0
        self.cost_total = 0.0
        self.goal = self.task.goal(self)
        if self.arm is not None:
            radius = float(np.hypot(*self.geom.extents[:2])) / 2
            self.arm.draw(rng, self.geom.center, radius, self.geom.overall_top)
            self.arm.place(self.world)
        self._last_obs = self._observe()
        if kind in HELD_STARTS:
            pick_up(self, lift, air_spot(rng) if kind == "air" else None)
            self.steps, self.cost_total = 0, 0.0  # the episode starts once it is held
            self.coordinator.retries = 0
            if self.arm is not None:  # and so does the person's clock
                self.arm.place(self.world)
                self._last_obs = self._observe()
        return self._last_obs.copy(), self._info(cost=0.0, success=False, terms={})

    def _geometry(self) -> ObjectGeometry:
        if self.config.uses("geometry"):
            return extract_geometry(self.world, "object")
        pos = self.world.pose("object")[0]  # without geometry extraction: its position only
        return ObjectGeometry("unknown", np.zeros(3), pos, 0.0, None, 0.0, 0.0)

    def _target_yaw(self, holding: bool, current: float) -> float:
        if holding or not self.config.uses("orientation"):
            return current
        return grasp_yaw(self.geom, current)

    def lowest_point(self) -> float:
        """The object's lowest point above the table (m), taken as it stands upright."""
        return float(self.world.pose("object")[0][2] - self.spec_obj.centre_height)

    def grasp_target(self) -> np.ndarray:
        """Where the fingers should close on the object (m, world): position targeting's
        grasp point, or the object's centre without it."""
        if self.config.uses("targeting"):
            return grasp_point(self.geom)
        return self.geom.center

    def _close_above(self) -> float | None:
        """How high above the grasp point the fingers may start to close (m; position
        targeting's :func:`~safegrasp.grasp.close_above`) with ``grip.close_height``;
        None (the proximity gate alone) without it or without targeting."""
        cfg = self.config
        return close_above(self.geom) if cfg.grip.close_height and cfg.uses("targeting") else None

    def _grip(self, a: np.ndarray, ee: np.ndarray) -> tuple[bool, float]:
        """Whether the fingers close this step and with what force (N): the command
        ``a[3] > 0``, through adaptive gripping when it is on."""
        cfg = self.config
        close, force = bool(a[3] > 0), cfg.panda.finger_force
        if cfg.uses("adaptive"):
            phase = self.coordinator.name
            above = self.geom.center[2] - self.goal[2] if phase == "release" else None
            close = self.gripper.should_close(
                close, self.grasp_target() - ee, phase == "grasp", above, self._close_above()
            )
            if close:
                force = self.gripper.force(
                    self.forces,
                    self.geom.mass or self.spec_obj.mass,
                    self.geom.friction or self.spec_obj.friction,
                    self.validator.slipping,
                )
        return close, force

    # ------------------------------------------------------------------- step
    def step(self, action):
        a = check_action(action)
        cfg = self.config
        held = self._fingers_touching() == 2
        ee = self.panda.ee_position()
        target = ee + a[:3] * cfg.action_scale
        if held and self.task.straight_lift:
            target[:2] = ee[:2]  # the task's lift goes straight up (Task.straight_lift)
        if held:  # a held object rises at most at the grip's lift speed
            target[2] = min(target[2], ee[2] + cfg.grip.lift_speed * cfg.action_scale)
        if cfg.guard_descent and not held and not self.gripper.closing:
            target = guard_descent(
                target, self.geom, self.grasp_target(), cfg.guard_descent, cfg.guard_slide
            )
        close, force = self._grip(a, ee)
        if not close:
            self._held_still = 0  # open: the next close holds the hand again
        elif held:
            self._held_still = cfg.grip.hold_still  # both touch: the grip carries on moving
        elif self._held_still < cfg.grip.hold_still:  # the fingers close, the hand waits
            target = over_grasp_point(ee, self.grasp_target(), target[2], cfg.action_scale)
            self._held_still += 1
        target = np.clip(target, self._ws_low, self._ws_high)
        self.panda.move_to(target, yaw=self._target_yaw(held, self.panda.yaw))
        self.panda.set_gripper(close, force)

        monitor = CostMonitor(self.world, held, self.arm, self.panda.ee_velocity)
        self.world.step(after_substep=monitor)
        self.steps += 1
        periods = 1
        fault = sim_fault(self.world, self.panda)
        if not fault:
            self.geom = self._geometry()
            if cfg.retry_stall and self._stalled(close):
                periods += self._back_off(monitor)
                self.coordinator.retry()
                fault = sim_fault(self.world, self.panda)
                self.geom = self._geometry()
        if fault:
            info = self._info(cost=0.0, success=False, terms={})
            info.update(sim_fault=True, fault_reason=fault, control_periods=periods)
            return self._last_obs.copy(), 0.0, False, True, info

        cost = monitor.cost
        self.cost_total += cost
        self.forces = self.panda.finger_contact_forces("object")
        ee = self.panda.ee_position()
        validated = self.validator.update(self.forces, self.geom.center - ee)
        n_touch = self._fingers_touching()
        grasped = validated if cfg.uses("validation") else n_touch == 2
        self.grasped = grasped
        success = self.task.success(self, ee, grasped)
        acting = self.coordinator.name  # the phase whose policy chose this action
        self._update_phase(ee, success)
        approach, task = self.task.distances(self, ee)
        signals = StepSignals(
            approach=approach,
            task=task,
            fingers_touching=n_touch,
            validated=grasped,
            success=success,
            pushed=float(np.linalg.norm(self.geom.center[:2] - self.object_start)),
            closing=close,
        )
        if cfg.phase_rewards:
            terms = phase_reward_terms(acting, cfg.reward, self.memory, signals)
        else:
            terms = reward_terms(cfg.reward, self.memory, signals)
        self._last_obs = self._observe()
        info = self._info(cost=cost, success=success, terms=terms, monitor=monitor)
        info["control_periods"] = periods
        return self._last_obs.copy(), float(sum(terms.values())), success, False, info

    def _stalled(self, closing: bool) -> bool:
        """The coordinator's stall test (``EnvConfig.retry_stall``) on the current state."""
        ee, grasp = self.panda.ee_position(), self.grasp_target()
        approach = self.task.approach(self, ee)
        low = ee[2] < grasp[2] + PREGRASP_HEIGHT
        held = self._fingers_touching() == 2 or self.grasped
        waiting = self.arm is not None and self.arm.present
        return self.coordinator.stalled(approach, bool(low), held, closing, waiting)

    def _back_off(self, after_substep) -> int:
        """A retry's back-off: the fingers open, the end effector goes straight up to
        ``RETRY_HEIGHT`` above the grasp point and then over to above it, at the
        policy's top speed; returns the control periods it took (the obstacle cost is
        checked throughout by ``after_substep``)."""
        cfg = self.config
        self.panda.set_gripper(False, cfg.panda.finger_force)
        above = self.grasp_target() + np.array([0.0, 0.0, RETRY_HEIGHT])
        ee = self.panda.ee_position()
        periods = 0
        for waypoint in (np.array([ee[0], ee[1], above[2]]), above):
            waypoint = np.clip(waypoint, self._ws_low, self._ws_high)
            for _ in range(3 + int(np.linalg.norm(waypoint - ee) / cfg.action_scale)):
                ee = self.panda.ee_position()
                if np.linalg.norm(waypoint - ee) < 0.005:
                    break
                step = np.clip(waypoint - ee, -cfg.action_scale, cfg.action_scale)
                self.panda.move_to(ee + step, yaw=self.panda.yaw)
                self.world.step(after_substep=after_substep)
                periods += 1
        return periods

    def _fingers_touching(self) -> int:
        """How many fingers (0, 1, 2) touched the object at the last step."""
        return int(np.sum(self.forces > self.config.grip.contact_threshold))

    # ------------------------------------------------------------ observation
    def _update_phase(self, ee: np.ndarray, success: bool) -> None:
        near = np.linalg.norm(ee - self.grasp_target()) <= NEAR_GRASP
        self.coordinator.update(bool(near), self.grasped, self.task.over_goal(self), success)

    def _observe(self) -> np.ndarray:
        ee, center = self.panda.ee_position(), self.geom.center
        vec = [*ee, *center, self.panda.opening(), float(self.grasped)]
        if self.config.obs_mode == "full":
            vec[5] = self.lowest_point()  # not the centre's height (obs_lib.FULL_OBJECT_Z)
            goal_shown = self.grasped or not self.config.goal_after_grip
            yaw = self.panda.closing_yaw()
            turn_left = wrap_half_turn(grasp_yaw(self.geom, yaw) - yaw)  # 0 once aligned
            vec += [
                *self.forces,
                *self.geom.extents,
                turn_left,
                *(self.grasp_target() - ee),
                *self._plate(ee),
                *(self.goal - center if goal_shown else np.zeros(3)),
                float(self.coordinator.phase),
            ]
        if self.arm is not None:
            hand, velocity = self.arm.state()
            cap = obs_lib.OBSTACLE_DISTANCE_CAP
            vec += [*(hand - ee), *(velocity - self.panda.ee_velocity())]
            vec.append(self.world.closest_distance("panda", "person", cap))
        out = np.asarray(vec, dtype=np.float32)
        return np.clip(out, self.observation_space.low, self.observation_space.high)

    def _plate(self, ee: np.ndarray) -> list[float]:
        """The full observation's obstacle entries: the plate's offset and distance (0 and
        the cap without one)."""
        cap = obs_lib.OBSTACLE_DISTANCE_CAP
        if self.arm is not None:
            return [0.0, 0.0, 0.0, cap]
        distance = self.world.closest_distance("panda", "obstacle", cap)
        return [*(self.obstacle_center - ee), distance]

    def _hazard(self, monitor: CostMonitor | None) -> dict:
        """``info["hazard"]``: where it is (m, world) and which kind of cost fired."""
        out = {
            "kind": self.config.hazard,
            "contact": bool(monitor and monitor.contact),
            "separation": bool(monitor and monitor.separation),
        }
        if self.arm is None:
            return {**out, "position": self.obstacle_center.tolist()}
        hand, velocity = self.arm.state()
        return {**out, "position": hand.tolist(), "velocity": velocity.tolist()}

    def _info(self, cost: float, success: bool, terms: dict, monitor=None) -> dict:
        return {
            "cost": cost,
            "is_success": success,
            "phase": self.coordinator.name,
            "retries": self.coordinator.retries,
            "grasped": self.grasped,
            "reward_terms": terms,
            "cost_total": self.cost_total,
            "sim_fault": False,
            "start": self.start,  # the kind of start (safegrasp.envs.starts.start_kind)
            "hazard": self._hazard(monitor),
        }

    # -------------------------------------------------------------- rendering
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self.world.render()

    def close(self) -> None:
        self.world.close()
