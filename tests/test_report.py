"""The report from fixture runs: files exist and tables equal the fixtures' numbers."""

import json

import pytest

from safegrasp.report import write_report
from safegrasp.report.report import training_cost

HEADER = (
    "Epoch,AverageEpRet,AverageEpCost,EpLen,SuccessRate,TotalEnvInteracts,CostRate,CumulativeCost\n"
)


def fixture_run(path, costs, success_last, episodes):
    path.mkdir(parents=True)
    rows = [
        f"{i},{-100 + 10 * i},{c},500,{success_last if i == len(costs) - 1 else 0.0},"
        f"{1000 * (i + 1)},0.01,{sum(costs[: i + 1])}\n"
        for i, c in enumerate(costs)
    ]
    (path / "progress.csv").write_text(HEADER + "".join(rows))
    recs = [
        {"object": o, "success": s, "steps": 40, "sim_seconds": 1.67, "cost": 0.0, "return": 1.0}
        for o, s in episodes
    ]
    (path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))
    return path


def test_report_numbers_equal_the_fixtures(tmp_path):
    ppo = [
        fixture_run(tmp_path / "ppo-s0", [20.0, 10.0], 0.5, [("cube", True), ("cube", False)]),
        fixture_run(tmp_path / "ppo-s1", [30.0, 20.0], 1.0, [("cube", True), ("soap", True)]),
    ]
    cppo = [fixture_run(tmp_path / "cppo-s0", [4.0, 2.0], 1.0, [("cube", True), ("remote", False)])]
    assert training_cost(ppo[0]) == 15.0
    md = write_report(tmp_path / "out", {"ppo": ppo, "cppo": cppo}, cost_limit=25.0).read_text()
    for name in (
        "report.md",
        "report.html",
        "report.json",
        "learning_curves.png",
        "transfer_ppo.png",
        "transfer_cppo.png",
    ):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    data = json.loads((tmp_path / "out" / "report.json").read_text())
    assert data["table2"]["ppo"]["mean"] == pytest.approx(20.0)  # (15 + 25) / 2
    assert data["table2"]["cppo"]["mean"] == pytest.approx(3.0)
    assert data["table2"]["ppo"]["train_success_last10"] == pytest.approx(0.375)  # (0.25 + 0.5) / 2
    assert data["transfer"]["ppo"]["cube"]["success_rate"] == pytest.approx(2 / 3)
    assert data["transfer"]["ppo"]["soap"]["successes"] == 1
    assert "| PPO | 2 | 20.00" in md and "13.11" in md and "10.96" in md
    assert "| cube | 67%" in md
    html = (tmp_path / "out" / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 3


def test_the_safety_table_gives_the_cost_of_learning(tmp_path):
    costs = [20.0] * 10 + [6.0] * 50  # overshoots early, then sits 20% over the limit of 5
    run = fixture_run(tmp_path / "cppo-s0", costs, 1.0, [("cube", True), ("cube", False)])
    lines = (run / "episodes.jsonl").read_text().splitlines()
    first = json.loads(lines[0])
    (run / "episodes.jsonl").write_text(json.dumps({**first, "cost": 3.0}) + "\n" + lines[1] + "\n")
    failed = fixture_run(run / "failed" / "lift-1", [9.0, 9.0], 0.0, [])
    assert failed.is_dir()
    kept = fixture_run(tmp_path / "pid-s0", [4.0] * 60, 1.0, [("cube", True)])
    write_report(tmp_path / "out", {"cppo": [run], "pid": [kept]}, cost_limit=5.0)
    data = json.loads((tmp_path / "out" / "report.json").read_text())["safety"]
    cppo = data["cppo"]["per_seed"][0]
    assert cppo["last_cost"] == pytest.approx(6.0) and not cppo["keeps_limit"]
    assert cppo["worst_overshoot"] == pytest.approx(15.0)  # the 10-epoch average of 20s
    assert cppo["cumulative_cost"] == pytest.approx(500.0 + 18.0)  # with the failed attempt
    assert cppo["attempts"] == 2 and cppo["swing"] == pytest.approx(0.0)
    assert data["cppo"]["mean_episode_cost"]["mean"] == pytest.approx(1.5)  # (3 + 0) / 2
    assert data["cppo"]["violation_share"]["mean"] == pytest.approx(0.5)
    assert data["pid"]["per_seed"][0]["keeps_limit"]
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| cPPO (PPO-Lagrangian) | 50%" in md and "0/1 seeds" in md and "1/1 seeds" in md
