"""`frogswim biology --ioc` (docs/biology.md, part 1): inverse optimal control of the live
frogs' strokes. The fit on all four frogs; leave one frog out, beside the best single
objective chosen the same way; each frog's ceiling; a bootstrap of the weights; the start
speed; and a prediction for a frog with added drag or added mass. Returns a JSON-able
record; `biology_report` and `biology_figures` render it."""

from __future__ import annotations

import numpy as np

from ..model import FrogModel
from . import ioc
from .biology_grid import GRID
from .frogs import STROKE_AXES, bootstrap_draws, live_frogs
from .ioc_verdict import verdict

V0_POINTS = 5  # start speeds from rest to the frogs' cyclic start
NEAR_FIT = 0.05  # s.d.: training fits within this of the best count as indistinguishable
REPLICATES = 2000
BAND = (2.5, 97.5)
# A perturbed body, as config overrides of the model's: a drag harness and a weighted one.
# The weight adds inertia, not volume, so the body's added mass (C_amass * m) is kept.
PERTURBATIONS = {
    "drag": ("body drag x 2", "body drag coefficient doubled (a drag harness)"),
    "mass": (
        "body mass +20 %",
        "body mass +20 % (a weighted harness), the body's added mass unchanged",
    ),
}


def perturbed(model: FrogModel, name: str) -> FrogModel:
    body = model.config.body
    if name == "drag":
        return model.with_overrides({"body": {"drag_coefficient": 2.0 * body.drag_coefficient}})
    mass = 1.2 * body.mass
    return model.with_overrides(
        {
            "body": {
                "mass": mass,
                "added_mass_coefficient": body.added_mass_coefficient * body.mass / mass,
            }
        }
    )


def frog_loss(means: np.ndarray, sd: np.ndarray):
    """strokes (B, 3) -> the mean over frogs (means, sd: (n, 3)) of the Mahalanobis distance."""

    def loss(strokes):
        z = (np.asarray(strokes)[:, None, :] - means[None]) / sd[None]
        return np.sqrt((z**2).sum(axis=-1)).mean(axis=1)

    return loss


def _stroke(x) -> dict:
    return dict(zip(STROKE_AXES, (float(v) for v in x), strict=True))


def _weights(w) -> dict:
    return dict(zip(ioc.NAMES, (float(v) for v in w), strict=True))


def agreement(predicted: np.ndarray, frogs) -> dict:
    """Veerkamp et al. (2021)-style agreement of predicted strokes (n, 3) with the frogs'
    means, every value in the frog's own s.d.: RMSE over the n x 3 values, and R^2 = 1 -
    sum z^2 / sum of the squared deviations of the frogs' means from their mean (per axis),
    i.e. the share of the differences between frogs that the predictions explain."""
    mean = np.array([f.mean for f in frogs])
    sd = np.array([f.sd for f in frogs])
    z = (predicted - mean) / sd
    spread = ((mean - mean.mean(axis=0)) / sd) ** 2
    return {
        "rmse_sd": float(np.sqrt(np.mean(z**2))),
        "r2": float(1.0 - np.sum(z**2) / np.sum(spread)),
        "rmse_sd_per_axis": _stroke(np.sqrt(np.mean(z**2, axis=0))),
    }


def _fit_row(fit: ioc.Fit, frogs) -> dict:
    return {
        "weights": _weights(fit.weights),
        "optimum": _stroke(fit.stroke),
        "grid_optimum_loss": fit.grid_loss,
        "grid_best_loss": fit.grid_best,
        "loss": fit.loss,
        "distances": [float(f.distances(fit.stroke)) for f in frogs],
        "z": [_stroke(f.z_scores(fit.stroke)) for f in frogs],
        "de_evaluations": fit.evaluations,
        "de_rounds": fit.rounds,
    }


