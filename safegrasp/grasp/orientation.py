"""Process 2, orientation optimisation: the top-down yaw to close the fingers along.

Candidates are the body's two horizontal axes (and, for a round body, the
direction square to its handle). A candidate is kept only if the body's width
along it fits the open gripper and, for a body with a handle, the closing
line is square to the handle so neither finger lands on it. Of those, the
narrowest wins; ties go to the smallest turn from the current yaw.
"""

from __future__ import annotations

import numpy as np

from safegrasp.grasp.geometry import ObjectGeometry
from safegrasp.sim.objects import FINGER_GAP_OPEN, GRASP_MARGIN


def wrap_half_turn(angle: float) -> float:
    """A closing line's angle in [-pi/2, pi/2): the line at a and a + pi is the same."""
    return float((angle + np.pi / 2) % np.pi - np.pi / 2)


def grasp_yaw(geom: ObjectGeometry, current_yaw: float = 0.0) -> float:
    """World angle (rad, in [-pi/2, pi/2)) of the line the fingers should close along."""
    if geom.appendage_yaw is not None:
        # Close square to the handle: the fingers pass either side of the body.
        return wrap_half_turn(geom.appendage_yaw + np.pi / 2)
    if geom.kind in ("cylinder", "sphere"):
        return wrap_half_turn(current_yaw)
    limit = FINGER_GAP_OPEN - GRASP_MARGIN
    candidates = [wrap_half_turn(geom.yaw), wrap_half_turn(geom.yaw + np.pi / 2)]
    fitting = [a for a in candidates if geom.width_along(a) <= limit] or candidates

    def turn(a: float) -> float:
        return abs(wrap_half_turn(a - current_yaw))

    return min(fitting, key=lambda a: (round(geom.width_along(a), 4), turn(a)))
