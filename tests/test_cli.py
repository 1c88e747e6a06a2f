"""The safegrasp command wires every subcommand."""

import json
import warnings

import pytest

from safegrasp.cli import main
from safegrasp.envs.starts import Curriculum


def test_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for name in ("train", "demo", "eval", "compare", "render", "sweep", "report"):
        assert name in out, name


def test_sweep_then_report_from_the_command_line(tmp_path, capsys):
    sweep = tmp_path / "s.toml"
    sweep.write_text(
        'algos = ["ppo"]\nseeds = [0]\nepochs = 1\nsteps_per_epoch = 40\nmax_ep_len = 20\n'
        'episodes = 1\nobjects = ["cube"]\n'
        '[runtime]\nnum_envs = 1\nvector = "sync"\ntensorboard = false\n'
    )
    out = tmp_path / "out"
    main(["sweep", str(sweep), "--out", str(out), "--max-parallel", "1"])
    assert json.loads((out / "sweep.json").read_text())["results"][0]["status"] == "done"
    main(["report", str(out)])
    assert "Table 2" in capsys.readouterr().out
    assert (out / "report.html").is_file()
    run = next(d for d in out.iterdir() if (d / "final.pt").is_file())
    main(["eval", str(run), "--objects", "cube", "--episodes", "1", "--retry-stall", "15"])
    assert json.loads((run / "eval.json").read_text())["retry_stall"] == 15


def test_train_reports_a_bad_value_without_a_traceback(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "--steps-per-epoch", "999", "--run-dir", "/nonexistent/never"])
    assert exc.value.code != 0
    captured = capsys.readouterr()
    text = captured.out + captured.err  # tyro boxes the message over two lines
    assert "steps_per_epoch=999 must be a multiple of" in text and "runtime.num_envs=2" in text


def _trained_config(monkeypatch, argv):
    """The config ``safegrasp train ARGV`` would run (the recipe runner replaced)."""
    import safegrasp.stages as stages

    seen = []
    monkeypatch.setattr(stages, "run", lambda cfg, **kw: seen.append(cfg))
    main(["train", *argv])
    return seen[0]


def test_train_starts_from_the_task_s_recipe_and_a_file_s_base(tmp_path, monkeypatch):
    from safegrasp.config import PLACE_RECIPE, recipe

    lift = _trained_config(monkeypatch, [])
    assert lift == recipe() and lift.policy == "hierarchical" and lift.env.panda.joint_speed_limits
    place = _trained_config(monkeypatch, ["--env.task", "place", "--seed", "3"])
    assert place.max_ep_len == PLACE_RECIPE["max_ep_len"] and place.demos.episodes == 100
    assert place.curriculum == Curriculum(holding=0.25, route=0.3, air=0.2) and place.seed == 3
    near = _trained_config(monkeypatch, ["--curriculum.near", "0.7", "--curriculum.holding", "0"])
    assert near.curriculum == Curriculum(near=0.7)
    teacup = _trained_config(monkeypatch, ["--env.object", "teacup", "--env.reward.push", "-2"])
    assert (teacup.env.object, teacup.env.reward.push, teacup.env.task) == ("teacup", -2.0, "lift")
    (tmp_path / "a.toml").write_text("max_ep_len = 80\n[env.reward]\nsuccess = 7.0\n")
    (tmp_path / "b.toml").write_text('base = "a.toml"\nseed = 4\n[env.reward]\npush = -1.0\n')
    b = _trained_config(monkeypatch, ["--config", str(tmp_path / "b.toml"), "--epochs", "9"])
    assert (b.max_ep_len, b.seed, b.epochs) == (80, 4, 9)
    reward = b.env.reward
    assert (reward.success, reward.push, reward.precision) == (7.0, -1.0, 1.0)  # merged


def test_a_bad_base_is_an_error_that_names_it(tmp_path, capsys):
    (tmp_path / "c.toml").write_text('base = "missing.toml"\n')
    (tmp_path / "d.toml").write_text('base = "d.toml"\n')
    for name, message in (("c", "base='missing.toml' names no file"), ("d", "makes a cycle")):
        with pytest.raises(SystemExit) as exc:
            main(["train", "--config", str(tmp_path / f"{name}.toml")])
        assert message in str(exc.value), exc.value


def test_train_help_stays_short(capfd):
    """At most 60 options, 30 of them outside the learner's and the reward's weights."""
    import re

    with pytest.raises(SystemExit):
        main(["train", "--help"])
    options = re.findall(r"^│ (--[a-z0-9.-]+)", capfd.readouterr().out, re.M)
    outside = [o for o in options if not o.startswith(("--ppo.", "--env.reward."))]
    assert 40 <= len(options) <= 60 and len(outside) <= 28, options  # + --config, --resume


def test_a_warning_prints_as_one_line(monkeypatch, tmp_path):
    import safegrasp.evaluate as ev

    lines = []

    def evaluate(*args, **kwargs):
        lines.append(warnings.formatwarning("entries [10] never varied", UserWarning, "x.py", 1))

    monkeypatch.setattr(ev, "evaluate", evaluate)
    (tmp_path / "eval.md").write_text("")
    main(["eval", str(tmp_path)])
    assert lines == ["safegrasp: warning: entries [10] never varied\n"]
    assert warnings.formatwarning("w", UserWarning, "x.py", 1).startswith("x.py:1: ")