def fit_set(grid: ioc.FeatureGrid, seeds: dict, frogs, seed: int) -> dict:
    """The fit on all frogs, on each three (leave one out) and on each frog alone (its
    ceiling: the least distance any weights reach)."""
    mean = np.array([f.mean for f in frogs])
    sd = np.array([f.sd for f in frogs])
    n = len(frogs)
    groups = [list(range(n))] + [[j for j in range(n) if j != k] for k in range(n)]
    groups += [[k] for k in range(n)]
    fits = ioc.fit_many(grid, [frog_loss(mean[g], sd[g]) for g in groups], seeds, seed)
    return {"all": fits[0], "lofo": fits[1 : n + 1], "ceiling": fits[n + 1 :]}


def _vertex_optima(grid: ioc.FeatureGrid) -> np.ndarray:
    """The optimal stroke of each feature alone (a vertex of the simplex), polished."""
    return grid.polish(np.eye(len(ioc.NAMES)))[0]


def lofo_table(grid: ioc.FeatureGrid, fits: dict, frogs, singles) -> dict:
    """Leave one frog out: the held-out frog's distance from the optimum fitted on the other
    three, beside the single objective (label, optimum) the three would choose; and the
    range of that distance over the candidate grid strokes whose training loss is within
    `NEAR_FIT` of the best (fits the three frogs cannot tell apart)."""
    rows, predicted, single_predicted = [], [], []
    strokes = grid.strokes[sorted(grid.candidates)]
    mean = np.array([f.mean for f in frogs])
    sd = np.array([f.sd for f in frogs])
    for k, (frog, fit) in enumerate(zip(frogs, fits["lofo"], strict=True)):
        train = [f for j, f in enumerate(frogs) if j != k]
        idx = [j for j in range(len(frogs)) if j != k]
        near = frog_loss(mean[idx], sd[idx])(strokes) <= fit.grid_best + NEAR_FIT
        scores = [np.mean([f.distances(x) for f in train]) for _, x in singles]
        label, optimum = singles[int(np.argmin(scores))]
        predicted.append(fit.stroke)
        single_predicted.append(optimum)
        rows.append(
            {
                "frog": frog.frog,
                **_fit_row(fit, frogs),
                "held_out_distance": float(frog.distances(fit.stroke)),
                "held_out_range_near_fit": [
                    float(frog.distances(strokes[near]).min()),
                    float(frog.distances(strokes[near]).max()),
                ],
                "training_mean_distance": fit.loss,
                "single": {
                    "label": label,
                    "optimum": _stroke(optimum),
                    "training_mean_distance": float(min(scores)),
                    "held_out_distance": float(frog.distances(optimum)),
                },
            }
        )
    return {
        "rows": rows,
        "within_1sd": int(sum(r["held_out_distance"] <= 1.0 for r in rows)),
        "single_within_1sd": int(sum(r["single"]["held_out_distance"] <= 1.0 for r in rows)),
        "agreement": agreement(np.array(predicted), frogs),
        "single_agreement": agreement(np.array(single_predicted), frogs),
    }


def _region_row(region: ioc.Region) -> dict:
    return {
        "centre": _weights(region.centre),
        "radius": region.radius,
        "ranges": {
            n: [float(lo), float(hi)] for n, (lo, hi) in zip(ioc.NAMES, region.ranges, strict=True)
        },
    }


def weight_bootstrap(grid: ioc.FeatureGrid, frogs, replicates: int, seed: int, regions: dict):
    """Refit in each bootstrap replicate of the frogs (`frogs.bootstrap_draws`): the grid
    stroke among the candidates (every stroke that some weights make optimal) with the least
    mean distance from the replicate's frogs, the exact outer optimum over them on the grid;
    its weights are the region that makes it optimal (`ioc.weight_region`, cached in
    `regions`). Returns (record, rows chosen per replicate)."""
    s = grid.model.config.stroke
    draws = bootstrap_draws(
        frogs, replicates, seed, s.max_translational_velocity, s.max_rotational_velocity
    )
    rows = np.array(sorted(grid.candidates))
    chosen = rows[np.argmin(draws.mean_distances(grid.strokes[rows]), axis=1)]
    for r in np.unique(chosen):
        if int(r) not in regions:
            regions[int(r)] = ioc.weight_region(grid, int(r))
    centres = np.array([regions[int(r)].centre for r in chosen])
    low = np.array([regions[int(r)].ranges[:, 0] for r in chosen])
    high = np.array([regions[int(r)].ranges[:, 1] for r in chosen])
    corr = np.corrcoef(centres.T) if np.all(centres.std(axis=0) > 0) else None
    unique, counts = np.unique(chosen, return_counts=True)
    record = {
        "replicates": replicates,
        "seed": seed,
        "distinct_optima": len(unique),
        "largest_share": float(counts.max() / replicates),
        "weights": {
            n: {
                "centre_median": float(np.median(centres[:, k])),
                "centre_band": np.percentile(centres[:, k], BAND).tolist(),
                "band": [
                    float(np.percentile(low[:, k], BAND[0])),
                    float(np.percentile(high[:, k], BAND[1])),
                ],
            }
            for k, n in enumerate(ioc.NAMES)
        },
        "correlation": None if corr is None else np.nan_to_num(corr).tolist(),
    }
    return record, chosen


