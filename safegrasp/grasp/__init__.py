"""Grasp Mechanics (paper §5.3): five small processes, each testable alone."""

from safegrasp.grasp.geometry import ObjectGeometry, extract_geometry
from safegrasp.grasp.gripping import HOLD_STILL, LIFT_SPEED, AdaptiveGripper, GripConfig
from safegrasp.grasp.orientation import grasp_yaw, wrap_half_turn
from safegrasp.grasp.targeting import (
    close_above,
    grasp_offset,
    grasp_point,
    guard_descent,
    over_grasp_point,
)
from safegrasp.grasp.validation import GripValidator, ValidationConfig

PROCESSES = ("geometry", "orientation", "targeting", "adaptive", "validation")
"""Names by which each process is switched on or off in an environment's config."""

__all__ = [
    "HOLD_STILL",
    "LIFT_SPEED",
    "PROCESSES",
    "AdaptiveGripper",
    "GripConfig",
    "GripValidator",
    "ObjectGeometry",
    "ValidationConfig",
    "close_above",
    "extract_geometry",
    "grasp_offset",
    "grasp_point",
    "grasp_yaw",
    "guard_descent",
    "over_grasp_point",
    "wrap_half_turn",
]
