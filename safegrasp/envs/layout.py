"""Where things are at reset: the scene of each task, and how much it varies."""

from __future__ import annotations

from dataclasses import dataclass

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
"""The layouts by name (``EnvConfig.layout``): a task can be trained in another's
scene (Lift in Place's: the pick of Place, without the cabinet)."""
