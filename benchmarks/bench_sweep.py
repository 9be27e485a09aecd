"""Speed of the paper's 33 x 33 performance space: one batched `simulate` against a loop of
per-stroke `solve_ivp(DOP853, rtol=1e-10)` calls over the same strokes, in one process.

The baseline integrates the same compiled right-hand side (`frog_env.kernel.dynamics.forces`) and
locates the peak with an event on dv/dt = 0, so the ratio measures the batched fixed-step
integrator, not numpy against numba. Both are checked to agree to 1e-5.

Then a population: `--population` random strokes (10^5) whose foot length, foot drag
coefficient and body mass are each stroke's own (`simulate(..., params=...)`), against the
same strokes with the model's shared parameters, in interleaved rounds (medians). Target:
<= 1.5x.

    python benchmarks/bench_sweep.py [--n 33] [--repeats 15] [--population 100000]
"""

import argparse
import statistics
import time

import numpy as np

import frog_env


def sweep_grid(model, n):
    s = model.config.stroke
    trans, rot = np.meshgrid(
        np.linspace(0.0, s.max_translational_velocity, n),
        np.linspace(0.0, s.max_rotational_velocity, n),
        indexing="ij",
    )
    return trans.ravel(), rot.ravel()


def time_batched(model, trans, rot, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        res = model.simulate(trans, rot, series=False, work=False)
        times.append(time.perf_counter() - start)
    return statistics.median(times), res


def time_population(model, n, rounds=7):
    """Median seconds of one batched call over n random strokes with shared parameters and
    with three of each stroke's own, in interleaved rounds; and every round's ratio."""
    rng = np.random.default_rng(0)
    s = model.config.stroke
    strokes = (
        rng.uniform(0.0, s.max_translational_velocity, n),
        rng.uniform(0.0, s.max_rotational_velocity, n),
    )
    params = {
        "foot.length": model.config.foot.length * rng.uniform(0.8, 1.25, n),
        "foot.drag_coefficient": rng.uniform(1.1, 2.0, n),
        "body.mass": model.config.body.mass * rng.uniform(0.8, 1.25, n),
    }
    runs = {
        "shared": lambda: model.simulate(*strokes, series=False, work=False),
        "own": lambda: model.simulate(*strokes, series=False, work=False, params=params),
    }
    for run in runs.values():  # compile (or load numba's cache) outside the timing
        run()
    times = {name: [] for name in runs}
    for _ in range(rounds):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    ratios = sorted(o / sh for o, sh in zip(times["own"], times["shared"], strict=True))
    return statistics.median(times["shared"]), statistics.median(times["own"]), ratios


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=33)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--population", type=int, default=100_000)
    args = parser.parse_args()
    model = frog_env.load_model()
    trans, rot = sweep_grid(model, args.n)
    # Compile (or load numba's cache) outside the timing.
    model.simulate(trans, rot, series=False, work=False)

    batched_before, res = time_batched(model, trans, rot, args.repeats)
    start = time.perf_counter()
    refs = [model.simulate_reference(v, w) for v, w in zip(trans, rot, strict=True)]
    baseline = time.perf_counter() - start
    batched_after, _ = time_batched(model, trans, rot, args.repeats)
    batched = max(batched_before, batched_after)  # the slower of the two, to be conservative

    def worst(key):
        ref = np.array([r[key] for r in refs])
        return np.max(np.abs(res[key] - ref) / np.where(ref == 0.0, 1.0, np.abs(ref)))

    print(f"{trans.size} strokes, {model.steps} RK4 steps each")
    print(f"batched simulate      : {batched * 1e3:9.2f} ms  (median of {args.repeats})")
    print(f"solve_ivp loop        : {baseline * 1e3:9.2f} ms")
    print(f"speed-up              : {baseline / batched:9.0f}x  (target >= 300x)")
    print(
        f"worst relative error  : peak {worst('peak_velocity'):.1e}, "
        f"glide {worst('glide_velocity'):.1e}  (target <= 1e-5)"
    )
    if args.population:
        shared, own, ratios = time_population(model, args.population)
        print(
            f"{args.population} strokes, own foot length, foot C_D and body mass: "
            f"{own * 1e3:.1f} ms against {shared * 1e3:.1f} ms shared = {own / shared:.2f}x "
            f"(medians of 7 interleaved rounds; per-round {ratios[0]:.2f}x to {ratios[-1]:.2f}x)"
            f"  (target <= 1.5x)"
        )


if __name__ == "__main__":
    main()