def identifiability(boot: dict) -> dict:
    """Which weights the data pin down (narrowest bands) and which trade off (the most
    negative correlations of the replicates' weights)."""
    widths = {n: w["band"][1] - w["band"][0] for n, w in boot["weights"].items()}
    pairs = []
    if boot["correlation"] is not None:
        c = np.array(boot["correlation"])
        for i in range(len(ioc.NAMES)):
            for j in range(i + 1, len(ioc.NAMES)):
                pairs.append({"pair": [ioc.NAMES[i], ioc.NAMES[j]], "correlation": float(c[i, j])})
    pairs.sort(key=lambda p: p["correlation"])
    return {
        "band_widths": widths,
        "narrowest": sorted(widths, key=widths.get)[:3],
        "trade_offs": [p for p in pairs if p["correlation"] <= -0.5],
    }


def cyclic_speed(model: FrogModel, frog) -> float:
    """The start speed at which the frog's mean stroke ends at the speed it began with (a
    burst of such strokes without glides): the fastest start of a steady burst."""
    from scipy.optimize import brentq

    def gain(v0):
        return float(model.simulate(*frog.mean, v0, series=False, work=False).glide_velocity) - v0

    return float(brentq(gain, 0.0, model.operating_range()["v0"][1], xtol=1e-6))


def fits_at(model: FrogModel, grid, v0: float, frogs, seed: int):
    """(feature grid, seeds, `fit_set`) at start speed v0, features normalised over its grid."""
    g = ioc.feature_grid(model, grid, v0)
    seeds = ioc.seed_candidates(g, ioc.PROBES, seed)
    return g, seeds, fit_set(g, seeds, frogs, seed)


def speed_row(g: ioc.FeatureGrid, fits: dict, frogs) -> dict:
    """One start speed's fit, leave one frog out (beside the best single feature chosen on
    three frogs: a vertex of the simplex) and ceilings."""
    singles = [(f"{n} alone", x) for n, x in zip(ioc.NAMES, _vertex_optima(g), strict=True)]
    lofo = lofo_table(g, fits, frogs, singles)
    return {
        "v0": g.v0,
        "fit": _fit_row(fits["all"], frogs),
        "held_out_distances": [r["held_out_distance"] for r in lofo["rows"]],
        "held_out_within_1sd": lofo["within_1sd"],
        "single_held_out_distances": [r["single"]["held_out_distance"] for r in lofo["rows"]],
        "single_labels": [r["single"]["label"] for r in lofo["rows"]],
        "ceilings": [
            float(f.distances(c.stroke)) for f, c in zip(frogs, fits["ceiling"], strict=True)
        ],
        "agreement": lofo["agreement"],
        "candidates": len(g.candidates),
    }


