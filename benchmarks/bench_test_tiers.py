"""The fast test tier against the whole suite: its wall time and its coverage of frog_env/.

    python benchmarks/bench_test_tiers.py [--fast-only]

Runs `python -m pytest -q -m "not slow"` and then `python -m pytest -q` under coverage.py
(line coverage of frog_env/ in the pytest process; the tests' own subprocesses are not
traced), each in a fresh process from the repository root. Targets (docs/architecture.md):
the fast tier within 2 minutes on 2 cores, its coverage within 5 points of the whole
suite's. Compiled code is
not traced by coverage.py in either tier, so the two are compared alike. Needs `coverage`
(`pip install -e ".[bench]"`).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FAST_BUDGET_S, COVERAGE_GAP = 120.0, 5.0


def run_tier(marker: str | None, data_dir: Path) -> tuple[float, float]:
    """(wall seconds, percent of frog_env/'s lines covered) of one pytest run."""
    data = data_dir / ".coverage"
    command = [sys.executable, "-m", "coverage", "run", f"--data-file={data}"]
    command += ["--source=frog_env", "--parallel-mode", "-m", "pytest", "-q"]
    command += ["-p", "no:cacheprovider"]
    command += ["-m", marker] if marker else []
    start = time.perf_counter()
    finished = subprocess.run(
        command,
        cwd=ROOT,
        env={**os.environ, "CI": "true"},
        # As from a terminal: a background job's ignored SIGINT would fail the Ctrl-C tests.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    seconds = time.perf_counter() - start
    if finished.returncode != 0:
        sys.exit(f"pytest failed (exit {finished.returncode}); fix the tests before timing them")
    combine = [sys.executable, "-m", "coverage", "combine", f"--data-file={data}"]
    subprocess.run(combine + [str(data_dir)], cwd=ROOT, check=True, capture_output=True)
    report = [sys.executable, "-m", "coverage", "json", f"--data-file={data}", "-o", "-"]
    out = subprocess.run(report, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return seconds, float(json.loads(out)["totals"]["percent_covered"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fast-only", action="store_true", help="skip the whole suite")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as fast_dir, tempfile.TemporaryDirectory() as all_dir:
        fast_s, fast_cov = run_tier("not slow", Path(fast_dir))
        budget = f"target <= {FAST_BUDGET_S:.0f}"
        print(f"fast tier: {fast_s:.0f} s ({budget}), coverage {fast_cov:.1f} %")
        if args.fast_only:
            return
        all_s, all_cov = run_tier(None, Path(all_dir))
        print(f"whole suite: {all_s:.0f} s, coverage {all_cov:.1f} %")
        print(
            f"coverage gap: {all_cov - fast_cov:.1f} points (target <= {COVERAGE_GAP:.0f}); "
            f"the fast tier takes {fast_s / all_s:.2f} of the whole suite's time"
        )


if __name__ == "__main__":
    main()
