"""A user's first hour: the README Quickstart's main job, step by step, each in a fresh process.

    python benchmarks/bench_quickstart.py [--steps reproduce train ...] [--profile DIR] [--out DIR]

The steps are the `frogswim` commands of the Quickstart's first line, read from README.md
as they stand (the shipped settings), run one after another in a fresh folder, as a user
runs them. Each is timed from its start to its exit: wall time, and CPU time (user + system,
of the process and what it waited for). Goals (issue "A user's first hour"): the whole main
job in at most 120 s on 2 cores; reproduce, evaluate and biology in at most 20 s each.
Wall times depend on the machine's load, printed beside them; CPU time much less so.

`--profile DIR` runs each step under cProfile instead (DIR/<step>.prof, slower) and prints
where its time goes: the package's functions with the most cumulative time, and the imports.
"""

from __future__ import annotations

import argparse
import os
import pstats
import re
import resource
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOALS = {"reproduce": 20.0, "evaluate": 20.0, "biology": 20.0}  # wall seconds, each
WHOLE_GOAL = 120.0  # wall seconds, the whole main job


def quickstart_steps(readme: Path = ROOT / "README.md") -> dict[str, list[str]]:
    """The `frogswim` commands of the Quickstart's first command line, by sub-command."""
    block = re.search(r"## Quickstart.*?```bash\n(.*?)```", readme.read_text(), re.S).group(1)
    first = next(line for line in block.splitlines() if line.strip())
    steps = [shlex.split(part) for part in first.split("&&")]
    return {argv[1]: argv[1:] for argv in steps if argv[0] == "frogswim"}


def run_step(argv: list[str], cwd: Path, profile: Path | None) -> tuple[float, float, int]:
    """Wall and CPU seconds of `frogswim argv` in a fresh interpreter, and its exit code."""
    prefix = ["-m", "cProfile", "-o", str(profile)] if profile else []
    command = [sys.executable, *prefix, "-m", "frog_env.cli", *argv, "--quiet"]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
    }
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=env, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.returncode


def where_the_time_goes(profile: Path, top: int = 12) -> str:
    """The package's functions with the most cumulative time, and the heaviest imports of
    other packages (their top-level module, with everything it imports)."""
    stats = pstats.Stats(str(profile)).stats
    total = max(entry[3] for entry in stats.values())
    package = str(ROOT / "frog_env")
    ours, imports = [], []
    for (file, line, name), entry in stats.items():
        if file.startswith(package) and name != "<module>" and "cli" not in Path(file).parts:
            ours.append((entry[3], f"{Path(file).relative_to(ROOT)}:{line} {name}"))
        top_level = re.search(r"site-packages/([\w.]+)/__init__\.py$", file)
        if top_level and name == "<module>":
            imports.append((entry[3], f"import {top_level.group(1)}"))
    rows = sorted(ours, reverse=True)[:top] + sorted(imports, reverse=True)[:5]
    return "\n".join(f"    {sec:7.1f} s  {100 * sec / total:5.1f} %  {what}" for sec, what in rows)


def main() -> None:
    steps = quickstart_steps()
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", nargs="+", choices=list(steps), default=list(steps))
    parser.add_argument("--profile", type=Path, help="run each step under cProfile, into DIR")
    parser.add_argument("--out", type=Path, help="run folder (default: a temporary one)")
    args = parser.parse_args()
    if args.profile:
        args.profile.mkdir(parents=True, exist_ok=True)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"{cores} cores; load average {os.getloadavg()[0]:.2f} at the start")
    with tempfile.TemporaryDirectory(prefix="quickstart-") as scratch:
        cwd = args.out or Path(scratch)
        cwd.mkdir(parents=True, exist_ok=True)
        rows = []
        for name in args.steps:
            profile = args.profile / f"{name}.prof" if args.profile else None
            wall, cpu, code = run_step(steps[name], cwd, profile)
            load = os.getloadavg()[0]
            rows.append((name, wall, cpu))
            print(
                f"frogswim {shlex.join(steps[name])}: {wall:.1f} s wall, {cpu:.1f} s CPU "
                f"(exit {code}, load {load:.2f})",
                flush=True,
            )
            if profile:
                print(where_the_time_goes(profile), flush=True)
            if code:
                raise SystemExit(f"frogswim {name} failed (exit {code})")
    print()
    print("| step | wall (s) | CPU (s) | goal (wall) | met |")
    print("| --- | --- | --- | --- | --- |")
    for name, wall, cpu in rows:
        goal = GOALS.get(name)
        target = "-" if goal is None else f"<= {goal:g} s"
        met = "-" if goal is None else ("yes" if wall <= goal else "no")
        print(f"| {name} | {wall:.1f} | {cpu:.1f} | {target} | {met} |")
    if len(rows) == len(steps):
        wall, cpu = sum(r[1] for r in rows), sum(r[2] for r in rows)
        met = "yes" if wall <= WHOLE_GOAL else "no"
        print(f"| the whole main job | {wall:.1f} | {cpu:.1f} | <= {WHOLE_GOAL:g} s | {met} |")
    how = "profiled, so slower" if args.profile else "not profiled"
    print(f"\nload average {os.getloadavg()[0]:.2f} at the end ({how})")


if __name__ == "__main__":
    main()
