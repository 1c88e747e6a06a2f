"""Per-epoch metrics: a CSV with the reference's column names, and TensorBoard.

``progress.csv`` holds only quantities that a seed determines, so the same
seed on the same machine gives an identical file; wall-clock figures (steps
per second, time) go to ``timing.csv`` and TensorBoard.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from safegrasp.checkpoint import write_text

TIMING_KEYS = ("StepsPerSec", "Time")


def _write_csv(path: Path, rows: list[dict]) -> None:
    buf = io.StringIO()
    if rows:
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    write_text(path, buf.getvalue())


def read_csv(path: Path, numeric: bool = True) -> list[dict]:
    """Rows of a CSV written by :class:`EpochLogger`, as dicts of floats (or the raw strings)."""
    path = Path(path)
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in row.items()} for row in rows] if numeric else rows


class EpochLogger:
    """Appends one row per epoch; on resume, drops rows past the checkpoint's epoch."""

    def __init__(self, run_dir: Path, start_epoch: int = 0, tensorboard: bool = True) -> None:
        self.run_dir = Path(run_dir)
        # Raw strings, so rows kept on resume are rewritten byte for byte.
        self.rows = self._before(self.run_dir / "progress.csv", start_epoch)
        self.timing = self._before(self.run_dir / "timing.csv", start_epoch)
        self.writer = None
        if tensorboard:
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(str(self.run_dir / "tb"), purge_step=start_epoch)

    @staticmethod
    def _before(path: Path, epoch: int) -> list[dict]:
        return [r for r in read_csv(path, numeric=False) if int(r["Epoch"]) < epoch]

    def log(self, epoch: int, metrics: dict[str, float]) -> None:
        """Record ``metrics`` for ``epoch``, rewriting both CSVs atomically."""
        row = {"Epoch": epoch, **{k: v for k, v in metrics.items() if k not in TIMING_KEYS}}
        self.rows.append(row)
        self.timing.append({"Epoch": epoch, **{k: metrics[k] for k in TIMING_KEYS if k in metrics}})
        _write_csv(self.run_dir / "progress.csv", self.rows)
        _write_csv(self.run_dir / "timing.csv", self.timing)
        if self.writer is not None:
            for key, value in metrics.items():
                self.writer.add_scalar(key, value, epoch)
            self.writer.flush()

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
