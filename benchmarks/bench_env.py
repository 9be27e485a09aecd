"""Speed of FrogSwim-v0 steps, as ratios measured in one process.

1. Single env: `env.step` (one whole power stroke, plus the reset that ends each one-stroke
   episode) against Gymnasium's MuJoCo `Swimmer-v5`, both made by `gym.make`, both fed the
   same pre-drawn random actions (drawing them is not timed). Target: FrogSwim >= 1.5x the
   steps/s of Swimmer. Skipped, with a message, when MuJoCo is not installed
   (`pip install -e ".[bench]"`).
2. Vector env: `gym.make_vec(..., num_envs=1024, vectorization_mode="vector_entry_point")`;
   its cost per env-step against the single env's. Target: at most 1/25 (1/15 with --busy).

With `--busy N`, N single-threaded processes keep N cores busy for the whole run (an RL
learner, a test run or a second experiment on the same machine). Target with one core busy
on two: the vector env-step at most 1/15 of a single step; quiet, at most 1/25.

    python benchmarks/bench_env.py [--steps 20000] [--num-envs 1024] [--busy N]
"""

import argparse
import contextlib
import statistics
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

import frog_env  # noqa: F401  (registers FrogSwim-v0)


def seconds_per_step(env, actions, rounds=5):
    """Median over `rounds` of the time per step over all `actions`: a single env is reset
    when its episode ends (the reset is timed with the step), a vector env resets itself."""
    env.reset(seed=0)
    vector = hasattr(env, "num_envs")
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        if vector:
            for action in actions:
                env.step(action)
        else:
            for action in actions:
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
        times.append((time.perf_counter() - start) / len(actions))
    return statistics.median(times)


@contextlib.contextmanager
def busy_cores(count: int):
    """`count` processes spinning on a core each while the block runs."""
    spin = [sys.executable, "-c", "while True: pass"]
    processes = [subprocess.Popen(spin) for _ in range(count)]
    try:
        time.sleep(0.5 if count else 0.0)  # let them take their cores
        yield
    finally:
        for process in processes:
            process.kill()
            process.wait()


def run_with_busy_cores(parser: argparse.ArgumentParser, measure) -> None:
    """Adds `--busy N` to `parser`, then runs `measure(args)` with N other cores kept busy."""
    parser.add_argument("--busy", type=int, default=0, help="cores kept busy meanwhile")
    args = parser.parse_args()
    if args.busy < 0:
        parser.error(f"--busy must be >= 0 (got {args.busy})")
    with busy_cores(args.busy):
        measure(args)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--num-envs", type=int, default=1024)
    run_with_busy_cores(parser, measure)


def measure(args):
    print(f"{args.busy} other core(s) busy")
    rng = np.random.default_rng(0)

    frog = gym.make("FrogSwim-v0")
    frog_actions = list(rng.uniform(-1, 1, (args.steps, 3)).astype(np.float32))
    seconds_per_step(frog, frog_actions[:200], rounds=1)  # compile / load numba's cache
    try:
        swimmer = gym.make("Swimmer-v5")
    except (ImportError, gym.error.DependencyNotInstalled) as exc:
        swimmer = None
        print(f"Swimmer-v5 comparison skipped: MuJoCo is not available ({exc}).")
    if swimmer is not None:
        swim_actions = list(rng.uniform(-1, 1, (args.steps, 2)).astype(np.float32))
        seconds_per_step(swimmer, swim_actions[:200], rounds=1)
        # Interleave the two so that machine noise hits both alike.
        frog_t, swim_t = [], []
        for _ in range(3):
            frog_t.append(seconds_per_step(frog, frog_actions, rounds=1))
            swim_t.append(seconds_per_step(swimmer, swim_actions, rounds=1))
        frog_s, swim_s = statistics.median(frog_t), statistics.median(swim_t)
        print(
            f"single env step: FrogSwim-v0 {frog_s * 1e6:7.1f} us, "
            f"Swimmer-v5 {swim_s * 1e6:7.1f} us"
        )
        print(f"  FrogSwim steps/s = {swim_s / frog_s:.2f} x Swimmer's  (target >= 1.5)")
    else:
        frog_s = seconds_per_step(frog, frog_actions, rounds=3)
        print(f"single env step: FrogSwim-v0 {frog_s * 1e6:7.1f} us")

    n = args.num_envs
    vec = gym.make_vec(
        "FrogSwim-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        autoreset_mode="SameStep",
    )  # every step a stroke (NEXT_STEP would spend half of them on resets)
    vec_actions = list(rng.uniform(-1, 1, (max(40, args.steps // n), n, 3)).astype(np.float32))
    seconds_per_step(vec, vec_actions[:2], rounds=1)
    # Interleaved rounds, medians: the vector env uses both cores, so noise hits it hardest.
    singles, vectors = [], []
    for _ in range(7):
        singles.append(seconds_per_step(frog, frog_actions[: args.steps // 2], rounds=1))
        vectors.append(seconds_per_step(vec, vec_actions, rounds=1) / n)
    frog_single, vec_s = statistics.median(singles), statistics.median(vectors)
    ratios = sorted(s / v for s, v in zip(singles, vectors, strict=True))
    print(
        f"vector env ({n} envs): {vec_s * 1e6:.2f} us per env-step = 1/{frog_single / vec_s:.1f} "
        f"of the single env's {frog_single * 1e6:.1f} us (medians of 7 interleaved rounds; "
        f"per-round 1/{ratios[0]:.1f} to 1/{ratios[-1]:.1f})  "
        f"(target <= 1/{15 if args.busy else 25})"
    )


if __name__ == "__main__":
    main()
