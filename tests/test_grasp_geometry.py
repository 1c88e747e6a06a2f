"""Process 1: geometry extraction on every catalogue object, in any table pose."""

import numpy as np
import pytest

from safegrasp.grasp import extract_geometry
from safegrasp.sim import OBJECT_NAMES, World, catalogue
from safegrasp.sim.bodies import build_object


@pytest.fixture(scope="module")
def world():
    w = World()
    yield w
    w.close()


def place(world, name, xy, yaw):
    if "object" in world.bodies:
        world.remove("object")
    build_object(world, catalogue()[name], np.array(xy), yaw)
    return extract_geometry(world, "object")


@pytest.mark.parametrize("name", OBJECT_NAMES)
@pytest.mark.parametrize("yaw", [0.0, 0.7, -1.3, 2.9])
def test_extents_pose_and_mass(world, name, yaw):
    spec = catalogue()[name]
    g = place(world, name, (0.5, 0.1), yaw)
    np.testing.assert_allclose(g.extents, spec.size, atol=1e-6)
    np.testing.assert_allclose(g.center, [0.5, 0.1, spec.height / 2], atol=1e-3)
    assert g.mass == pytest.approx(spec.mass)
    assert g.friction == pytest.approx(spec.friction)
    assert g.kind == ("cylinder" if spec.shape == "cup" else "box")
    # Yaw of the body's x axis, up to the shape's symmetry.
    wrapped = (g.yaw - yaw + np.pi) % (2 * np.pi) - np.pi
    assert abs(wrapped) < 1e-5


def test_cup_handle_direction_follows_the_cup(world):
    for yaw in (0.0, 1.0, -2.0):
        g = place(world, "teacup", (0.5, 0.0), yaw)
        diff = (g.appendage_yaw - yaw + np.pi) % (2 * np.pi) - np.pi
        assert abs(diff) < 1e-4
    assert place(world, "cube", (0.5, 0.0), 0.3).appendage_yaw is None


def test_width_along_a_direction(world):
    g = place(world, "remote", (0.5, 0.0), 0.4)
    assert g.width_along(0.4) == pytest.approx(0.18)
    assert g.width_along(0.4 + np.pi / 2) == pytest.approx(0.045)
