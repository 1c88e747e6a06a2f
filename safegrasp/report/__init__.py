"""Tables, figures and the report of a comparison of runs (paper §5.4, §5.5, §6)."""

from safegrasp.report.report import PAPER_TABLE2, write_report

__all__ = ["PAPER_TABLE2", "write_report"]
