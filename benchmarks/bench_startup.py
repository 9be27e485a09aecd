"""A user's first minute: time to the first step of FrogSwim-v0 in a fresh process.

    python benchmarks/bench_startup.py [--repeats 5]     (Swimmer-v5 needs gymnasium[mujoco])

Each time is the wall time of a fresh subprocess, from its start to the end of its first
`step()`: the median of all its runs in `--repeats` rounds, each ratio the median of its pairs
of runs made back to back. Goals:
- warm (compiled code in the cache): at most 1.5x Swimmer-v5's;
- cold (an empty cache folder for each run): at most 5 s;
- 8 AsyncVectorEnv workers, cold: at most 1.2x one cold process.
Where the ahead-of-time kernels are in use (frog_env.compile.precompiled, built by `pip install`),
nothing is compiled before the first step, warm or cold, so 8 cold workers take as long as
8 warm ones. What 8 workers add to one process is then AsyncVectorEnv's own start (a dummy
env in the parent, 8 forked workers, their pipes), which Gymnasium's floor shows: an env that
does nothing (with Gymnasium, numpy and PyYAML imported), measured the same way.
"""

from __future__ import annotations

import argparse
import os
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from frog_env.compile import precompiled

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
# Gymnasium's own floor: an env that does nothing, with the libraries frog_env imports.
NO_OP_ENV = """
import numpy as np, yaml
class NoOp(gym.Env):
    observation_space = gym.spaces.Box(-1.0, 1.0, (4,))
    action_space = gym.spaces.Box(-1.0, 1.0, (3,))
    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(4, np.float32), {}
    def step(self, action):
        return np.zeros(4, np.float32), 0.0, False, False, {}
gym.register("NoOp-v0", entry_point=NoOp)
"""
IMPORT_ONLY = "import frog_env"
IMPORT_NUMBA = "import numba"
# Everything but the first step: the step's own cost is the kernel's load (or compile).
MAKE_ONLY = "import gymnasium as gym, frog_env; gym.make('FrogSwim-v0').reset(seed=0)"


