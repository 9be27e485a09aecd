"""A user's first minute: time to the first step of FrogSwim-v0 in a fresh process.

    python benchmarks/bench_startup.py [--repeats 5]     (Swimmer-v5 needs gymnasium[mujoco])

Each time is the wall time of a fresh subprocess, from its start to the end of its first
`step()`, the median over `--repeats`. Goals, as ratios measured in this one run:
- warm (compiled code in the cache): at most 1.5x Swimmer-v5's;
- cold (empty cache folder): at most 5 s;
- 8 AsyncVectorEnv workers, cold: at most 1.2x one cold process (one compiles, the others
  wait for it and load its result: frog_env.jit's compile lock).
Where the ahead-of-time kernels are in use (frog_env.precompiled, built by `pip install`),
nothing is compiled before the first step, warm or cold. Then what 8 workers add to one
process is AsyncVectorEnv's own start (8 forked workers and their pipes), which 8 Swimmer-v5
workers pay as well: both are measured, and 8 cold workers against 8 warm ones show that a
cold cache adds no compile.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from frog_env import precompiled

FIRST_STEP = """
import gymnasium as gym
{imports}
env = gym.make({env_id!r})
env.reset(seed=0)
env.step(env.action_space.sample())
"""
ASYNC_FIRST_STEP = """
import gymnasium as gym
{imports}
envs = gym.vector.AsyncVectorEnv([lambda: gym.make({env_id!r})] * {workers})
envs.reset(seed=0)
envs.step(envs.action_space.sample())
envs.close()
"""
IMPORT_ONLY = "import frog_env"
IMPORT_NUMBA = "import numba"
# Everything but the first step: the step's own cost is the kernel's load (or compile).
MAKE_ONLY = "import gymnasium as gym, frog_env; gym.make('FrogSwim-v0').reset(seed=0)"


def seconds(code: str, cache_dir: str | None = None) -> float:
    """Wall time of a fresh interpreter running `code` (NUMBA_CACHE_DIR=cache_dir if given)."""
    return wall_and_cpu_seconds(code, cache_dir)[0]


def wall_and_cpu_seconds(code: str, cache_dir: str | None = None) -> tuple[float, float]:
    """Wall and CPU (user + system) time of a fresh interpreter running `code`, and of the
    processes it waits for; the CPU time does not grow when other work shares the cores."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def median_seconds(code: str, repeats: int, cache_dir: str | None = None) -> float:
    return statistics.median(seconds(code, cache_dir) for _ in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per warm measurement")
    parser.add_argument("--workers", type=int, default=8, help="AsyncVectorEnv workers")
    args = parser.parse_args()

    frog = FIRST_STEP.format(imports="import frog_env", env_id="FrogSwim-v0")
    swimmer = FIRST_STEP.format(imports="", env_id="Swimmer-v5")
    with tempfile.TemporaryDirectory() as cold_one, tempfile.TemporaryDirectory() as cold_many:
        cold, cold_cpu = wall_and_cpu_seconds(frog, cold_one)
        cold_async = seconds(
            ASYNC_FIRST_STEP.format(
                imports="import frog_env", env_id="FrogSwim-v0", workers=args.workers
            ),
            cold_many,
        )
        swimmer_async = median_seconds(
            ASYNC_FIRST_STEP.format(imports="", env_id="Swimmer-v5", workers=args.workers),
            args.repeats,
        )
        seconds(frog)  # the default cache, warm for the warm runs
        warm = median_seconds(frog, args.repeats)
        warm_async = median_seconds(
            ASYNC_FIRST_STEP.format(
                imports="import frog_env", env_id="FrogSwim-v0", workers=args.workers
            ),
            args.repeats,
        )
        reference = median_seconds(swimmer, args.repeats)
        import_only = median_seconds(IMPORT_ONLY, args.repeats)
        import_numba = median_seconds(IMPORT_NUMBA, args.repeats)
        make_only = median_seconds(MAKE_ONLY, args.repeats)
        python = median_seconds("pass", args.repeats)

    rows = [
        ("python, nothing imported", python, ""),
        ("import frog_env", import_only, ""),
        ("import numba", import_numba, ""),
        ("FrogSwim-v0, make + reset, no step", make_only, ""),
        ("Swimmer-v5, first step", reference, ""),
        (
            "FrogSwim-v0, first step, warm",
            warm,
            f"{warm / reference:.2f}x Swimmer-v5 (goal <= 1.5x)",
        ),
        ("FrogSwim-v0, first step, cold", cold, f"goal <= 5 s (CPU time {cold_cpu:.1f} s)"),
        (
            f"{args.workers} async workers, first step, cold",
            cold_async,
            f"{cold_async / cold:.2f}x one cold process (goal <= 1.2x)",
        ),
        (
            f"{args.workers} async workers, first step, warm",
            warm_async,
            f"cold ones take {cold_async / warm_async:.2f}x",
        ),
        (
            f"{args.workers} async Swimmer-v5 workers, first step",
            swimmer_async,
            f"{swimmer_async / reference:.2f}x one Swimmer-v5 process; "
            f"FrogSwim's cold ones take {cold_async / swimmer_async:.2f}x",
        ),
    ]
    print(
        f"Time to the first step, fresh process (median of {args.repeats} when warm), "
        f"{os.cpu_count()} CPUs; ahead-of-time kernels "
        f"{'in use' if precompiled.in_use() else 'not in use: numba compiles when cold'}"
    )
    for name, value, note in rows:
        print(f"  {name:<42} {value:7.2f} s  {note}")


if __name__ == "__main__":
    main()
