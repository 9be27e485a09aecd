"""Progress of long work, on a terminal only: tqdm bars and stage lines on stderr.

Shown when stderr is a terminal; silent when it is piped or redirected (logs, CI, captured
output), and silent everywhere after `configure(False)` (`frogswim ... --quiet`). Library
code calls these wherever it works for seconds; it never decides on its own whether to show.

    from frog_env import progress

    with progress.stage("grid optimum (33 x 33 x 21 strokes)"):   # one line before, one after
        values = model.simulate(...)
    for instance in progress.bar(instances, desc="objectives"):  # a bar over a Python loop
        ...
    with progress.bar(total=steps, desc="Adam") as bar:           # or updated by hand
        for _ in range(steps):
            ...
            bar.update()

Progress is written to stderr, so it is stderr that must be a terminal: as git and pip do,
`frogswim evaluate RUN --json > result.json` still shows it, `2> log.txt` does not.
"""

from __future__ import annotations

import contextlib
import sys
import time

_setting: bool | None = None  # None: shown when stderr is a terminal


def configure(on: bool | None) -> None:
    """Show progress (True), never (False), or when stderr is a terminal (None, the default)."""
    global _setting
    _setting = on


def enabled() -> bool:
    """Whether progress is shown now."""
    if _setting is not None:
        return _setting
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def bar(iterable=None, *, total=None, desc: str | None = None, unit: str = "it", **kwargs):
    """A tqdm bar on stderr (`kwargs` are tqdm's), disabled unless `enabled()`: iterate it, or
    `update()` it by hand, as a context manager. Removed from the screen when it ends."""
    from tqdm import tqdm

    kwargs.setdefault("leave", False)
    kwargs.setdefault("dynamic_ncols", True)
    return tqdm(
        iterable,
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=not enabled(),
        **kwargs,
    )


def note(text: str) -> None:
    """One line of progress (no result: results go to stdout)."""
    if enabled():
        print(text, file=sys.stderr, flush=True)


@contextlib.contextmanager
def stage(text: str):
    """`text ...` when the block starts and `text: N s` when it ends (nothing if it fails:
    the error says why)."""
    note(f"{text} ...")
    start = time.perf_counter()
    yield
    note(f"{text}: {time.perf_counter() - start:.1f} s")
