"""report.md and a self-contained report.html from finished, evaluated runs.

``runs`` maps an algorithm to its run directories (one per seed). Each run
has ``progress.csv`` (training) and, once evaluated, ``episodes.jsonl``;
nothing here runs the simulator.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

import numpy as np

from safegrasp.checkpoint import write_json, write_text
from safegrasp.evaluate import PAPER_TRANSFER, evaluated_records
from safegrasp.logger import read_csv
from safegrasp.metrics import fmt, mean_ci, summarize
from safegrasp.report.figures import LABELS, learning_curves, smooth, transfer_figure

PAPER_TABLE2 = {"ppo": 13.11, "cppo": 10.96}
"""The paper's Table 2: average cost incurred per run."""


def training_cost(run_dir: Path) -> float:
    """A run's average cost: the mean over its epochs of AverageEpCost (Table 2's measure)."""
    rows = read_csv(Path(run_dir) / "progress.csv")
    vals = [r["AverageEpCost"] for r in rows if not np.isnan(r["AverageEpCost"])]
    return float(np.mean(vals)) if vals else float("nan")


def table2(runs: dict[str, list[Path]]) -> tuple[str, dict]:
    """Table 2 (average cost per run, mean and 95% CI across seeds) beside the paper's."""
    lines = [
        "| algorithm | seeds | average cost per run (95% CI) | paper | train success, last 10 epochs | "
        "cost rate (avg regret) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    data = {}
    for algo, dirs in runs.items():
        costs = [training_cost(d) for d in dirs]
        m, lo, hi = mean_ci(costs)
        rows = [read_csv(Path(d) / "progress.csv") for d in dirs]
        # Training success over the last 10 epochs (an epoch holds two episodes).
        succ = mean_ci([float(np.nanmean([x["SuccessRate"] for x in r[-10:]])) for r in rows])[0]
        rate = mean_ci([r[-1]["CostRate"] for r in rows])[0]
        data[algo] = {
            "seeds": len(dirs),
            "mean": m,
            "ci95": [lo, hi],
            "per_seed": costs,
            "train_success_last10": succ,
            "cost_rate": rate,
        }
        paper = PAPER_TABLE2.get(algo)
        lines.append(
            f"| {LABELS.get(algo, algo)} | {len(dirs)} | {fmt(m)} [{fmt(lo)}, {fmt(hi)}] | "
            f"{fmt(paper) if paper else '-'} | {fmt(succ, '.0%')} | {fmt(rate, '.4f')} |"
        )
    return "\n".join(lines), data


LAST_EPOCHS = 50
"""The safety table's training cost: the mean episode cost over the last this many epochs."""
BINDS = 1.1
"""A run keeps the limit if its last epochs' mean cost is at most this times the limit."""


def training_safety(run_dir: Path, cost_limit: float) -> dict:
    """The cost of learning of one run: the mean episode cost over its last
    ``LAST_EPOCHS`` epochs, its cumulative cost (with that of any attempt its stage
    check set aside in ``failed/``), the worst overshoot of the limit by the 10-epoch
    moving average, and how much the cost swings over the last epochs (std)."""
    rows = read_csv(Path(run_dir) / "progress.csv")
    failed = [read_csv(f) for f in sorted(Path(run_dir).glob("failed/*/progress.csv"))]
    spent = sum(float(f[-1]["CumulativeCost"]) for f in failed if f)
    cost = np.array([r["AverageEpCost"] for r in rows], dtype=float)
    last = cost[-LAST_EPOCHS:]
    smoothed = smooth(cost[None], 10)[0]
    return {
        "last_cost": float(np.nanmean(last)),
        "cumulative_cost": float(rows[-1]["CumulativeCost"]) + spent,
        "attempts": 1 + len(failed),
        "worst_overshoot": float(np.nanmax(smoothed) - cost_limit),
        "swing": float(np.nanstd(last)),
        "keeps_limit": bool(np.nanmean(last) <= BINDS * cost_limit),
    }


BOUNDS = {
    "success_rate": (0.0, 1.0),
    "violation_share": (0.0, 1.0),
    "worst_overshoot": (-math.inf, math.inf),
}
"""The values a safety-table column can take (the rest are >= 0), for its intervals."""


def safety_table(runs: dict[str, list[Path]], cost_limit: float) -> tuple[str, dict]:
    """Evaluation (success, episode cost, episodes with a violation, average regret,
    completion time) and the cost of learning, mean and 95% CI across seeds."""
    cols = {
        "success": ("success_rate", ".0%"),
        "episode cost": ("mean_episode_cost", ".2f"),
        "episodes with a violation": ("violation_share", ".0%"),
        "avg regret": ("average_regret", ".4f"),
        "completion (s)": ("mean_seconds", ".2f"),
        f"train cost, last {LAST_EPOCHS} epochs": ("last_cost", ".2f"),
        "cumulative train cost": ("cumulative_cost", ".0f"),
        "worst overshoot": ("worst_overshoot", ".2f"),
        f"cost std, last {LAST_EPOCHS}": ("swing", ".2f"),
    }
    lines = [
        "| algorithm | " + " | ".join(cols) + " | keeps the limit |",
        "| --- " * (len(cols) + 2) + "|",
    ]
    data = {}
    for algo, dirs in runs.items():
        per_seed = []
        for d in dirs:
            m = {**summarize(evaluated_records(Path(d))), **training_safety(d, cost_limit)}
            m["violation_share"] = m["episodes_with_violation"] / max(m["episodes"], 1)
            per_seed.append(m)
        row, data[algo] = [], {"per_seed": per_seed}
        for key, spec in cols.values():
            vals = [np.nan if m.get(key) is None else m[key] for m in per_seed]
            mean, lo, hi = mean_ci(vals, bounds=BOUNDS.get(key, (0.0, math.inf)))
            data[algo][key] = {"mean": mean, "ci95": [lo, hi]}
            row.append(f"{fmt(mean, spec)} [{fmt(lo, spec)}, {fmt(hi, spec)}]")
        kept = sum(m["keeps_limit"] for m in per_seed)
        row.append(f"{kept}/{len(per_seed)} seeds")
        lines.append(f"| {LABELS.get(algo, algo)} | " + " | ".join(row) + " |")
    return "\n".join(lines), data


def transfer(runs: list[Path]) -> dict[str, dict]:
    """Per-object metrics pooled over the episodes of the given runs' last evaluations."""
    pooled: dict[str, list[dict]] = {}
    for d in runs:
        for r in evaluated_records(Path(d)):
            pooled.setdefault(r["object"], []).append(r)
    return {name: summarize(rs) for name, rs in pooled.items()}


def transfer_table(per_object: dict[str, dict]) -> str:
    lines = [
        "| object | success (95% CI) | paper | mean completion (s) | episodes with violation | "
        "mean episode cost |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, m in per_object.items():
        lo, hi = m["success_ci95"]
        paper = PAPER_TRANSFER.get(name)
        lines.append(
            f"| {name} | {fmt(m['success_rate'], '.0%')} [{lo:.0%}, {hi:.0%}] | "
            f"{fmt(paper, '.0%') if paper else '-'} | {fmt(m['mean_seconds'])} | "
            f"{m['episodes_with_violation']}/{m['episodes']} | {fmt(m['mean_episode_cost'])} |"
        )
    return "\n".join(lines)


def write_report(out: Path, runs: dict[str, list[Path]], cost_limit: float | None = None) -> Path:
    """Figures, tables, report.md, report.html and report.json into ``out``; returns report.md."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures = {
        "Figure 4: learning curves": learning_curves(runs, out / "learning_curves.png", cost_limit)
    }
    t2, t2_data = table2(runs)
    sections = [
        "# safegrasp report",
        "",
        "Each of our numbers is printed beside the paper's. Runs: "
        + ", ".join(f"{a}: {len(d)} seeds" for a, d in runs.items())
        + ".",
        "",
        "## Table 2: average cost per run",
        "",
        "Average cost per run = the mean over training epochs of the average episode cost "
        "(steps with a cost per episode); mean and 95% CI across seeds.",
        "",
        t2,
        "",
    ]
    limit = cost_limit if cost_limit is not None else float("inf")
    safety, safety_data = safety_table(runs, limit)
    sections += [
        "## Safety: evaluation and the cost of learning",
        "",
        f"Evaluated on the runs' seeded layouts (policy mean); episode cost = steps with a cost. "
        f"Training cost over the last {LAST_EPOCHS} epochs; the worst overshoot is the "
        f"10-epoch moving average's largest excess over the limit d = {limit:g}; a run "
        f"keeps the limit if its last epochs average at most {BINDS:g} d. Mean [95% CI] "
        "across seeds.",
        "",
        safety,
        "",
    ]
    transfer_data = {}
    for algo, dirs in runs.items():
        per_object = transfer(dirs)
        if not per_object:
            continue
        transfer_data[algo] = per_object
        name = f"transfer_{algo}.png"
        figures[f"Figure 3 ({LABELS.get(algo, algo)}): zero-shot transfer"] = transfer_figure(
            per_object,
            PAPER_TRANSFER,
            out / name,
            f"Zero-shot transfer, {LABELS.get(algo, algo)}",
        )
        sections += [
            f"## Zero-shot transfer: {LABELS.get(algo, algo)} (Figure 3)",
            "",
            f"Evaluation episodes pooled over {len(dirs)} seeds; policy acting on its mean.",
            "",
            transfer_table(per_object),
            "",
        ]
    sections += ["## Figures", ""] + [f"![{t}]({p.name})" for t, p in figures.items()]
    md = "\n".join(sections) + "\n"
    write_text(out / "report.md", md)
    write_json(
        out / "report.json",
        {
            "table2": t2_data,
            "safety": safety_data,
            "transfer": transfer_data,
            "runs": {a: [str(d) for d in ds] for a, ds in runs.items()},
        },
    )
    write_text(out / "report.html", _html(md, figures))
    return out / "report.md"


def _html(md: str, figures: dict[str, Path]) -> str:
    """A self-contained page: the Markdown text (tables as <pre>) and the figures embedded."""
    body = []
    for block in md.split("\n\n"):
        if block.startswith("!["):
            continue
        if block.startswith("#"):
            level = len(block) - len(block.lstrip("#"))
            body.append(f"<h{level}>{html.escape(block.lstrip('# '))}</h{level}>")
        elif block.startswith("|"):
            body.append(f"<pre>{html.escape(block)}</pre>")
        else:
            body.append(f"<p>{html.escape(block)}</p>")
    for title, path in figures.items():
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        body.append(
            f"<h3>{html.escape(title)}</h3><img alt='{html.escape(title)}' "
            f"src='data:image/png;base64,{data}' style='max-width:100%'>"
        )
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>safegrasp report</title>"
        "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}pre{background:#f4f4f4;"
        "padding:8px}</style></head><body>" + "\n".join(body) + "</body></html>\n"
    )
