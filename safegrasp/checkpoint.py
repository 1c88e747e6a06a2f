"""Checkpoints and result files, written atomically and loaded without running code.

A file is written to a temporary name in the same directory, flushed to disk
and renamed over the target, so a crash leaves either the old file or the new
one, never half of one. Checkpoints load with ``torch.load(weights_only=True)``:
a pickled object that would execute code is refused.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import torch

_UMASK = os.umask(0)
os.umask(_UMASK)

FORMAT = 3
"""Version of the checkpoint layout; a different one is refused on load. Format 3: the
networks' layers as stacked per-expert tensors (``algos.networks.StackedMLP``), the
config with its ``runtime`` and ``demos`` tables."""


class CheckpointError(ValueError):
    """A checkpoint that is missing, truncated, corrupt, unsafe or of another version."""


def _atomic_write(path: Path, write) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give what open() would
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def remove_stale_temporaries(directory: Path) -> list[Path]:
    """Delete the temporary files that a writer killed mid-write left in ``directory``
    (a SIGKILL runs no cleanup; the target file itself is intact); returns them. Call it
    only where no other process writes: a run's directory when the run resumes."""
    stale = sorted(Path(directory).glob(".*.tmp"))
    for tmp in stale:
        tmp.unlink(missing_ok=True)
    return stale


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    _atomic_write(path, lambda f: f.write(data))


def write_text(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically."""
    write_text(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")


def save_checkpoint(path: Path, state: dict) -> None:
    """Save ``state`` (tensors, dicts, lists, numbers, strings) atomically."""
    state = {"format": FORMAT, **state}
    _atomic_write(path, lambda f: torch.save(state, f))


def load_checkpoint(path: Path) -> dict:
    """Load a checkpoint safely; raise :class:`CheckpointError` saying what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # truncated, corrupt, or holding a non-allowlisted object
        raise CheckpointError(
            f"cannot load checkpoint {path}: it is truncated, corrupt or holds objects that "
            f"would run code on load ({type(exc).__name__}: {str(exc).splitlines()[0][:200]})"
        ) from None
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        found = state.get("format") if isinstance(state, dict) else type(state).__name__
        raise CheckpointError(
            f"checkpoint {path} has format {found!r}; this safegrasp reads {FORMAT}"
        )
    return state
