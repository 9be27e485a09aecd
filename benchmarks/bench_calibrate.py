"""Speed of `frogswim calibrate`'s fits: the batched evaluation (frog_env.research.batch,
many parameter vectors a call, Jacobians and the Sobol stage as batches) against the
evaluation it replaces, one model built by `with_overrides` and simulated per parameter
vector, in one process, on the same minimax fits to the seven targets of docs/model.md §7
under the four readings of docs/model.md §7's study. Both fits are checked equal.

    python benchmarks/bench_calibrate.py [--samples 4096] [--starts 4]
"""

import argparse
import time

import numpy as np

import frog_env
from frog_env.research import calibration, solvers, sweeps
from frog_env.research.calibration_spec import read_spec

READINGS = ("decisions", "body_velocity", "lateral", "both_feet_full_widths")


def one_at_a_time(model, overrides, bounds, targets):
    """The residuals as the calibration evaluated them before batching: a model by
    `with_overrides` per parameter vector, the four named strokes simulated by it."""
    keys = list(bounds)
    low = np.array([bounds[k][0] for k in keys])
    high = np.array([bounds[k][1] for k in keys])
    names, goal = list(targets), np.array(list(targets.values()))
    strokes = list(sweeps.PAPER_STROKES)
    both, half = strokes.index("both_maximal"), strokes.index("half_both")

    def residual(u):
        merged = {k: dict(v) for k, v in overrides.items()}
        for key, value in zip(keys, low + u * (high - low), strict=True):
            section, name = key.split(".")
            merged.setdefault(section, {})[name] = float(value)
        _, res = sweeps.paper_strokes(model.with_overrides(merged), work=False)
        peak, decel = res.peak_velocity, res.deceleration_pct
        values = {
            "peak_velocity.both_maximal": peak[both],
            "peak_velocity.pure_rotation": peak[strokes.index("pure_rotation")],
            "peak_velocity.pure_translation": peak[strokes.index("pure_translation")],
            "peak_velocity_pct_of_max.half_both": 100 * peak[half] / peak[both],
            "deceleration_pct.pure_rotation": decel[strokes.index("pure_rotation")],
            "deceleration_pct.half_both": decel[half],
            "deceleration_pct.pure_translation": decel[strokes.index("pure_translation")],
        }
        return np.array([values[n] for n in names]) / goal - 1.0

    return lambda U: np.array([residual(u) for u in U])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=4096)
    parser.add_argument("--starts", type=int, default=4)
    args = parser.parse_args()
    model, spec = frog_env.load_model(), read_spec()
    targets = calibration.paper_targets()
    calibration.target_values(model)  # compile (or load the cache) outside the timing
    times = {"one model a vector": 0.0, "batched": 0.0}
    worst = 0.0
    for reading in READINGS:
        entry, box = spec.readings[reading], spec.bounds(reading)
        results = {}
        for label, fn in (
            ("one model a vector", one_at_a_time(model, entry.overrides, box, targets)),
            ("batched", calibration.residual_function(model, box, targets, None, entry.overrides)),
        ):
            start = time.perf_counter()
            x, _, _ = solvers.minimax_unit_box(
                solvers.Residuals(fn), len(box), samples=args.samples, starts=args.starts
            )
            times[label] += time.perf_counter() - start
            results[label] = x
        a, b = results.values()
        worst = max(worst, float(np.max(np.abs(a - b))))
        print(f"{reading}: fits differ by {np.max(np.abs(a - b)):.2e} of the box")
    baseline, batched = times.values()
    print(
        f"minimax fits of {len(READINGS)} readings, {args.samples} Sobol points and "
        f"{args.starts} starts each: one model a vector {baseline:.1f} s, batched "
        f"{batched:.1f} s, {baseline / batched:.2f} x; largest difference {worst:.1e}"
    )


if __name__ == "__main__":
    main()
