"""Objects from files: the shipped catalogue, a user's own, and clear errors for bad ones."""

import gymnasium as gym
import numpy as np
import pytest

import safegrasp  # noqa: F401  (registers the ids)
from safegrasp.envs.scripted import run_scripted
from safegrasp.grasp import extract_geometry, grasp_point, grasp_yaw
from safegrasp.sim import HELD_OUT, OBJECT_NAMES, World, catalogue, get_spec, read_object
from safegrasp.sim.bodies import build_object

MUG = """name = "my_mug"
shape = "cup"
size = [0.055, 0.055, 0.07]
mass = 0.15
friction = 0.6
handle_size = [0.02, 0.01, 0.04]
"""


def test_the_catalogue_is_files_and_the_held_out_set_is_apart_from_training():
    names = set(catalogue())
    assert set(OBJECT_NAMES) | set(HELD_OUT) == names and len(names) >= 15
    assert len(HELD_OUT) >= 8 and not set(HELD_OUT) & set(OBJECT_NAMES)
    shapes = {spec.shape for spec in catalogue().values()}
    assert {"box", "cylinder", "cup", "compound"} <= shapes
    assert all(spec.fits_gripper() for spec in catalogue().values())


def test_a_user_s_file_works_wherever_a_name_does(tmp_path):
    path = tmp_path / "mug.toml"
    path.write_text(MUG)
    env = gym.make("safegrasp/PandaLift-v0", object=str(path), obs_mode="full")
    obs, _ = env.reset(seed=0)
    size = env.unwrapped.geom.extents
    np.testing.assert_allclose(size, (0.055, 0.055, 0.07), atol=1e-6)
    assert env.unwrapped.geom.appendage_yaw is not None  # the handle
    env.close()
    assert read_object(path).name == "my_mug" and get_spec(str(path)).handle_size[0] == 0.02


@pytest.mark.parametrize(
    "text, message",
    [
        ('shape = "pyramid"', r"shape='pyramid'; allowed: \['box', 'cylinder'"),
        (
            "size = [0.04, 0.0, 0.04]",
            r"size=\[0.04, 0.0, 0.04\] must be three extents in \(0, 0.3\]",
        ),
        ("mass = -0.1", r"mass=-0.1 must be > 0 kg"),
        ("friction = 0", r"friction=0.0 must be > 0"),
        (
            "size = [0.09, 0.09, 0.05]",
            r"narrowest side is 9.0 cm; the open gripper closes on at most 6.3",
        ),
        ("colour = [1, 0, 0, 1]", r"unknown key\(s\) \['colour'\]"),
    ],
)
def test_a_bad_object_is_named_with_the_value_and_the_limit(tmp_path, text, message):
    base = {"name": '"box"', "shape": '"box"', "size": "[0.04, 0.04, 0.04]", "mass": "0.1"}
    base["friction"] = "0.5"
    key = text.split(" = ")[0]
    lines = [f"{k} = {v}" for k, v in base.items() if k != key] + [text]
    path = tmp_path / "bad.toml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=message):
        read_object(path)


def test_missing_keys_files_and_too_heavy_objects_are_clear_errors(tmp_path):
    (tmp_path / "a.toml").write_text('name = "a"\nshape = "box"\n')
    with pytest.raises(ValueError, match=r"missing key\(s\) \['size', 'mass', 'friction'\]"):
        read_object(tmp_path / "a.toml")
    with pytest.raises(ValueError, match="object file .*nope.toml does not exist"):
        gym.make("safegrasp/PandaLift-v0", object=str(tmp_path / "nope.toml"))
    with pytest.raises(ValueError, match=r"unknown object 'vase'; choose one of \['cube'"):
        gym.make("safegrasp/PandaLift-v0", object="vase")
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(
        'name = "anvil"\nshape = "box"\nsize = [0.05, 0.05, 0.05]\nmass = 5.0\nfriction = 0.5\n'
    )
    with pytest.raises(
        ValueError, match=r"mass=5.0 kg weighs 49.1 N; the gripper holds at most 40.0 N"
    ):
        gym.make("safegrasp/PandaLift-v0", object=str(heavy))
    (tmp_path / "u.toml").write_text('name = "u"\nshape = "urdf"\nurdf = "missing.urdf"\n')
    with pytest.raises(ValueError, match="urdf='missing.urdf' names no file"):
        read_object(tmp_path / "u.toml")
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    (tmp_path / "b.toml").write_text('name = "b"\nshape = "urdf"\nurdf = "broken.urdf"\n')
    with pytest.raises(ValueError, match="does not load"):
        read_object(tmp_path / "b.toml")


URDF = """<robot name="block">
  <link name="base">
    <inertial><mass value="0.08"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.05 0.03 0.04"/></geometry></collision>
    <visual><geometry><box size="0.05 0.03 0.04"/></geometry></visual>
  </link>
</robot>
"""


def test_an_object_from_a_urdf_keeps_its_collision_geometry(tmp_path):
    (tmp_path / "block.urdf").write_text(URDF)
    (tmp_path / "block.toml").write_text(
        'name = "block"\nshape = "urdf"\nurdf = "block.urdf"\nfriction = 0.7\n'
    )
    spec = read_object(tmp_path / "block.toml")
    np.testing.assert_allclose(spec.size, (0.05, 0.03, 0.04), atol=2e-3)
    assert (spec.mass, spec.friction) == (pytest.approx(0.08), 0.7)
    env = gym.make("safegrasp/PandaLift-v0", object=str(tmp_path / "block.toml"), obs_mode="full")
    env.reset(seed=1)
    g = env.unwrapped.geom
    assert g.kind == "box" and abs(g.center[2] - 0.02) < 3e-3  # standing on the table
    env.close()


@pytest.mark.parametrize("name", ["small_bottle", "salt_shaker", "apple", "mug", "spice_jar"])
def test_geometry_and_orientation_on_every_shape(name):
    world = World()
    spec = catalogue()[name]
    build_object(world, spec, np.array([0.5, 0.0]), 0.4)  # no table: read as built
    g = extract_geometry(world)
    kind, size = spec.body
    assert g.kind == kind and np.allclose(g.extents, size, atol=1e-6)  # the body, not a cap
    assert (g.appendage_yaw is not None) == (spec.shape == "cup")  # a handle, not a neck
    assert g.overall_top == pytest.approx(spec.height, abs=2e-3)
    assert grasp_point(g)[2] >= g.overall_top - 0.031  # the palm clears the neck or cap
    assert -np.pi / 2 <= grasp_yaw(g) < np.pi / 2
    world.close()


@pytest.mark.parametrize("name", ["small_bottle", "apple", "mug", "flip_phone"])
def test_the_scripted_controller_lifts_household_shapes(name):
    assert run_scripted("safegrasp/PandaLift-v0", name, episodes=1, seed=0)["success_rate"] == 1.0
