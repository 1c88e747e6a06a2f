"""Reading the project's TOML files (configs, sweeps, objects) with one clear error."""

from __future__ import annotations

import tomllib
from pathlib import Path


def read_toml(path: str | Path, what: str) -> dict:
    """The table of TOML file ``path``; ``what`` names the kind of file in the errors."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{what} {path} does not exist")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{what} {path} is not valid TOML: {exc}") from None