def prediction(grid: ioc.FeatureGrid, fit: ioc.Fit, regions: dict, chosen, shape, frogs):
    """How the optimal stroke shifts when the body changes (`PERTURBATIONS`), the objective
    held fixed (the same weights, the features normalised as on the unchanged body): under
    the fitted weights, with the band over the bootstrap replicates' weights; also in units
    of the frogs' mean s.d."""
    out = {}
    sd = np.mean([f.sd for f in frogs], axis=0)
    unique = sorted({int(r) for r in chosen})
    weights = np.vstack([fit.weights, [regions[r].centre for r in unique]])
    base = grid.polish(weights)[0]
    for name, (label, meaning) in PERTURBATIONS.items():
        g = ioc.feature_grid(perturbed(grid.model, name), shape, grid.v0, norm=grid.norm)
        shifts = g.polish(weights)[0] - base
        shift_fit, by_row = shifts[0], dict(zip(unique, shifts[1:], strict=True))
        per_replicate = np.array([by_row[int(r)] for r in chosen])
        out[name] = {
            "label": label,
            "change": meaning,
            "shift": _stroke(shift_fit),
            "shift_sd": _stroke(shift_fit / sd),
            "strokes_per_condition": strokes_to_detect(shift_fit / sd),
            "band": {
                a: np.percentile(per_replicate[:, k], BAND).tolist()
                for k, a in enumerate(STROKE_AXES)
            },
            "optimum": _stroke(fit.stroke + shift_fit),
        }
    return out


def strokes_to_detect(effect) -> dict:
    """Strokes per condition (two groups, two-sided 5 %, 80 % power) that would detect a
    shift of `effect` s.d. per axis: 2 (z_0.975 + z_0.8)^2 / effect^2; None for no shift."""
    from scipy.stats import norm

    need = 2 * (norm.ppf(0.975) + norm.ppf(0.8)) ** 2
    return {
        a: (None if abs(e) < 1e-6 else int(np.ceil(need / e**2)))
        for a, e in zip(STROKE_AXES, effect, strict=True)
    }


def run(
    model: FrogModel,
    scan: dict,
    grid=GRID,
    replicates: int = REPLICATES,
    seed: int = 0,
    progress=lambda stage: None,
    start_speeds: int = V0_POINTS,
) -> dict:
    """The whole inverse optimal control study as a JSON-able record. `scan` is
    `biology.analyse`'s record (the single objectives for leave-one-frog-out);
    `start_speeds` the number of start speeds from rest to the frogs' fastest cyclic start."""
    frogs = live_frogs()
    base, seeds, fits = fits_at(model, grid, 0.0, frogs, seed)
    progress("fits from rest")
    singles = [
        (x["label"], np.array([x["optimum"][a] for a in STROKE_AXES])) for x in scan["instances"]
    ]
    lofo = lofo_table(base, fits, frogs, singles)
    regions: dict = {}
    boot, chosen = weight_bootstrap(base, frogs, replicates, seed, regions)
    fitted_region = ioc.weight_region(base, fits["all"].row)
    progress("weight bootstrap")
    cyclic = [cyclic_speed(model, f) for f in frogs]
    starts = [speed_row(base, fits, frogs)]
    for v0 in np.linspace(0.0, max(cyclic), start_speeds)[1:]:
        starts.append(speed_row(*fits_at(model, grid, v0, frogs, seed)[::2], frogs))
        progress(f"start speed {v0:.2f} m/s")
    predicted = prediction(base, fits["all"], regions, chosen, grid, frogs)
    progress("prediction")
    record = {
        "features": {
            n: {"orientation": s, "unit": u, "meaning": m} for n, (s, u, m) in ioc.FEATURES.items()
        },
        "normalisation": base.norm.record(),
        "start_speed": 0.0,
        "near_fit": NEAR_FIT,
        "grid": list(grid),
        "probes": ioc.PROBES,
        "de": {**ioc.DE_OPTIONS, "finalists": ioc.FINALISTS, "seed": seed},
        "candidates": len(base.candidates),
        "fit": {**_fit_row(fits["all"], frogs), "region": _region_row(fitted_region)},
        "agreement_in_sample": agreement(fits["all"].stroke[None].repeat(len(frogs), 0), frogs),
        "lofo": lofo,
        "ceiling": [
            {"frog": f.frog, **_fit_row(c, frogs), "distance": float(f.distances(c.stroke))}
            for f, c in zip(frogs, fits["ceiling"], strict=True)
        ],
        "bootstrap": boot,
        "identifiability": identifiability(boot),
        "start_speeds": {"cyclic": cyclic, "rows": starts},
        "prediction": predicted,
    }
    record["verdict"] = verdict(record)
    return record
