"""The safegrasp command wires every subcommand."""

import json
import warnings

import pytest

from safegrasp.cli import main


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
        'num_envs = 1\nvector = "sync"\ntensorboard = false\nepisodes = 1\nobjects = ["cube"]\n'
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
    assert "steps_per_epoch=999 must be a multiple of" in text and "num_envs=2" in text


def test_centre_constant_reaches_each_evaluation(tmp_path, monkeypatch, capsys):
    """``--centre-constant`` of eval, render, compare and demo is what they evaluate with."""
    import safegrasp.evaluate as ev
    import safegrasp.render as render
    import safegrasp.report.compare as cmp

    seen = []

    def evaluate(*args, **kwargs):  # (and how a warning would print: one line)
        seen.append(("eval", args[-1]))
        line = warnings.formatwarning("entries [10] never varied", UserWarning, "x.py", 1)
        assert line == "safegrasp: warning: entries [10] never varied\n"

    monkeypatch.setattr(ev, "evaluate", evaluate)
    report = tmp_path / "report.md"
    report.write_text("")
    monkeypatch.setattr(cmp, "compare", lambda *a, **kw: seen.append(("compare", kw)) or report)

    def record(run, *args, centre_constant=False, **kwargs):
        seen.append(("record", centre_constant))
        return [], [{}]

    monkeypatch.setattr(render, "record", record)
    monkeypatch.setattr(render, "save_video", lambda frames, path: path)
    (tmp_path / "eval.md").write_text("")
    (tmp_path / "cppo-s0").mkdir()
    (tmp_path / "cppo-s0" / "eval.md").write_text("")
    main(["eval", str(tmp_path), "--centre-constant"])
    main(["render", str(tmp_path), "--centre-constant", "--out", str(tmp_path / "e.gif")])
    main(["compare", "--out", str(tmp_path)])
    main(["demo", "--out", str(tmp_path), "--epochs", "1", "--centre-constant"])
    assert [s[0] for s in seen] == ["eval", "record", "compare", "compare", "record"]
    assert seen[0][1] is True and seen[1][1] is True
    assert seen[2][1]["centre_constant"] is False  # off unless asked
    assert seen[3][1]["centre_constant"] is True and seen[4][1] is True
    assert warnings.formatwarning("w", UserWarning, "x.py", 1).startswith("x.py:1: ")
