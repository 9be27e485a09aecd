"""Convergence of the fixed-step RK4 integrator against solve_ivp (DOP853, rtol 1e-10).

For strokes at every corner and the middle of the trans x rot x phase box, from rest and
from 0.5 m/s, prints the largest relative error of peak velocity, glide velocity and
distance for each step count (a distance near zero, where forward and backward motion
cancel, has the largest relative error). The default `numerics.steps` of
configs/xenopus.yaml is chosen from this table. A second table gives, for every other
summary (work included, over the strokes within the leg's reach), the worst error against
800 steps as a fraction of that summary's range over the strokes.

`--edges` checks instead the validated operating range (`FrogModel.operating_range`: foot
rotation, foot travel and start speed per RK4 step) at its edges: the worst relative error
of peak, glide and distance over the corners of the range, at the configured step count and
at twice as many steps (where the range doubles). The range is the integrator's, whose
state is the COM's velocity, so the corners are read at the COM (as tests/test_range.py
does): under `readings.velocity_reference: body` the leg's reach refuses the fastest
translations first (the limit is printed).

    python benchmarks/convergence.py [--config FILE] [--edges]
"""

import argparse
import itertools

import numpy as np
from scipy.optimize import brentq

import frog_env

STEP_COUNTS = (16, 24, 32, 40, 48, 64, 100, 200, 400)


def accuracy_strokes(model):
    """Corners and middle of the trans x rot x phase box, v0 in {0, 0.5}."""
    s = model.config.stroke
    box = itertools.product((0.0, 0.5, 1.0), repeat=3)
    strokes = [
        (ft * s.max_translational_velocity, fr * s.max_rotational_velocity, fp - 0.5, v0)
        for ft, fr, fp in box
        for v0 in (0.0, 0.5)
    ]
    return np.array(strokes).T


def relative_error(value, reference):
    """|value - reference| / |reference|, or the absolute error where reference is 0."""
    value, reference = np.asarray(value), np.asarray(reference)
    scale = np.where(reference == 0.0, 1.0, np.abs(reference))
    return np.abs(value - reference) / scale


def reference_results(model, strokes):
    refs = [model.simulate_reference(*stroke) for stroke in strokes.T]
    return tuple(
        np.array([r[key] for r in refs]) for key in ("peak_velocity", "glide_velocity", "distance")
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None)
    parser.add_argument("--edges", action="store_true", help="only the operating range's edges")
    args = parser.parse_args()
    model = frog_env.load_model(args.config)
    if args.edges:
        edge_errors(model)
        return
    strokes = accuracy_strokes(model)
    peak_ref, glide_ref, distance_ref = reference_results(model, strokes)
    print(f"{strokes.shape[1]} strokes; relative error against DOP853 rtol=1e-10")
    print(f"{'steps':>6} {'peak':>10} {'glide':>10} {'distance':>10}")
    for steps in STEP_COUNTS:
        res = model.with_overrides({"numerics": {"steps": steps}}).simulate(
            *strokes, series=False, work=False
        )
        print(
            f"{steps:>6} {relative_error(res.peak_velocity, peak_ref).max():10.2e} "
            f"{relative_error(res.glide_velocity, glide_ref).max():10.2e} "
            f"{relative_error(res.distance, distance_ref).max():10.2e}"
        )
    summary_errors(model, strokes)


def summary_errors(model, strokes, step_counts=(32, 40, 48, 64), shown=4):
    """Worst |error| / range of each summary against 800 steps; the `shown` largest (the
    `_time_frac` twins of `_time` summaries left out)."""
    strokes = strokes[:, model.leg_extension(strokes[0]) < 1.0]
    fine = model.with_overrides({"numerics": {"steps": 800}}).simulate(*strokes).columns()
    print(
        "\nworst error / range of the other summaries against 800 steps "
        f"({strokes.shape[1]} strokes)"
    )
    for steps in step_counts:
        res = model.with_overrides({"numerics": {"steps": steps}}).simulate(*strokes).columns()
        errors = {
            name: np.max(np.abs(res[name] - ref)) / (np.ptp(ref) or 1.0)
            for name, ref in fine.items()
            if name not in ("trans", "rot", "phase", "v0") and not name.endswith("_frac")
        }
        worst = sorted(errors, key=errors.get, reverse=True)[:shown]
        print(f"{steps:>6} " + ", ".join(f"{name} {errors[name]:.1e}" for name in worst))


def reach_limit(model):
    """The fastest translation whose ankle path stays within the leg's reach, m/s."""
    high = model.operating_range()["trans"][1]
    if model.leg_extension(high) < 1.0:
        return high
    return brentq(lambda trans: model.leg_extension(trans) - 1.0, 0.0, high)


def edge_errors(model, phases=(-1.0, -0.5, 0.0, 0.5, 1.0)):
    """Worst relative error of peak, glide and distance over the corners of the operating
    range (and its middle), at the configured steps and at twice as many."""
    if model.params.body_reference:
        limit = reach_limit(model)
        print(f"under the body reading the leg's reach bounds trans at {limit:.4g} m/s")
        model = model.with_overrides({"readings": {"velocity_reference": "com"}})
    print("worst relative error against DOP853 rtol=1e-10 over the operating range's corners")
    print(
        f"{'steps':>6} {'trans':>14} {'rot':>14} {'v0':>16} "
        f"{'peak':>10} {'glide':>10} {'distance':>10}"
    )
    for steps in (model.steps, 2 * model.steps):
        m = model.with_overrides({"numerics": {"steps": steps}})
        limits = m.operating_range()
        trans = (0.0, 0.5 * limits["trans"][1], limits["trans"][1])
        rot = (0.0, 0.5 * limits["rot"][1], limits["rot"][1])
        v0 = (limits["v0"][0], 0.0, 0.5 * limits["v0"][1], limits["v0"][1])
        strokes = np.array(list(itertools.product(trans, rot, phases, v0))).T
        res = m.simulate(*strokes, series=False, work=False)
        refs = reference_results(m, strokes)
        errors = [
            relative_error(res[key], ref).max()
            for key, ref in zip(("peak_velocity", "glide_velocity", "distance"), refs, strict=True)
        ]
        print(
            f"{steps:>6} {f'0-{trans[-1]:.3g} m/s':>14} {f'0-{rot[-1]:.4g} rad/s':>14} "
            f"{f'{v0[0]:.3g}-{v0[-1]:.3g} m/s':>16} " + " ".join(f"{e:10.2e}" for e in errors)
        )


if __name__ == "__main__":
    main()
