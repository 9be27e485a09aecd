"""The efficiency of both work readings (docs/model.md §5.5) on the paper's map and over the
whole stroke box.

For `readings.work: absolute` and `net`: the PLS shares of efficiency on the 33 x 33 map at
phase 0 from rest, where the map's maximum lies, the efficiency at (0.4 m/s, 60 rad/s) as a
fraction of it, and the best stroke along W_r = 60 rad/s. Then, for the default reading,
the range of efficiency over `--strokes` random strokes of the whole trans x rot x phase box
(phase in [-1, 1]) from rest.

    python benchmarks/work_readings.py [--strokes 100000]
"""

import argparse

import numpy as np

import frog_env
from frog_env.research import reproduce, sweeps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strokes", type=int, default=100_000)
    args = parser.parse_args()
    for reading in ("absolute", "net"):
        model = frog_env.load_model({"readings": {"work": reading}})
        s = model.config.stroke
        table = sweeps.sweep(model, 33)
        shares = sweeps.pls_shares(table, "efficiency")
        profile = reproduce.efficiency_profile(model, table)
        best, full = profile["map_max"], profile["full_rotation"]
        named = profile["half_translation_full_rotation"]
        print(f"readings.work: {reading}")
        print(
            f"  PLS shares of efficiency: translational {shares['translational']:.4f}, "
            f"rotational {shares['rotational']:.4f}"
        )
        print(
            f"  map maximum {best['value']:.4f} at V_t = "
            f"{best['peak_translational_velocity']:.3f} m/s, "
            f"W_r = {best['peak_rotational_velocity']:.2f} rad/s; "
            f"at ({0.5 * s.max_translational_velocity:g}, {s.max_rotational_velocity:g}): "
            f"{named:.4f} = {profile['half_translation_full_rotation_to_map_max']:.3f} of it"
        )
        print(
            f"  along W_r = {full['peak_rotational_velocity']:g} rad/s: maximum "
            f"{full['max']:.4f} at V_t = {full['max_at_peak_translational_velocity']:.3f} m/s"
        )
    model = frog_env.load_model()
    s = model.config.stroke
    rng = np.random.default_rng(0)
    n = args.strokes
    res = model.simulate(
        rng.uniform(0, s.max_translational_velocity, n),
        rng.uniform(0, s.max_rotational_velocity, n),
        rng.uniform(-1, 1, n),
        series=False,
    )
    e = res.efficiency
    print(
        f"{n} random strokes (phase in [-1, 1], from rest), readings.work: "
        f"{model.config.readings.work}: all finite {bool(np.isfinite(e).all())}, "
        f"efficiency from {e.min():.4f} to {e.max():.4f}"
    )


if __name__ == "__main__":
    main()
