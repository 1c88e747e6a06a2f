"""Process 3, position targeting: where the end effector should be to grasp.

The grasp point is the centre of the body (a cup's body, never its handle),
at a height where the finger pads cover the body but the palm stays clear of
the object's top (a bottle's neck included) and the fingertips clear of the table.
Around it: the guarded descent (the open hand comes down only over the grasp point),
the closing height (how high over the grasp point the fingers may close and still
catch the object) and where the hand waits while they close.
"""

from __future__ import annotations

import numpy as np

from safegrasp.grasp.geometry import ObjectGeometry

PALM_CLEARANCE = 0.03
"""The palm sits 3.5 cm above the end-effector point; keep 5 mm below the top, m."""
TIP_CLEARANCE = 0.012
"""The fingertips reach 1.1 cm below the end-effector point; keep them off the table, m."""
PAD_OVERLAP = 0.005
"""How far (m) down the body's side the finger pads must reach before they close on it
(half the body's height if that is less)."""


def grasp_point(geom: ObjectGeometry) -> np.ndarray:
    """World position (m) for the end-effector point when the fingers close."""
    bottom = geom.center[2] - geom.extents[2] / 2
    h = geom.extents[2]
    z = bottom + max(h / 2, h - PALM_CLEARANCE, TIP_CLEARANCE)
    if geom.overall_top > geom.height:  # the palm clears a neck or a cap too
        z = max(z, geom.overall_top - PALM_CLEARANCE)
    return np.array([geom.center[0], geom.center[1], z])


def close_above(geom: ObjectGeometry) -> float:
    """How high (m) the end-effector point may be above the grasp point for the closing
    fingers to cover :data:`PAD_OVERLAP` of the body's side: 15 mm over a 2 cm remote,
    whose grasp point is 12 mm up; fingers closing higher pinch the air above it."""
    reach = min(PAD_OVERLAP, geom.extents[2] / 2)
    return float(geom.height - reach + TIP_CLEARANCE - grasp_point(geom)[2])


def over_grasp_point(ee: np.ndarray, grasp: np.ndarray, z: float, step: float) -> np.ndarray:
    """The end-effector target (m) while the fingers close under ``GripConfig.hold_still``:
    at most ``step`` (m) toward over the ``grasp`` point as it is now (it shifts as the
    first finger meets the object), at the policy's height ``z`` but no lower than the
    grasp point (nor than ``ee`` already is)."""
    ee, grasp = np.asarray(ee, dtype=float), np.asarray(grasp, dtype=float)
    xy = ee[:2] + np.clip(grasp[:2] - ee[:2], -step, step)
    return np.array([xy[0], xy[1], max(z, min(ee[2], grasp[2]))])


def grasp_offset(geom: ObjectGeometry, ee_position: np.ndarray) -> np.ndarray:
    """Vector (m) from the end-effector point to the grasp point."""
    return grasp_point(geom) - np.asarray(ee_position)


def guard_descent(
    target: np.ndarray,
    geom: ObjectGeometry,
    grasp: np.ndarray,
    tolerance: float,
    slide: float = 0.0,
) -> np.ndarray:
    """The end-effector ``target`` (m) kept above the object's top, fingertips clear,
    unless it is within ``tolerance`` (m, horizontally) of the ``grasp`` point.

    The open fingers then come down around the object and never onto it or beside
    it, where the learned policies otherwise landed and shoved it away (an option
    of the env, ``EnvConfig.guard_descent``; the paper has no such guard).

    ``slide`` (m, 0: off): a target below the floor within this horizontal distance
    of the grasp point also moves toward it horizontally, as far as it lies below
    the floor (never past the point); a hand pushing down beside the grasp point
    slides over it and centres itself on the way down. That was the guard's one
    remaining failure: a hand resting on its floor 2-3 cm off the grasp point,
    pushing down (``EnvConfig.guard_slide``).
    """
    target = np.array(target, dtype=float)
    floor = geom.overall_top + TIP_CLEARANCE
    off = np.asarray(grasp)[:2] - target[:2]
    distance = float(np.hypot(*off))
    if target[2] < floor:
        if 0.0 < distance <= slide:
            target[:2] += off * min(floor - target[2], distance) / distance
        if distance > tolerance:
            target[2] = floor
    return target
