"""The fast test tier against the whole suite: its wall time and its coverage of frog_env/.

    python benchmarks/bench_test_tiers.py [--fast-only]

Times `python -m pytest -q -m "not slow"` as it is run (the target: within 2 minutes on 2
cores), then runs it and the whole suite `python -m pytest -q` under coverage.py (line
coverage of frog_env/ in the pytest process; the tests' own subprocesses are not traced),
each in a fresh process from the repository root. Target: the fast tier's coverage within 5
points of the whole suite's (docs/architecture.md). Compiled code is not traced by
coverage.py in either tier, so the two are compared alike; tracing slows Python-heavy tests
(optimisers, figures) about 1.6x, so the timed run is the plain one. Needs `coverage`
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


def pytest_command(marker: str | None) -> list[str]:
    return ["-m", "pytest", "-q", "-p", "no:cacheprovider", *(["-m", marker] if marker else [])]


def run_pytest(command: list[str]) -> float:
    """Wall seconds of one pytest run in a fresh process, from the repository root."""
    start = time.perf_counter()
    finished = subprocess.run(
        [sys.executable, *command],
        cwd=ROOT,
        env={**os.environ, "CI": "true"},
        # As from a terminal: a background job's ignored SIGINT would fail the Ctrl-C tests.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    seconds = time.perf_counter() - start
    if finished.returncode != 0:
        sys.exit(f"pytest failed (exit {finished.returncode}); fix the tests before timing them")
    return seconds


def coverage_of(marker: str | None, data_dir: Path) -> float:
    """Percent of frog_env/'s lines covered by one pytest run."""
    data = data_dir / ".coverage"
    traced = ["-m", "coverage", "run", f"--data-file={data}", "--source=frog_env"]
    run_pytest([*traced, "--parallel-mode", *pytest_command(marker)])
    combine = [sys.executable, "-m", "coverage", "combine", f"--data-file={data}"]
    subprocess.run(combine + [str(data_dir)], cwd=ROOT, check=True, capture_output=True)
    report = [sys.executable, "-m", "coverage", "json", f"--data-file={data}", "-o", "-"]
    out = subprocess.run(report, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return float(json.loads(out)["totals"]["percent_covered"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fast-only", action="store_true", help="skip the whole suite")
    args = parser.parse_args()
    fast_s = run_pytest(pytest_command("not slow"))
    print(f"fast tier: {fast_s:.0f} s (target <= {FAST_BUDGET_S:.0f})")
    with tempfile.TemporaryDirectory() as fast_dir, tempfile.TemporaryDirectory() as all_dir:
        fast_cov = coverage_of("not slow", Path(fast_dir))
        print(f"fast tier: coverage {fast_cov:.1f} %")
        if args.fast_only:
            return
        all_cov = coverage_of(None, Path(all_dir))
        print(f"whole suite: coverage {all_cov:.1f} %")
        print(f"coverage gap: {all_cov - fast_cov:.1f} points (target <= {COVERAGE_GAP:.0f})")


if __name__ == "__main__":
    main()
