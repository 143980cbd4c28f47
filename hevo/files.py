"""Files that survive a kill: written to a temporary name and renamed into place, and JSON every reader parses.

A kill -9 at any instant leaves the old file or the new one, never half of either (`remove_orphans` in
hevo.evolve deletes the temporary files such a kill leaves).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np


def atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _finite(v: object) -> object:
    if isinstance(v, float):
        return v if np.isfinite(v) else None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_finite(x) for x in v]
    return v


def dumps(obj: object, indent: int | None = None) -> str:
    """JSON that every reader accepts: a float that is not finite (a fitness of a run that never ran) is null,
    never the NaN / Infinity tokens strict parsers refuse."""
    return json.dumps(_finite(obj), indent=indent, allow_nan=False)


def pid_alive(pid: int) -> bool:
    """Whether process `pid` exists: signal 0 checks without sending; EPERM means it exists as another user."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


MAX_INPUT_BYTES = 1 << 20  # tree, node, maze and sensor-table files are a few kilobytes


class NotText(ValueError):
    """A file a user gave that is too large, or not UTF-8 text; the message names it."""


def read_input_text(path: Path, what: str, max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The text of an input file, bounded in size and checked to be UTF-8 without NUL bytes, so no reader
    parses a binary or huge file.  OSError (missing, unreadable) is left to the caller, which knows what to say."""
    raw = Path(path).read_bytes()
    if len(raw) > max_bytes:
        raise NotText(f"{path}: {len(raw)} bytes; {what} is far smaller (at most {max_bytes})")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise NotText(f"{path}: not a text file (expected {what} in UTF-8)") from None
    if "\x00" in text:
        raise NotText(f"{path}: not a text file (NUL bytes; expected {what} in UTF-8)")
    return text


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write(path, text.encode("utf-8"))
