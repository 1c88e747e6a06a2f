"""The paper's figures from run directories (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from safegrasp.logger import read_csv  # noqa: E402

COLORS = {"ppo": "tab:blue", "cppo": "tab:red", "pid": "tab:green"}
LABELS = {"ppo": "PPO", "cppo": "cPPO (PPO-Lagrangian)", "pid": "PID-Lagrangian"}


def _curves(run_dirs: list[Path], key: str) -> tuple[np.ndarray, np.ndarray]:
    """Steps and values (runs x epochs) of ``key``, cut to the shortest run."""
    rows = [read_csv(Path(d) / "progress.csv") for d in run_dirs]
    rows = [r for r in rows if r]
    n = min(len(r) for r in rows)
    steps = np.array([row["TotalEnvInteracts"] for row in rows[0][:n]])
    values = np.array([[row[key] for row in r[:n]] for r in rows], dtype=float)
    return steps, values


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis (NaN-aware), same length."""
    if window <= 1:
        return values
    out = np.empty_like(values)
    for i in range(values.shape[-1]):
        out[..., i] = np.nanmean(values[..., max(0, i - window + 1) : i + 1], axis=-1)
    return out


def learning_curves(
    runs: dict[str, list[Path]], out: Path, cost_limit: float | None, window: int = 10
) -> Path:
    """Figure 4: return, cost and success per epoch, mean and min-max band over seeds.

    Each run's curve is a trailing moving average over ``window`` epochs (an
    epoch holds only two 500-step episodes, so raw epochs are noisy).
    """
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), constrained_layout=True)
    for algo, dirs in runs.items():
        for ax, key in zip(axes, ("AverageEpRet", "AverageEpCost", "SuccessRate"), strict=True):
            steps, v = _curves(dirs, key)
            v = smooth(v, window)
            mean = np.nanmean(v, axis=0)
            ax.plot(
                steps,
                mean,
                color=COLORS.get(algo),
                label=f"{LABELS.get(algo, algo)} ({len(dirs)} seeds)",
            )
            if len(dirs) > 1:
                ax.fill_between(
                    steps,
                    np.nanmin(v, axis=0),
                    np.nanmax(v, axis=0),
                    color=COLORS.get(algo),
                    alpha=0.2,
                )
    if cost_limit is not None:
        axes[1].axhline(
            cost_limit, color="k", ls="--", lw=1, label=f"cost limit d = {cost_limit:g}"
        )
    axes[0].set(title="Average episode return", xlabel="environment steps", ylabel="return")
    axes[1].set(
        title="Average episode cost",
        xlabel="environment steps",
        ylabel="cost per episode (steps with a cost)",
    )
    axes[2].set(title="Training success", xlabel="environment steps", ylabel="success rate")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x / 1000:.0f}k"))
    fig.suptitle(f"Learning curves (paper Figure 4); moving average over {window} epochs")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def transfer_figure(
    per_object: dict[str, dict], paper: dict[str, float], out: Path, title: str
) -> Path:
    """Figure 3: success rate (95% CI) and completion time per object, with the paper's success."""
    names = list(per_object)
    x = np.arange(len(names))
    rate = np.array([per_object[n]["success_rate"] for n in names], dtype=float)
    lo = np.array([per_object[n]["success_ci95"][0] for n in names])
    hi = np.array([per_object[n]["success_ci95"][1] for n in names])
    secs = [per_object[n]["mean_seconds"] for n in names]
    fig, ax = plt.subplots(figsize=(max(8, 0.6 * len(names) + 2), 4.4), constrained_layout=True)
    ax.bar(
        x - 0.2,
        rate * 100,
        0.4,
        yerr=[(rate - lo) * 100, (hi - rate) * 100],
        capsize=3,
        color="tab:red",
        label="ours (95% Wilson CI)",
    )
    ax.bar(x + 0.2, [paper.get(n, np.nan) * 100 for n in names], 0.4, color="0.7", label="paper")
    ax.set(ylabel="success rate (%)", ylim=(0, 105), xticks=x, title=title)
    ax.set_xticklabels(names, rotation=30, ha="right")
    ax2 = ax.twinx()
    ax2.plot(
        x, [s if s is not None else np.nan for s in secs], "ko-", label="ours: mean completion time"
    )
    ax2.set_ylabel("completion time of successes (s, simulated)")
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="lower left")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
