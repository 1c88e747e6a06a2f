"""Process 2: the closing yaw is across the narrowest graspable width."""

import numpy as np
import pytest

from safegrasp.grasp import ObjectGeometry, grasp_yaw, wrap_half_turn
from safegrasp.sim import catalogue


def geom(name, yaw, appendage=None):
    spec = catalogue()[name]
    kind = "cylinder" if spec.shape == "cup" else "box"
    if spec.shape == "cup" and appendage is None:
        appendage = yaw
    return ObjectGeometry(
        kind, np.array(spec.size), np.zeros(3), yaw, appendage, spec.mass, spec.friction
    )


def line_angle(a, b):
    """Smallest angle between two closing lines (each defined modulo pi)."""
    return abs(wrap_half_turn(a - b))


@pytest.mark.parametrize("yaw", np.linspace(-np.pi, np.pi, 13))
@pytest.mark.parametrize("name", ["remote", "tea_box", "soap"])
def test_long_objects_are_grasped_across_their_short_axis(name, yaw):
    g = geom(name, yaw)
    chosen = grasp_yaw(g, current_yaw=0.3)
    short_axis = yaw + np.pi / 2  # size y < size x for these objects
    assert line_angle(chosen, short_axis) < 1e-6
    assert g.width_along(chosen) == pytest.approx(min(catalogue()[name].size[:2]))
    assert -np.pi / 2 <= chosen < np.pi / 2


@pytest.mark.parametrize("handle", [0.0, 0.9, -2.2])
def test_cup_is_closed_square_to_its_handle(handle):
    chosen = grasp_yaw(geom("teacup", handle, appendage=handle), current_yaw=0.0)
    assert line_angle(chosen, handle + np.pi / 2) < 1e-6


def test_cube_takes_the_smallest_turn():
    chosen = grasp_yaw(geom("cube", 0.2), current_yaw=0.1)
    assert line_angle(chosen, 0.2) < 1e-6  # not 0.2 + pi/2
    chosen = grasp_yaw(geom("cube", 0.2), current_yaw=0.2 + 1.4)
    assert line_angle(chosen, 0.2 + np.pi / 2) < 1e-6
