"""Reading the project's TOML files (configs, sweeps, objects) with one clear error,
and the mark of their keys that are not command-line flags."""

from __future__ import annotations

import tomllib
from pathlib import Path

import tyro

FileOnly = tyro.conf.Suppress
"""A key of config files, not a flag of ``safegrasp train``: the settings a recipe or a
preset sets (Place's pick, the moving hazard, the physics) rather than what a run
varies."""


def read_toml(path: str | Path, what: str) -> dict:
    """The table of TOML file ``path``; ``what`` names the kind of file in the errors."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{what} {path} does not exist")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{what} {path} is not valid TOML: {exc}") from None
