"""What a threaded kernel call costs beyond its strokes, as ratios measured in one process.

Under passive waiting (`frog_env.compile.jit.THREADING_ENVIRONMENT`) the threads sleep
between parallel regions, and each region wakes them. Timed per call, with a little Python
work between calls (an env step's own), interleaved rounds, medians:
1. an empty parallel region (numba `prange`, one iteration a thread);
2. the kernel's threaded build on 2 strokes, against its serial build on the same strokes:
   the difference is the threaded call's fixed cost, a wake-up per parallel region;
3. the threaded build on 1024 strokes (the vector env's batch), against the serial build.

    python benchmarks/bench_threads.py [--busy N]
"""

import argparse
import statistics
import time

import numpy as np
from bench_env import run_with_busy_cores

import frog_env
from frog_env.compile.jit import njit, prange, thread_count
from frog_env.kernel import integrator


@njit(parallel=True)
def empty_region(flags):
    for c in prange(flags.shape[0]):
        flags[c] += 1.0


def between_calls():
    """About 30 us of Python, as an env step does between its kernel calls."""
    total = 0
    for i in range(2000):
        total += i
    return total


def seconds_per_call(call, calls):
    times = []
    for _ in range(calls):
        between_calls()
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    run_with_busy_cores(parser, measure)


def measure(args):
    threads = thread_count()  # launches numba's threads under the package's environment
    model = frog_env.load_model()
    p_values, lp_values = model._kernel_params
    rng = np.random.default_rng(0)

    def kernel(n, build, chunks):
        strokes = (rng.uniform(0, 0.8, n), rng.uniform(0, 60, n), rng.uniform(-3, 3, n))
        arguments = (*strokes, np.zeros(n), p_values, lp_values, None, None, model.steps)
        return lambda: build(*arguments, False, False, chunks)

    flags = np.zeros(threads)
    calls = {
        "empty parallel region": lambda: empty_region(flags),
        "threaded, 2 strokes": kernel(2, integrator._integrate_parallel, threads),
        "serial, 2 strokes": kernel(2, integrator.integrate_serial, 1),
        "threaded, 1024 strokes": kernel(1024, integrator._integrate_parallel, threads),
        "serial, 1024 strokes": kernel(1024, integrator.integrate_serial, 1),
    }
    for call in calls.values():
        call()  # compile, or load numba's cache
    times = {name: [] for name in calls}
    for _ in range(args.rounds):
        for name, call in calls.items():
            times[name].append(seconds_per_call(call, 20 if "1024" in name else 200))
    us = {name: statistics.median(t) * 1e6 for name, t in times.items()}
    print(f"{args.busy} other core(s) busy; {threads} threads; medians of {args.rounds} rounds")
    for name, value in us.items():
        print(f"  {name:24s} {value:8.1f} us")
    fixed = us["threaded, 2 strokes"] - us["serial, 2 strokes"]
    print(
        f"threaded call's fixed cost {fixed:.1f} us = "
        f"{fixed / us['empty parallel region']:.2f} empty regions; "
        f"1024 strokes threaded: 1/{us['serial, 1024 strokes'] / us['threaded, 1024 strokes']:.2f}"
        f" of serial"
    )


if __name__ == "__main__":
    main()
