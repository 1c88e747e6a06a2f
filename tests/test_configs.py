"""The shipped configs: few, each loading, none a copy of another."""

from pathlib import Path

from safegrasp.config import TrainConfig, read_table, recipe
from safegrasp.envs.make import make_env

CONFIGS = sorted((Path(__file__).parent.parent / "configs").glob("*.toml"))


def test_the_shipped_configs_load_and_differ():
    assert 1 <= len(CONFIGS) <= 6, CONFIGS
    loaded = {path.name: TrainConfig.from_file(path) for path in CONFIGS}
    assert len(set(map(repr, loaded.values()))) == len(loaded)  # no two the same run
    assert all(cfg != recipe(cfg.env_id) for cfg in loaded.values())  # none is a default


def test_a_config_that_starts_from_another_repeats_none_of_its_keys():
    for path in CONFIGS:
        text = path.read_text()
        if 'base = "' not in text:
            continue
        base = path.parent / text.split('base = "', 1)[1].split('"', 1)[0]
        mine = {k: v for k, v in _keys(path).items() if k != "base"}
        theirs = read_table(base)
        assert not any(theirs.get(k) == v for k, v in mine.items()), (path, base)


def _keys(path):
    import tomllib

    return tomllib.loads(path.read_text())


def test_the_paper_config_is_the_paper_s_setting():
    paper = TrainConfig.from_file(CONFIGS[0].parent / "paper.toml")
    setting = (paper.policy, paper.env.obs_mode, paper.max_ep_len, paper.curriculum.active)
    assert setting == ("flat", "paper", 500, False)
    assert paper.ppo.log_std_init == -0.5 and not paper.normalize_obs
    # the paper's flat sum of the reward terms; the recipe pays each phase its own
    assert make_env(paper).unwrapped.config.phase_rewards is False
    assert make_env(TrainConfig()).unwrapped.config.phase_rewards is True
    # none of the env's aids: the hand moves as commanded while the fingers close
    assert (paper.env.grip.hold_still, TrainConfig().env.grip.hold_still) == (0, 10)


def test_lift_trains_with_the_hand_held_while_the_fingers_close_and_place_without():
    assert recipe("safegrasp/PandaLift-v0").env.grip.hold_still == 10
    assert recipe("safegrasp/PandaPlace-v0").env.grip.hold_still == 0  # as measured
    person = TrainConfig.from_file(CONFIGS[0].parent / "lift_person.toml")
    assert person.env.grip.hold_still == 0  # as measured
