"""Process 3: the grasp point lies in the body, at a height the fingers cover."""

import numpy as np
import pytest

from safegrasp.grasp import (
    close_above,
    extract_geometry,
    grasp_offset,
    grasp_point,
    over_grasp_point,
)
from safegrasp.grasp.targeting import PAD_OVERLAP, PALM_CLEARANCE, TIP_CLEARANCE
from safegrasp.sim import OBJECT_NAMES, World, catalogue
from safegrasp.sim.bodies import build_object


@pytest.fixture(scope="module")
def world():
    w = World()
    yield w
    w.close()


@pytest.mark.parametrize("name", OBJECT_NAMES)
@pytest.mark.parametrize("yaw", [0.0, 1.1, -2.5])
def test_grasp_point_is_inside_the_body_and_reachable(world, name, yaw):
    if "object" in world.bodies:
        world.remove("object")
    build_object(world, catalogue()[name], np.array([0.55, -0.05]), yaw)
    g = extract_geometry(world, "object")
    p = grasp_point(g)
    h = catalogue()[name].height
    # Horizontally at the body's centre; vertically inside the body.
    np.testing.assert_allclose(p[:2], [0.55, -0.05], atol=1e-4)
    assert TIP_CLEARANCE - 1e-9 <= p[2] <= h
    # The palm (3.5 cm above the point) stays above the top minus the clearance.
    assert p[2] >= h - PALM_CLEARANCE - 1e-9
    np.testing.assert_allclose(grasp_offset(g, np.array([0.4, 0.0, 0.3])), p - [0.4, 0.0, 0.3])


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_fingers_closing_from_close_above_reach_down_the_body(world, name):
    if "object" in world.bodies:
        world.remove("object")
    build_object(world, catalogue()[name], np.array([0.5, 0.0]), 0.3)
    g = extract_geometry(world, "object")
    above = close_above(g)
    assert above > 0  # the grasp point itself is always close enough
    tips = grasp_point(g)[2] + above - TIP_CLEARANCE  # the fingertips, closing that high
    assert g.height - tips == pytest.approx(min(PAD_OVERLAP, g.extents[2] / 2))


def test_teacup_grasp_point_is_in_its_body_not_its_handle(world):
    if "object" in world.bodies:
        world.remove("object")
    spec = catalogue()["teacup"]
    build_object(world, spec, np.array([0.5, 0.0]), 0.6)
    p = grasp_point(extract_geometry(world, "object"))
    radius = spec.size[0] / 2
    assert np.linalg.norm(p[:2] - [0.5, 0.0]) < radius / 2
    handle_pos = np.array(world.client.getLinkState(world.body("object"), 0)[4])
    assert np.linalg.norm(p[:2] - handle_pos[:2]) > radius


def test_the_guarded_descent_lets_the_fingers_down_only_around_the_object(world):
    from safegrasp.grasp import guard_descent

    if "object" in world.bodies:
        world.remove("object")
    build_object(world, catalogue()["cube"], np.array([0.5, 0.0]), 0.3)
    g = extract_geometry(world, "object")
    p = grasp_point(g)
    floor = g.center[2] + g.extents[2] / 2 + TIP_CLEARANCE
    beside = p + [0.03, 0.0, 0.0]
    assert guard_descent(beside, g, p, 0.02)[2] == pytest.approx(floor)  # held up
    np.testing.assert_allclose(guard_descent(beside, g, p, 0.02)[:2], beside[:2])
    aligned = p + [0.01, -0.01, 0.0]
    np.testing.assert_allclose(guard_descent(aligned, g, p, 0.02), aligned)  # let down
    high = p + [0.1, 0.0, 0.1]
    np.testing.assert_allclose(guard_descent(high, g, p, 0.02), high)  # above: untouched
    low = beside - [0.0, 0.0, 0.01]  # pushing down 3 cm beside it, below the floor
    blocked = floor - low[2]
    slid = guard_descent(low, g, p, 0.02, slide=0.05)
    assert slid[2] == pytest.approx(floor)
    np.testing.assert_allclose(slid[:2], beside[:2] - [min(blocked, 0.03), 0.0])  # toward p
    deep = beside - [0.0, 0.0, 0.2]  # a long push: onto the point, never past it
    np.testing.assert_allclose(guard_descent(deep, g, p, 0.02, slide=0.05)[:2], p[:2])
    far = p + [0.08, 0.0, -0.01]  # outside the slide's radius: only held up
    np.testing.assert_allclose(guard_descent(far, g, p, 0.02, slide=0.05)[:2], far[:2])


def test_while_the_fingers_close_the_hand_moves_only_over_the_grasp_point_and_down_to_it():
    grasp = np.array([0.5, 0.0, 0.05])
    # 5 cm off sideways, 2 cm high, the policy pushing down hard: one 3 cm step across,
    # and down no lower than the grasp point.
    t = over_grasp_point([0.5, 0.05, 0.07], grasp, z=0.0, step=0.03)
    np.testing.assert_allclose(t, [0.5, 0.02, 0.05])
    t = over_grasp_point([0.51, 0.0, 0.07], grasp, z=0.06, step=0.03)  # the policy's z
    np.testing.assert_allclose(t, [0.5, 0.0, 0.06])
    t = over_grasp_point([0.5, 0.0, 0.04], grasp, z=0.0, step=0.03)  # already below
    np.testing.assert_allclose(t, [0.5, 0.0, 0.04])
