"""Checks of a command's arguments made before any work, so that a bad one costs nothing:
`UsageError` (one line, exit code 2) and the output paths' checks."""

from __future__ import annotations

import os
from pathlib import Path


class UsageError(Exception):
    """A bad command-line argument; reported in one line with exit code 2."""


def writable(path: Path, option: str) -> None:
    """Refuse at once, before any work, an output path that cannot be written: the nearest
    folder of it that exists must be a writable folder."""
    existing = next(p for p in (path, *path.parents) if p.exists() or p == Path(p.anchor))
    if not existing.is_dir():
        raise UsageError(f"{option} {path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: {existing} is not writable")


def output_file(path: str | None, option: str = "--out") -> None:
    if path is not None and Path(path).is_dir():
        raise UsageError(f"{option} {path} is a directory; give a file name")
    if path is not None:
        writable(Path(path).absolute().parent, option)


def output_folder(path: str | None) -> None:
    if path is None:
        return
    if Path(path).exists() and not Path(path).is_dir():
        raise UsageError(f"--out {path} is a file; give a directory")
    writable(Path(path).absolute(), "--out")


def argument_text(args) -> str:
    text = "" if args.row_bounds else f" --starts {args.starts} --samples {args.samples}"
    text += f" --out {args.out}"
    text += f" --spec {args.spec}" if args.spec else ""
    return text + (f" --config {args.config}" if args.config else "")
