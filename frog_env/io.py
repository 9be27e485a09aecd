"""Files written whole or not at all.

Every file the project writes goes through `atomic_path`: the writer fills a temporary file
in the target's folder, which is flushed to disk and renamed over the target only when the
writer returns. A kill (SIGKILL, SIGTERM, Ctrl-C) at any moment therefore leaves the target
absent, or as it was, or complete; never truncated.

    with atomic_path("out/sweep.csv") as tmp:
        table.to_csv(tmp)            # any writer that takes a path
    write_text("out/report.md", text)

A SIGKILL can leave only the hidden temporary (`.sweep.csv.*.tmp.csv`) behind, never a
truncated target. JSON is written strictly: NaN and infinity are not JSON, and are refused
with an error naming where they are.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

_UMASK = os.umask(0)  # read the process's umask (only by setting it), then restore it
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """A temporary path beside `target`, renamed over it when the block ends without error.

    The temporary name keeps the target's suffix (matplotlib and Pillow pick the format by
    it) and starts with a dot, so that a glob for the target's pattern does not see it.
    """
    target = Path(target)
    tmp = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent
        )
        os.close(fd)
        tmp = Path(name)
        # mkstemp's file is private (0600); the target gets the mode a plain open() would give.
        mode = target.stat().st_mode & 0o777 if target.exists() else 0o666 & ~_UMASK
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except OSError as exc:
        # The error is the target's: name it, not the hidden temporary (nor nothing, as a
        # full disk's or a file-size limit's errors do).
        if exc.errno is not None and (exc.filename is None or Path(exc.filename) == tmp):
            raise OSError(exc.errno, exc.strerror or str(exc), str(target)) from None
        raise
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)


def write_text(target: str | Path, text: str) -> None:
    """`Path.write_text`, atomically."""
    with atomic_path(target) as tmp:
        tmp.write_text(text)


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists, for `json.dumps`."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def _non_finite(data: Any, where: str = "") -> str | None:
    """The key path of the first NaN or infinity in `data`, or None."""
    data = _plain(data) if hasattr(data, "tolist") else data
    if isinstance(data, float) and not math.isfinite(data):
        return f"{where or 'the value'} is {data}"
    items = (
        data.items()
        if isinstance(data, Mapping)
        else (enumerate(data) if isinstance(data, (list, tuple)) else ())
    )
    for key, value in items:
        found = _non_finite(value, f"{where}.{key}" if where else str(key))
        if found:
            return found
    return None


def json_text(data: Any) -> str:
    """Pretty JSON of `data` (numpy values included); a ValueError naming the first NaN or
    infinity, which JSON cannot hold."""
    found = _non_finite(data)
    if found:
        raise ValueError(f"{found}: not valid in JSON")
    return json.dumps(data, indent=2, allow_nan=False, default=_plain)


def write_json(target: str | Path, data: Any) -> None:
    """`json_text(data)`, atomically."""
    try:
        text = json_text(data)
    except ValueError as exc:
        raise ValueError(f"{target}: {exc}") from None
    write_text(target, text + "\n")


def write_yaml(target: str | Path, data: Any) -> None:
    """`frog_env.config.yaml_files.yaml_text(data)`, atomically."""
    from .config.yaml_files import yaml_text

    write_text(target, yaml_text(data))
