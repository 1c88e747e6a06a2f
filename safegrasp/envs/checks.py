"""What a step refuses and what ends an episode early: a bad action, a broken simulation."""

from __future__ import annotations

import numpy as np

from safegrasp.sim import Panda, World

FAULT_POSITION = 3.0
"""A body farther than this from the origin (m) means the simulation blew up."""


def check_action(action) -> np.ndarray:
    """``action`` as a float array clipped to ``[-1, 1]^4``; a clear error if it is not
    four finite real numbers."""
    a = np.asarray(action)
    if a.shape != (4,):
        raise ValueError(f"action has shape {a.shape}; expected (4,) = [dx, dy, dz, g]")
    if not np.issubdtype(a.dtype, np.number) or np.issubdtype(a.dtype, np.complexfloating):
        raise ValueError(f"action dtype {a.dtype} is not a real number type")
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action {a.tolist()} has a NaN or infinite entry (must be finite)")
    return np.clip(a, -1.0, 1.0)


def sim_fault(world: World, panda: Panda) -> str:
    """Why the episode cannot go on ('' if it can): a sim fault or the object off the table."""
    pos = world.pose("object")[0]
    ee = panda.ee_position()
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(ee))):
        return "non-finite position"
    if np.linalg.norm(pos) > FAULT_POSITION and pos[2] < 0.0:
        return "object off the table"
    if np.linalg.norm(pos) > FAULT_POSITION or np.linalg.norm(ee) > FAULT_POSITION:
        return "body flung out of the scene"
    if not panda.within_joint_limits(tolerance=0.1):
        return "arm beyond its joint limits"
    return ""
