"""Other ways to fit the shipped candidate, judged as the shipped fit was chosen: by
leave-one-row-out cross-validation (frog_env.research.crossval, docs/calibration.md).

The shipped candidate (configs/calibration.yaml: its target set, least squares, its reading)
is cross-validated as it ships and with one thing changed:
- scipy's robust losses `soft_l1` and `cauchy` in place of r^2, at a scale of one tolerance
  unit: they weigh the rows that no setting reaches with the rest (V4 and V12,
  docs/calibration.md) less than their squares, so those rows pull the others less;
- the bound's wider box: body mass, the foot's and the body's drag coefficients and the
  body's added-mass coefficient free as well as the five morphological values;
- the numbers that repeat others fitted too (T2 and T3's shares of the map's maximum,
  frog_env/data/published.yaml's `repeats`), which the shipped fit only judges.

The run as shipped must give the shipped record's score (frog_env/data/calibration_fits.json):
it is the check that the variants are measured alike. Each variant's change against it is
paired over the rows: the mean change of a row's out-of-sample error, with its standard
error over the rows.

    python benchmarks/calibration_alternatives.py [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from frog_env.model import load_model
from frog_env.research import crossval, validation
from frog_env.research.calibration_spec import read_spec

VARIANTS = {
    "as shipped": {"loss": "linear", "bound": False},
    "robust loss soft_l1": {"loss": "soft_l1", "bound": False},
    "robust loss cauchy": {"loss": "cauchy", "bound": False},
    "the bound's wider box": {"loss": "linear", "bound": True},
    "the repeated shares fitted": {"loss": "linear", "bound": False, "fit_repeats": True},
}


def candidate(variant: str) -> dict:
    spec = read_spec()
    shipped = spec.shipped
    record = crossval.cross_validate(
        load_model(),
        spec,
        readings=[shipped.reading],
        target_sets=[shipped.targets],
        objectives=[shipped.objective],
        **VARIANTS[variant],
    )
    (result,) = record["candidates"]
    return result | {"seconds": record["seconds"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--workers", type=int, default=2, help="variants cross-validated at once")
    args = parser.parse_args()
    if args.workers < 1:
        parser.error(f"--workers must be at least 1 (got {args.workers})")
    shipped = read_spec().shipped
    name = f"{shipped.targets} / {shipped.objective} / {shipped.reading}"
    if shipped.objective != "least_squares":
        raise SystemExit(f"the shipped objective is {shipped.objective}: no loss to vary")
    record = validation.fits_record()
    recorded = next(
        (
            c["score"]
            for c in (record or {}).get("candidates", [])
            if (c["targets"], c["objective"], c["reading"])
            == (shipped.targets, shipped.objective, shipped.reading)
        ),
        None,
    )
    if recorded is None:
        raise SystemExit(f"the shipped cross-validation record holds no candidate {name}")
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = dict(zip(VARIANTS, pool.map(candidate, VARIANTS), strict=True))
    print(f"{name}, leave-one-row-out (errors in tolerance units; 1 = the edge of agreement)")
    print(
        f"{'variant':27s} {'mean error':>10s} {'RMS':>6s} {'out of sample':>13s} "
        f"{'in sample':>9s} {'vs shipped':>15s} {'s':>5s}  off out of sample"
    )
    base = results["as shipped"]["out_of_sample"]
    for variant, c in results.items():
        score = c["score"]
        off = [f"{g} {e['error']:.2f}" for g, e in c["out_of_sample"].items() if e["error"] > 1]
        # Paired over the rows: the mean change of a row's error, +- its standard error.
        change = np.array([e["error"] - base[g]["error"] for g, e in c["out_of_sample"].items()])
        spread = change.std(ddof=1) / np.sqrt(len(change))
        print(
            f"{variant:27s} {score['mean_error']:10.3f} {score['rms_error']:6.3f} "
            f"{score['reproduced']:>7d} / {score['groups']:<3d} {c['fit']['reproduced']:9d} "
            f"{change.mean():+7.3f} +- {spread:.3f} {c['seconds']:5.0f}  {', '.join(off)}"
        )
    wide = results["the bound's wider box"]["fit"]
    print(f"the wider box's full fit: {json.dumps(wide['parameters'])}")
    print(f"  on bounds: {wide['on_bound']}")
    # A refit agrees with the record to about 1e-6 in a fold's error, not to the last bit.
    difference = results["as shipped"]["score"]["mean_error"] - recorded["mean_error"]
    same = abs(difference) < 1e-5
    print(
        f"as shipped against the record: {recorded['mean_error']:.6f} recorded, difference "
        f"{difference:.1e}: {'the same' if same else 'DIFFERENT, the record is stale'}"
    )
    print(f"{time.perf_counter() - start:.0f} s in all, {args.workers} worker(s)")
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
