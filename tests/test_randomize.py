"""Domain randomisation: seeded per reset, training envs only, validated ranges."""

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from test_learning import _lift_config

import safegrasp  # noqa: F401
from safegrasp.envs.make import make_env
from safegrasp.envs.randomize import Randomize, draw_object
from safegrasp.train import TrainConfig, train

FAMILIES = Randomize(shapes=("box", "cylinder", "cup"), max_force=(30.0, 40.0))


def _draws(env, seeds):
    out = []
    for seed in seeds:
        env.reset(seed=seed)
        u = env.unwrapped
        out.append(
            (
                u.spec_obj.shape,
                u.spec_obj.size,
                u.spec_obj.mass,
                u.obstacle_size,
                u.gripper.config.max_force,
            )
        )
    return out


def test_each_reset_draws_an_object_obstacle_and_grip_within_the_ranges_seeded():
    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full", randomize=FAMILIES)
    draws = _draws(env, range(12))
    assert draws == _draws(env, range(12))  # the same seeds, the same draws
    assert {d[0] for d in draws} == {"box", "cylinder", "cup"}
    for _shape, size, mass, obstacle, force in draws:
        assert 0.025 <= min(size[:2]) <= 0.06 and 0.02 <= size[2] <= 0.10
        assert 0.03 <= mass <= 0.3 and 30.0 <= force <= 40.0
        assert all(
            0.8 * a - 1e-3 <= b <= 1.2 * a + 1e-3
            for a, b in zip((0.10, 0.03, 0.18), obstacle, strict=True)
        )
    assert len({d[1] for d in draws}) == 12  # a new object every reset
    geom = env.unwrapped.geom
    np.testing.assert_allclose(geom.extents, env.unwrapped.spec_obj.body[1], atol=1e-6)
    env.close()


def test_a_tall_share_of_the_objects_draws_its_height_from_the_tall_range():
    rz = replace(FAMILIES, tall_share=0.3, tall_height=(0.12, 0.16))
    rng = np.random.default_rng(0)
    heights = np.array([draw_object(rz, rng).size[2] for _ in range(400)])
    tall = heights > 0.10
    assert 0.2 < tall.mean() < 0.4
    assert heights[tall].min() >= 0.12 and heights[tall].max() <= 0.16
    assert heights[~tall].min() >= 0.02 and heights[~tall].max() <= 0.10
    rng = np.random.default_rng(0)  # no share: the draws of the height range alone
    assert all(draw_object(FAMILIES, rng).size[2] <= 0.10 for _ in range(100))
    with pytest.raises(ValueError, match=r"tall_share=1\.5 must be in \[0, 1\]"):
        replace(FAMILIES, tall_share=1.5)
    with pytest.raises(ValueError, match=r"tall_height=\(0\.2, 0\.1\)"):
        replace(FAMILIES, tall_height=(0.2, 0.1))


def test_randomisation_is_for_training_envs_only_and_read_from_config_files(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text('[env.randomize]\nshapes = ["box", "cup"]\nmass = [0.05, 0.2]\n')
    cfg = TrainConfig.from_file(path)
    assert cfg.env.randomize.shapes == ("box", "cup") and cfg.env.randomize.mass == (0.05, 0.2)
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    trained, shown = make_env(cfg, training=True).unwrapped, make_env(cfg).unwrapped
    assert trained.config.randomize.active and not shown.config.randomize.active
    assert cfg.env.trained_on == "randomised objects" and shown.config.trained_on == "cube"
    shown.reset(seed=0)
    assert shown.spec_obj.name == "cube"


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"shapes": ("torus",)}, r"randomize.shapes \['torus'\]; allowed"),
        (
            {"shapes": ("box",), "width": (0.02, 0.09)},
            r"randomize.width=\(0.02, 0.09\) must satisfy",
        ),
        ({"shapes": ("box",), "mass": (0.5, 0.1)}, r"randomize.mass=\(0.5, 0.1\)"),
        ({"shapes": ("box",), "mass": (0.1, 1.5), "max_force": (5.0, 5.0)}, r"weighs 14.7 N"),
        ({"obstacle_shift": 0.5}, r"obstacle_shift=0.5 must be in \[0, 0.1\] m"),
    ],
)
def test_bad_ranges_are_named(kw, message):
    with pytest.raises(ValueError, match=message):
        Randomize(**kw)


def test_a_randomised_run_trains_and_its_normaliser_sees_the_sizes_vary(tmp_path):
    from safegrasp.algos.normalizer import CONSTANT_STD
    from safegrasp.checkpoint import load_checkpoint
    from safegrasp.envs.observation import index

    cfg = replace(_lift_config(tmp_path / "r", 1), steps_per_epoch=200, max_ep_len=20)
    cfg = cfg.with_env(randomize=FAMILIES)
    train(cfg, progress=False)
    var = load_checkpoint(tmp_path / "r" / "final.pt")["obs_norm"]["var"].numpy()
    sizes = [index("full")[f"object_size_{a}"] for a in "xyz"]
    assert np.all(np.sqrt(var[sizes]) > CONSTANT_STD)  # no constant entry left to centre
