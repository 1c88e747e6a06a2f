"""The Franka Emika Panda from ``pybullet_data`` (``franka_panda/panda.urdf``).

Joint layout of that URDF: 0-6 arm (revolute), 7-8 fixed (flange, hand),
9-10 fingers (prismatic, 0 to 0.04 m each), 11 fixed ``panda_grasptarget``
between the fingertips, which is our end-effector frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.sim.world import World

ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
FINGER_JOINTS = (9, 10)
HAND_LINK = 8
EE_LINK = 11
"""Link index of ``panda_grasptarget``, the point between the fingertip pads."""

FINGER_TRAVEL = 0.04
"""Travel of each finger, m; the gripper opens to 2 x 0.04 = 0.08 m."""
MAX_OPENING = 2 * FINGER_TRAVEL

ARM_REST = (0.0, -0.215, 0.0, -2.57, 0.0, 2.356, 0.785)
"""A joint configuration (rad) with the hand pointing down above the table."""
_ARM_LOWER = np.array([-2.9671, -1.8326, -2.9671, -3.1416, -2.9671, -0.0873, -2.9671])
_ARM_UPPER = np.array([2.9671, 1.8326, 2.9671, 0.0, 2.9671, 3.8223, 2.9671])
_ARM_FORCE = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
"""Joint torque limits (N m) from the URDF."""
_FORCE_LIST = _ARM_FORCE.tolist()
_ARM_MAX_VELOCITY = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
"""Joint speed limits (rad/s) from the URDF, the real Panda's; PyBullet's motors do not
apply them by themselves (``PandaConfig.joint_speed_limits``)."""
_FINGER_MAX_VELOCITY = 0.1
"""Finger closing speed, m/s: a full close (4 cm a finger) takes 0.4 s, ten control
periods."""


@dataclass(frozen=True)
class PandaConfig:
    """Gripper and IK settings of the Panda."""

    finger_force: float = 20.0
    """Default finger force when closing, N (the URDF's effort class)."""
    finger_force_max: float = 40.0
    """Upper bound on any commanded finger force, N."""
    finger_friction: float = 1.0
    """Lateral friction coefficient of the finger pads."""
    ik_iterations: int = 20
    """Iterations of PyBullet's damped-least-squares IK per control period."""
    position_gain: float = 0.25
    """Position gain of the arm's joint motors (PyBullet's default is 0.1). With 0.1
    the end effector covered only ~45% of a commanded step within the control period
    and kept drifting after the action stopped, so the same observation could need
    different actions; 0.25 covers ~98% of a sustained command and coasts 1.5 mm
    after it stops; 0.3 flung objects out of the scene under random actions (2 of
    120 episodes) and 0.6 and above overshoot."""
    reach: float = 0.72
    """Largest horizontal distance (m) of a commanded end-effector target from the
    base's axis; :meth:`Panda.move_to` pulls farther targets in to it. Top-down, the
    arm reaches ~0.8 m, but stepped there 3 cm at a time it ends nearly straight and
    the IK no longer brings it back: commanded inwards from (0.68, 0.43) it moved
    outwards past the workspace and let go of the object. Every policy of the place
    task that went round the obstacle's far side ended in that trap (the workspace
    box's corner, r = 0.81 m). At 0.72 m it comes back at once."""
    joint_speed_limits: bool = True
    """Hold each arm joint's motor to the URDF's (the real Panda's) speed limit, 2.175
    rad/s for joints 1-4 and 2.61 for 5-7. PyBullet's position control ignores them:
    without them the joints reach 4.3x the limits under random actions, and a trained
    policy's sampled actions flung the cube off the table in 9 of 150 episodes, at up
    to 5.4 m/s while the hand is commanded at most 0.7 m/s; with them in none
    (docs/results.md). The motors' torque is finite, so contacts and the other joints'
    motion still push a joint past its limit: under random actions joints 1-4 by up to
    10%, the light wrist joints (12 N m) by up to 50%. False: PyBullet's unlimited motors."""

    def __post_init__(self) -> None:
        if not (0.0 < self.finger_force <= self.finger_force_max <= 200.0):
            raise ValueError(
                f"finger_force={self.finger_force!r} and finger_force_max="
                f"{self.finger_force_max!r} need 0 < finger_force <= finger_force_max <= 200 N"
            )
        if not (0.0 < self.finger_friction <= 5.0):
            raise ValueError(f"finger_friction={self.finger_friction!r} must be in (0, 5]")
        if not (1 <= self.ik_iterations <= 200):
            raise ValueError(f"ik_iterations={self.ik_iterations!r} must be in [1, 200]")
        if not (0.0 < self.position_gain <= 1.0):
            raise ValueError(f"position_gain={self.position_gain!r} must be in (0, 1]")
        if not (0.3 <= self.reach <= 0.85):
            raise ValueError(f"reach={self.reach!r} must be in [0.3, 0.85] m")


def top_down_quaternion(client, yaw: float) -> tuple[float, float, float, float]:
    """Quaternion of the hand pointing straight down with the fingers closing along ``yaw``.

    ``yaw`` (rad) is the world-frame angle of the line the fingers close
    along: at yaw 0 they close along world x, at pi/2 along world y.
    """
    return client.getQuaternionFromEuler((np.pi, 0.0, yaw + np.pi / 2))


class Panda:
    """The arm and gripper: IK position control with a fixed top-down orientation."""

    name = "panda"

    def __init__(self, world: World, config: PandaConfig | None = None) -> None:
        self.world = world
        self.config = config or PandaConfig()
        c = world.client
        self.id = world.add(
            self.name,
            c.loadURDF(
                "franka_panda/panda.urdf",
                basePosition=(0.0, 0.0, 0.0),
                useFixedBase=True,
            ),
        )
        # PyBullet ignores the URDF's mimic tag: a gear constraint keeps the two
        # fingers symmetric about the hand's centre line.
        gear = c.createConstraint(
            self.id,
            FINGER_JOINTS[0],
            self.id,
            FINGER_JOINTS[1],
            jointType=c.JOINT_GEAR,
            jointAxis=(1, 0, 0),
            parentFramePosition=(0, 0, 0),
            childFramePosition=(0, 0, 0),
        )
        c.changeConstraint(gear, gearRatio=-1, erp=0.1, maxForce=50)
        for j in FINGER_JOINTS:
            c.changeDynamics(
                self.id,
                j,
                lateralFriction=self.config.finger_friction,
                spinningFriction=0.001,
                frictionAnchor=True,
            )
        self._ranges = (_ARM_UPPER - _ARM_LOWER).tolist()
        self._gains = [self.config.position_gain] * len(ARM_JOINTS)
        self.yaw = 0.0
        self.finger_target = FINGER_TRAVEL
        self.finger_force_cmd = self.config.finger_force

    # ------------------------------------------------------------------ state
    def reset(self, ee_position: np.ndarray, yaw: float = 0.0) -> None:
        """Teleport the arm so the end effector is at ``ee_position`` (m) with the gripper open."""
        c = self.world.client
        for j, q in zip(ARM_JOINTS, ARM_REST, strict=True):
            c.resetJointState(self.id, j, q)
        for j in FINGER_JOINTS:
            c.resetJointState(self.id, j, FINGER_TRAVEL)
        self.yaw = float(yaw)
        # IK converges from the rest pose in a few teleport-and-solve rounds.
        for _ in range(5):
            q = self._ik(ee_position, 100)
            for j, qj in zip(ARM_JOINTS, q, strict=True):
                c.resetJointState(self.id, j, qj)
        self.finger_target = FINGER_TRAVEL
        self.finger_force_cmd = self.config.finger_force
        self._command_arm(q)
        self._command_fingers()

    def ee_position(self) -> np.ndarray:
        """World position (m) of the grasp target between the fingertips."""
        return np.asarray(self.world.client.getLinkState(self.id, EE_LINK)[4])

    def ee_orientation(self) -> np.ndarray:
        """World quaternion (x, y, z, w) of the end-effector frame."""
        return np.asarray(self.world.client.getLinkState(self.id, EE_LINK)[5])

    def closing_yaw(self) -> float:
        """World angle (rad) of the line the fingers close along, as the hand is turned
        now (:attr:`yaw` is the commanded one); the angle of the hand frame's y axis."""
        m = self.world.client.getMatrixFromQuaternion(tuple(self.ee_orientation()))
        return float(np.arctan2(m[4], m[1]))  # row-major: column 1 is (m[1], m[4], m[7])

    def ee_velocity(self) -> np.ndarray:
        """World linear velocity (m/s) of the end-effector frame."""
        state = self.world.client.getLinkState(self.id, EE_LINK, computeLinkVelocity=1)
        return np.asarray(state[6])

    def finger_positions(self) -> np.ndarray:
        """Opening of each finger from the centre line, m, in [0, 0.04]."""
        states = self.world.client.getJointStates(self.id, FINGER_JOINTS)
        return np.array([s[0] for s in states])

    def opening(self) -> float:
        """Distance between the finger pads, m, in [0, 0.08]."""
        return float(self.finger_positions().sum())

    def finger_contact_forces(self, other: str) -> np.ndarray:
        """Total normal force (N) on the (left, right) finger from body ``other``."""
        c = self.world.client
        oid = self.world.body(other)
        return np.array(
            [
                sum(pt[9] for pt in c.getContactPoints(self.id, oid, linkIndexA=j))
                for j in FINGER_JOINTS
            ]
        )

    def joint_positions(self) -> np.ndarray:
        """Arm joint angles, rad (7,)."""
        return np.array([s[0] for s in self.world.client.getJointStates(self.id, ARM_JOINTS)])

    def within_joint_limits(self, tolerance: float = 0.05) -> bool:
        """False if any arm joint lies beyond its URDF limit by more than ``tolerance`` rad."""
        q = self.joint_positions()
        return bool(np.all(q >= _ARM_LOWER - tolerance) and np.all(q <= _ARM_UPPER + tolerance))

    # ---------------------------------------------------------------- control
    def move_to(self, target: np.ndarray, yaw: float | None = None) -> None:
        """Command the arm toward end-effector position ``target`` (m) with top-down
        orientation; a target beyond :attr:`PandaConfig.reach` is pulled in to it."""
        if yaw is not None:
            self.yaw = float(yaw)
        self._command_arm(self._ik(self.within_reach(target), self.config.ik_iterations))

    def within_reach(self, target: np.ndarray) -> np.ndarray:
        """``target`` (m) pulled horizontally toward the base's axis to at most
        :attr:`PandaConfig.reach` from it (the base stands at the origin)."""
        t = np.array(target, dtype=np.float64)
        r = float(np.hypot(t[0], t[1]))
        if r > self.config.reach:
            t[:2] *= self.config.reach / r
        return t

    def set_gripper(self, close: bool, force: float | None = None) -> None:
        """Close (with ``force`` N, bounded by the config) or open the fingers."""
        self.finger_target = 0.0 if close else FINGER_TRAVEL
        f = self.config.finger_force if force is None else float(force)
        self.finger_force_cmd = float(np.clip(f, 0.0, self.config.finger_force_max))
        self._command_fingers()

    # -------------------------------------------------------------- internals
    def _ik(self, target: np.ndarray, iterations: int) -> np.ndarray:
        c = self.world.client
        q = c.calculateInverseKinematics(
            self.id,
            EE_LINK,
            tuple(float(x) for x in target),
            top_down_quaternion(c, self.yaw),
            lowerLimits=_ARM_LOWER.tolist(),
            upperLimits=_ARM_UPPER.tolist(),
            jointRanges=self._ranges,
            restPoses=list(ARM_REST),
            maxNumIterations=iterations,
            residualThreshold=1e-4,
        )
        return np.clip(np.asarray(q[:7]), _ARM_LOWER, _ARM_UPPER)

    def _command_arm(self, q: np.ndarray) -> None:
        c = self.world.client
        if self.config.joint_speed_limits:  # the array call takes no speed limit
            for j, target, force, speed in zip(
                ARM_JOINTS, q.tolist(), _FORCE_LIST, _ARM_MAX_VELOCITY, strict=True
            ):
                c.setJointMotorControl2(
                    self.id,
                    j,
                    c.POSITION_CONTROL,
                    targetPosition=target,
                    force=force,
                    positionGain=self.config.position_gain,
                    maxVelocity=speed,
                )
            return
        # One array call: the targets lie one action (3 cm) away, but an IK solution
        # can swing a joint faster than the real arm (see joint_speed_limits).
        c.setJointMotorControlArray(
            self.id,
            ARM_JOINTS,
            c.POSITION_CONTROL,
            targetPositions=q.tolist(),
            forces=_FORCE_LIST,
            positionGains=self._gains,
        )

    def _command_fingers(self) -> None:
        c = self.world.client
        for j in FINGER_JOINTS:
            c.setJointMotorControl2(
                self.id,
                j,
                c.POSITION_CONTROL,
                targetPosition=self.finger_target,
                force=self.finger_force_cmd,
                maxVelocity=_FINGER_MAX_VELOCITY,
            )