def wall_and_cpu_seconds(code: str, cache_dir: str | None = None) -> tuple[float, float]:
    """Wall and CPU (user + system) time of a fresh interpreter running `code`, and of the
    processes it waits for, with NUMBA_CACHE_DIR=cache_dir if given."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def cold_wall_and_cpu_seconds(code: str) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as empty_cache:
        return wall_and_cpu_seconds(code, empty_cache)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="rounds of every comparison")
    parser.add_argument("--workers", type=int, default=8, help="AsyncVectorEnv workers")
    args = parser.parse_args()

    frog = FIRST_STEP.format(imports="import frog_env", env_id="FrogSwim-v0")
    frog_async = ASYNC_FIRST_STEP.format(
        imports="import frog_env", env_id="FrogSwim-v0", workers=args.workers
    )
    swimmer = FIRST_STEP.format(imports="", env_id="Swimmer-v5")
    swimmer_async = ASYNC_FIRST_STEP.format(imports="", env_id="Swimmer-v5", workers=args.workers)
    no_op = FIRST_STEP.format(imports=NO_OP_ENV, env_id="NoOp-v0")
    no_op_async = ASYNC_FIRST_STEP.format(imports=NO_OP_ENV, env_id="NoOp-v0", workers=args.workers)
    measurements = {
        "python": lambda: wall_and_cpu_seconds("pass"),
        "import": lambda: wall_and_cpu_seconds(IMPORT_ONLY),
        "numba": lambda: wall_and_cpu_seconds(IMPORT_NUMBA),
        "make": lambda: wall_and_cpu_seconds(MAKE_ONLY),
        "swimmer": lambda: wall_and_cpu_seconds(swimmer),
        "warm": lambda: wall_and_cpu_seconds(frog),
        "cold": lambda: cold_wall_and_cpu_seconds(frog),
        "cold_async": lambda: cold_wall_and_cpu_seconds(frog_async),
        "warm_async": lambda: wall_and_cpu_seconds(frog_async),
        "swimmer_async": lambda: wall_and_cpu_seconds(swimmer_async),
        "no_op": lambda: wall_and_cpu_seconds(no_op),
        "no_op_async": lambda: wall_and_cpu_seconds(no_op_async),
    }
    # Each ratio's two runs are made back to back, in turns first and second, and the pairs
    # in a new order each round: this machine's speed drifts over seconds, and a ratio of two
    # runs far apart would measure the drift.
    pairs = [
        ("warm", "swimmer"),
        ("cold_async", "cold"),
        ("cold_async", "warm_async"),
        ("swimmer_async", "swimmer"),
        ("cold_async", "swimmer_async"),
        ("no_op_async", "no_op"),
        ("python", "import"),
        ("numba", "make"),
    ]
    wall_and_cpu_seconds(frog)  # the default cache, warm for the warm runs
    runs = {name: [] for name in measurements}
    pair_walls = {pair: [] for pair in pairs}
    shuffler = random.Random(0)
    for turn in range(args.repeats):
        for pair in shuffler.sample(pairs, len(pairs)):
            measured = {}
            for name in pair if turn % 2 == 0 else pair[::-1]:
                measured[name] = measurements[name]()
                runs[name].append(measured[name])
            pair_walls[pair].append((measured[pair[0]][0], measured[pair[1]][0]))

    def wall(name: str) -> float:
        return statistics.median(w for w, _ in runs[name])

    def ratio(name: str, reference: str) -> float:
        return statistics.median(a / b for a, b in pair_walls[name, reference])

    def added(name: str, reference: str) -> float:
        return statistics.median(a - b for a, b in pair_walls[name, reference])

    cold_cpu = statistics.median(c for _, c in runs["cold"])
    rows = [
        ("python, nothing imported", wall("python"), ""),
        ("import frog_env", wall("import"), ""),
        ("import numba", wall("numba"), ""),
        ("FrogSwim-v0, make + reset, no step", wall("make"), ""),
        ("Swimmer-v5, first step", wall("swimmer"), ""),
        (
            "FrogSwim-v0, first step, warm",
            wall("warm"),
            f"{ratio('warm', 'swimmer'):.2f}x Swimmer-v5 (goal <= 1.5x)",
        ),
        ("FrogSwim-v0, first step, cold", wall("cold"), f"goal <= 5 s (CPU time {cold_cpu:.1f} s)"),
        (
            f"{args.workers} async workers, first step, cold",
            wall("cold_async"),
            f"{ratio('cold_async', 'cold'):.2f}x one cold process (goal <= 1.2x)",
        ),
        (
            f"{args.workers} async workers, first step, warm",
            wall("warm_async"),
            f"cold ones take {ratio('cold_async', 'warm_async'):.2f}x",
        ),
        (
            f"{args.workers} async Swimmer-v5 workers, first step",
            wall("swimmer_async"),
            f"{ratio('swimmer_async', 'swimmer'):.2f}x one Swimmer-v5 process; "
            f"FrogSwim's cold ones take {ratio('cold_async', 'swimmer_async'):.2f}x",
        ),
        ("no-op env, first step", wall("no_op"), "Gymnasium's floor"),
        (
            f"{args.workers} async no-op workers, first step",
            wall("no_op_async"),
            f"{ratio('no_op_async', 'no_op'):.2f}x one no-op process: "
            f"{args.workers} workers add {added('no_op_async', 'no_op'):.3f} s to it, "
            f"and {added('cold_async', 'cold'):.3f} s to FrogSwim's",
        ),
    ]
    print(
        f"Time to the first step, fresh process (medians of all runs, {args.repeats} rounds), "
        f"{os.cpu_count()} CPUs; ahead-of-time kernels "
        f"{'in use' if precompiled.in_use() else 'not in use: numba compiles when cold'}"
    )
    for name, value, note in rows:
        print(f"  {name:<42} {value:7.2f} s  {note}")


if __name__ == "__main__":
    main()
