"""`frogswim biology`: under which objective would live frogs' strokes be optimal?
(docs/biology.md)

For every objective of `frog_env.objectives`, at every scanned cost weight and power cap:
the optimal stroke (trans, rot, phase) on the exhaustive grid; each live frog's Mahalanobis
distance from it under that frog's s.d.; the objective at the frog's mean stroke as a
fraction of the optimum; the phase each objective would choose at the frog's own amplitudes;
the parameter that brings the frogs closest, with a bootstrap. Writes `biology.json` (every
number), `biology.md` (made from the JSON alone) and figures.

    frogswim biology --out runs/biology
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .. import __version__, objectives
from ..io import atomic_path, write_json, write_text
from ..model import FrogModel
from .frogs import STROKE_AXES, bootstrap_mean_distances, live_frogs

GRID = (33, 33, 21)  # steps of trans, rot and phase (phase over [-0.5, 0.5], the env's range)
PHASE_RANGE = 0.5
# Scanned parameters, fixed before any comparison with the frogs; every value is reported.
# Cost weight lambda: m/s of speed traded for the reference stroke's joint work.
COST_WEIGHTS = (0.0, *(float(f"{x:.3g}") for x in np.geomspace(0.01, 20.0, 40)))
# Power cap: fraction of the reference stroke's peak joint power.
POWER_CAP_FRACTIONS = tuple(float(f"{x:.3g}") for x in np.geomspace(0.005, 1.0, 40))
REPLICATES = 2000
NEAR_OPTIMAL = 0.95  # a stroke reaching this fraction of the optimum counts as near-optimal
FLAT = 0.99  # the lags of the grid strokes within 1 % of the optimum show how flat it is in phase
CONDITIONAL_PHASES = 201  # phases tried at each frog's own (trans, rot)
PPO_OBJECTIVES = ("peak_velocity", "glide_velocity", "distance")  # FrogSwim-v0 rewards as they are
# Multi-stroke: constant stroke-and-glide rhythms of the env's glide_action option, under a
# budget on the mean joint power W / T (fractions of the reference stroke's work over its
# duration), scanned like the cap.
RHYTHM = {"strokes": 5, "max_glide": 0.5}
RHYTHM_GRID = (17, 17, 11, 11)  # trans, rot, phase, glide
POWER_BUDGETS = tuple(float(f"{x:.3g}") for x in np.geomspace(0.01, 1.0, 15))
FIELDS = (
    "peak_velocity",
    "glide_velocity",
    "distance",
    "efficiency",
    "joint_work",
    "peak_joint_power",
)


def stroke_fields(model: FrogModel, trans, rot, phase) -> dict[str, np.ndarray]:
    """The summaries every objective reads, for strokes from rest (broadcast shapes)."""
    res = model.simulate(trans, rot, phase, series=False, work=True)
    return {name: np.asarray(res[name]) for name in FIELDS}


def stroke_grid(model: FrogModel, grid=GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """trans x rot x phase (indexing ij), each axis from 0 (or -0.5) to its maximum."""
    s = model.config.stroke
    return np.meshgrid(
        np.linspace(0.0, s.max_translational_velocity, grid[0]),
        np.linspace(0.0, s.max_rotational_velocity, grid[1]),
        np.linspace(-PHASE_RANGE, PHASE_RANGE, grid[2]),
        indexing="ij",
    )


def best_index(values: np.ndarray, phase: np.ndarray) -> int:
    """Flat index of the largest value; among ties (within 1e-12) the phase nearest 0, so
    that a stroke whose value does not depend on the phase (no rotation, or no stroke at all)
    is reported at the paper's phase."""
    values, phase = values.ravel(), np.broadcast_to(phase, values.shape).ravel()
    top = values.max()
    tied = np.flatnonzero(values >= top - 1e-12 * max(1.0, abs(top)))
    return int(tied[np.argmin(np.abs(phase[tied]))])


def refine(model: FrogModel, value, start: np.ndarray, start_value: float, steps: np.ndarray):
    """The grid optimum polished by Nelder-Mead (scipy, within the stroke box, in units of a
    grid step, to 1 % of a step): (stroke, value). The grid stroke stays if nothing beats it,
    so a value flat in the phase keeps the grid's phase."""
    from scipy.optimize import minimize

    s = model.config.stroke
    high = np.array([s.max_translational_velocity, s.max_rotational_velocity, PHASE_RANGE])
    low = np.array([0.0, 0.0, -PHASE_RANGE])

    def loss(u):
        return -float(value(stroke_fields(model, *(u * steps)))[()])

    simplex = [start / steps]
    for k in range(3):  # one grid step along each axis, inwards at an upper bound
        step = np.where(np.arange(3) == k, 1.0, 0.0)
        simplex.append(simplex[0] + step if start[k] + steps[k] <= high[k] else simplex[0] - step)
    sol = minimize(
        loss,
        simplex[0],
        method="Nelder-Mead",
        bounds=list(zip(low / steps, high / steps, strict=True)),
        options={
            "initial_simplex": np.array(simplex),
            "xatol": 0.01,
            "fatol": 1e-9 * max(1.0, abs(start_value)),
            "maxfev": 400,
        },
    )
    if -sol.fun > start_value:
        return np.asarray(sol.x) * steps, float(-sol.fun)
    return start, start_value


def objective_instances(reference_peak_power: float) -> list[dict]:
    """Every objective at every scanned parameter: name, parameter (cost weight, or the cap
    as a fraction of the reference peak joint power) and the value passed to the rule."""
    out = []
    for name in objectives.OBJECTIVES:
        kind = objectives.PARAMETERS.get(name)
        if kind is None:
            out.append({"objective": name, "parameter": None, "argument": None})
        elif kind == "cost_weight":
            out += [{"objective": name, "parameter": w, "argument": w} for w in COST_WEIGHTS]
        else:
            out += [
                {"objective": name, "parameter": f, "argument": f * reference_peak_power}
                for f in POWER_CAP_FRACTIONS
            ]
    return out


def label(instance: dict) -> str:
    kind = objectives.PARAMETERS.get(instance["objective"])
    if kind is None:
        return instance["objective"]
    symbol = "lambda" if kind == "cost_weight" else "cap"
    return f"{instance['objective']} ({symbol} {instance['parameter']:g})"


def analyse(
    model: FrogModel,
    grid=GRID,
    replicates: int = REPLICATES,
    seed: int = 0,
    command: str = "frogswim biology",
    rhythm_grid=RHYTHM_GRID,
) -> tuple[dict, dict]:
    """The whole analysis: (result, maps). `result` holds every number of the report (plain
    JSON); `maps` each objective's best value over the phase at each trans x rot, for the
    figures."""
    start = time.perf_counter()
    if len(grid) != 3 or min(grid) < 2:
        raise ValueError(f"grid must be 3 step counts >= 2 (trans, rot, phase) (got {tuple(grid)})")
    frogs = live_frogs()
    s = model.config.stroke
    trans, rot, phase = stroke_grid(model, grid)
    points = np.stack([trans.ravel(), rot.ravel(), phase.ravel()], axis=1)
    steps = np.array([trans[1, 0, 0], rot[0, 1, 0], phase[0, 0, 1] - phase[0, 0, 0]])
    fields = stroke_fields(model, trans, rot, phase)
    reference = objectives.reference_stroke(model)
    reference_work = objectives.reference_work(model, reference)
    reference_power = float(reference.peak_joint_power)
    means = np.array([f.mean for f in frogs])
    at_frogs = stroke_fields(model, means[:, 0], means[:, 1], means[:, 2])
    phases = np.linspace(-PHASE_RANGE, PHASE_RANGE, CONDITIONAL_PHASES)
    at_frog_amplitudes = stroke_fields(model, means[:, :1], means[:, 1:2], phases[None, :])

    instances, maps = [], {}
    for inst in objective_instances(reference_power):

        def value(f, inst=inst):
            return objectives.objective_value(
                inst["objective"], f, inst["argument"], reference_work
            )

        v = value(fields)
        i = best_index(v, phase)
        on_grid, grid_top = points[i], float(v.ravel()[i])
        # An optimum on the smallest strokes of the grid is the limit of a vanishing stroke
        # (economy: the work per distance falls with the speed): no finite optimum to polish.
        vanishing = bool(np.all(on_grid[:2] <= steps[:2] * (1 + 1e-9)))
        best, top = (
            (on_grid, grid_top) if vanishing else refine(model, value, on_grid, grid_top, steps)
        )
        near = np.vstack([best, points[v.ravel() >= NEAR_OPTIMAL * top] if top > 0 else best])
        frog_values = value(at_frogs)
        conditional = value(at_frog_amplitudes)
        rows = []
        for k, frog in enumerate(frogs):
            z = frog.z_scores(best)
            j = best_index(conditional[k], phases)
            rows.append(
                {
                    "frog": frog.frog,
                    "distance": float(frog.distances(best)),
                    "distance_trans_rot": float(np.hypot(z[0], z[1])),
                    "z": dict(zip(STROKE_AXES, z.tolist(), strict=True)),
                    "value_at_mean": float(frog_values[k]),
                    "fraction_of_optimum": float(frog_values[k] / top) if top > 0 else None,
                    "near_optimal_distance": float(frog.distances(near).min()),
                    "best_phase_at_own_amplitudes": float(phases[j]),
                    "best_phase_z": float((phases[j] - frog.phase_mean) / frog.phase_sd),
                }
            )
        distances = [r["distance"] for r in rows]
        instances.append(
            {
                **{k: inst[k] for k in ("objective", "parameter")},
                "label": label(inst),
                "optimum": {**dict(zip(STROKE_AXES, best.tolist(), strict=True)), "value": top},
                "grid_optimum": {
                    **dict(zip(STROKE_AXES, on_grid.tolist(), strict=True)),
                    "value": grid_top,
                },
                "phase_on_bound": bool(abs(best[2]) >= PHASE_RANGE - 1e-12),
                "vanishing_stroke": vanishing,
                "phase_range_within_1pct": phase_range(v, phase, top),
                "frogs": rows,
                "mean_distance": float(np.mean(distances)),
                "frogs_within_1sd": int(sum(d <= 1.0 for d in distances)),
                "frogs_near_optimal_within_1sd": int(
                    sum(r["near_optimal_distance"] <= 1.0 for r in rows)
                ),
            }
        )
        maps[label(inst)] = v.max(axis=-1)

    optima = np.array([[x["optimum"][a] for a in STROKE_AXES] for x in instances])
    boot = bootstrap_mean_distances(
        frogs, optima, replicates, seed, s.max_translational_velocity, s.max_rotational_velocity
    )
    for k, x in enumerate(instances):
        x["mean_distance_ci95"] = np.percentile(boot[:, k], [2.5, 97.5]).tolist()
    result = {
        "command": command,
        "version": __version__,
        "seconds": None,
        "grid": {
            "trans": grid[0],
            "rot": grid[1],
            "phase": grid[2],
            "phase_range": PHASE_RANGE,
            "strokes": int(points.shape[0]),
        },
        "reference": {
            "stroke": {
                "trans": s.max_translational_velocity,
                "rot": s.max_rotational_velocity,
                "phase": 0.0,
            },
            "joint_work_J": reference_work,
            "peak_joint_power_W": reference_power,
        },
        "scans": {
            "cost_weights": list(COST_WEIGHTS),
            "power_cap_fractions": list(POWER_CAP_FRACTIONS),
        },
        "near_optimal": NEAR_OPTIMAL,
        "bootstrap": {
            "replicates": replicates,
            "seed": seed,
            "method": (
                "seeded numpy resampling: frogs with replacement, then each drawn frog's strokes "
                "from its mean +- s.d. (independent normals, clipped to the stroke box); the mean "
                "of those strokes stands for the frog; 95 % percentile intervals"
            ),
        },
        "frogs": [
            frog_row(f, at_frogs, k, reference_work, reference_power) for k, f in enumerate(frogs)
        ],
        "instances": instances,
        "families": families(instances, boot),
        "bootstrap_closest": closest_shares(instances, boot),
        "own_power_cap": own_power_caps(model, frogs, fields, points, phase, at_frogs, steps),
        "rhythm": rhythm_scan(model, frogs, reference_work, rhythm_grid),
    }
    result["verdict"] = verdict(result)
    result["seconds"] = time.perf_counter() - start
    check_finite(result)
    return result, maps


def check_finite(data, where: str = "result") -> None:
    """Every number in `data` (nested dicts and lists) is finite, or a ValueError names it."""
    if isinstance(data, dict):
        for key, value in data.items():
            check_finite(value, f"{where}.{key}")
    elif isinstance(data, (list, tuple)):
        for k, value in enumerate(data):
            check_finite(value, f"{where}[{k}]")
    elif isinstance(data, float) and not np.isfinite(data):
        raise ValueError(f"{where} is not finite ({data}): the model gave no usable stroke")


def phase_range(values: np.ndarray, phase: np.ndarray, top: float) -> list[float]:
    """[min, max] of the phases of the grid strokes reaching `FLAT` of the optimum `top`
    (just the grid optimum's phase where none is that close)."""
    close = values >= FLAT * top if top > 0 else values >= top
    if not close.any():
        close = values == values.max()
    lags = np.broadcast_to(phase, values.shape)[close]
    return [float(lags.min()), float(lags.max())]


def frog_row(frog, at_frogs: dict, k: int, reference_work: float, reference_power: float) -> dict:
    """A frog's table row: its mean stroke and s.d., peak joint power and joint work."""
    power, work = float(at_frogs["peak_joint_power"][k]), float(at_frogs["joint_work"][k])
    return {
        "frog": frog.frog,
        "strokes": frog.strokes,
        "mean": dict(zip(STROKE_AXES, frog.mean.tolist(), strict=True)),
        "sd": dict(zip(STROKE_AXES, frog.sd.tolist(), strict=True)),
        "peak_joint_power_W": power,
        "peak_joint_power_fraction": power / reference_power,
        "joint_work_J": work,
        "joint_work_fraction": work / reference_work,
    }


def rhythm_scan(model: FrogModel, frogs, reference_work: float, grid=RHYTHM_GRID) -> dict:
    """The best constant stroke-and-glide rhythm (`RHYTHM`, the env's own episode returns)
    for distance per time, unconstrained and under each mean-power budget of `POWER_BUDGETS`:
    its stroke, glide, D / T and W / T, and the frogs' distances from its stroke."""
    import gymnasium as gym

    s = model.config.stroke
    axes = [
        np.linspace(0, s.max_translational_velocity, grid[0]),
        np.linspace(0, s.max_rotational_velocity, grid[1]),
        np.linspace(-PHASE_RANGE, PHASE_RANGE, grid[2]),
        np.linspace(0, RHYTHM["max_glide"], grid[3]),
    ]
    points = np.meshgrid(*axes, indexing="ij")
    returns = {
        reward: gym.make("FrogSwim-v0", reward=reward, glide_action=True, config=model, **RHYTHM)
        .unwrapped.episode_returns(*points)
        .ravel()
        for reward in ("distance_per_time", "distance_per_work")
    }
    speed, economy = returns["distance_per_time"], returns["distance_per_work"]
    power = np.where(economy > 0, speed / np.where(economy > 0, economy, 1.0), 0.0)  # W / T
    unit = reference_work / s.duration
    flat = np.stack([p.ravel() for p in points], axis=1)
    rows = []
    for budget in (None, *POWER_BUDGETS):
        allowed = np.ones(len(speed), bool) if budget is None else power <= budget * unit
        if not allowed.any():
            continue
        i = int(np.flatnonzero(allowed)[np.argmax(speed[allowed])])
        stroke = flat[i, :3]
        rows.append(
            {
                "power_budget": budget,
                "trans": float(stroke[0]),
                "rot": float(stroke[1]),
                "phase": float(stroke[2]),
                "glide": float(flat[i, 3]),
                "distance_per_time": float(speed[i]),
                "mean_power_W": float(power[i]),
                "frog_distances": [float(f.distances(stroke)) for f in frogs],
            }
        )
    return {
        **RHYTHM,
        "grid": list(grid),
        "power_unit_W": unit,
        "budgets": list(POWER_BUDGETS),
        "rows": rows,
    }


def own_power_caps(model, frogs, fields, points, phase, at_frogs, steps) -> list[dict]:
    """For each frog, speed under a cap equal to its own mean stroke's peak joint power: the
    optimum, the frog's distance from it and its speed as a fraction of the optimum's (its
    own stroke is within that cap, so its value is its peak velocity)."""
    rows = []
    for k, frog in enumerate(frogs):
        cap = float(at_frogs["peak_joint_power"][k])

        def value(f, cap=cap):
            return objectives.objective_value("power_limited_peak_velocity", f, cap)

        v = value(fields)
        i = best_index(v, phase)
        best, top = refine(model, value, points[i], float(v.ravel()[i]), steps)
        rows.append(
            {
                "frog": frog.frog,
                "power_cap_W": cap,
                "optimum": {**dict(zip(STROKE_AXES, best.tolist(), strict=True)), "value": top},
                "distance": float(frog.distances(best)),
                "z": dict(zip(STROKE_AXES, frog.z_scores(best).tolist(), strict=True)),
                "fraction_of_optimum": float(at_frogs["peak_velocity"][k]) / top,
            }
        )
    return rows


def families(instances: list[dict], boot: np.ndarray) -> dict[str, dict]:
    """For each parametric objective: the parameter minimising the frogs' mean distance, and
    its bootstrap distribution (the minimiser in each replicate)."""
    out = {}
    for name, kind in objectives.PARAMETERS.items():
        cols = [k for k, x in enumerate(instances) if x["objective"] == name]
        params = np.array([instances[k]["parameter"] for k in cols])
        observed = np.array([instances[k]["mean_distance"] for k in cols])
        chosen = params[np.argmin(boot[:, cols], axis=1)]
        best = int(np.argmin(observed))
        values, counts = np.unique(chosen, return_counts=True)
        out[name] = {
            "parameter": kind,
            "best_parameter": float(params[best]),
            "best_label": instances[cols[best]]["label"],
            "best_mean_distance": float(observed[best]),
            "best_parameter_ci95": np.percentile(chosen, [2.5, 97.5]).tolist(),
            "bootstrap_best_parameter": {
                f"{p:g}": int(c) for p, c in zip(values, counts, strict=True)
            },
            "band_ci95": np.percentile(boot[:, cols], [2.5, 97.5], axis=0).tolist(),
        }
    return out


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def closest_shares(instances: list[dict], boot: np.ndarray) -> dict[str, float]:
    """Share of the bootstrap replicates in which each objective (at any of its scanned
    parameters) is the closest to the frogs."""
    names = np.array([x["objective"] for x in instances])[np.argmin(boot, axis=1)]
    return {name: float(np.mean(names == name)) for name in objectives.OBJECTIVES}


def verdict(result: dict) -> dict:
    """Plain-language findings from the numbers (closest objective, 1-s.d. test, phase)."""
    inst = result["instances"]
    closest = min(inst, key=lambda x: x["mean_distance"])
    within = [x for x in inst if x["frogs_within_1sd"] > 0]
    near = [x for x in inst if x["frogs_near_optimal_within_1sd"] > 0]
    lo, hi = closest["mean_distance_ci95"]
    lines = [
        f"The closest objective is {closest['label']}: the frogs' mean strokes lie "
        f"{closest['mean_distance']:.2f} s.d. from its optimum on average (95 % bootstrap "
        f"interval {lo:.2f}-{hi:.2f}; Mahalanobis over trans, rot and phase). It is the "
        f"closest in {100 * result['bootstrap_closest'][closest['objective']]:.0f} % of the "
        f"bootstrap replicates."
    ]
    if within:
        best = max(within, key=lambda x: x["frogs_within_1sd"])
        lines.append(
            f"{_count(len(within), 'objective')} of the {len(inst)} scanned put at "
            f"least one frog "
            f"within 1 s.d. of the optimum; the most, {best['frogs_within_1sd']} of "
            f"{len(best['frogs'])} frogs, under {best['label']}."
        )
    else:
        lines.append(
            f"None of the {len(inst)} objectives scanned puts any frog within 1 s.d. of "
            f"its optimum."
        )
    if near:
        best = max(near, key=lambda x: x["frogs_near_optimal_within_1sd"])
        lines.append(
            f"Counting every stroke within {100 * (1 - result['near_optimal']):.0f} % of "
            f"the optimum as optimal, {_count(len(near), 'objective')} put at least one "
            f"frog within "
            f"1 s.d. of such a stroke; the most, "
            f"{_count(best['frogs_near_optimal_within_1sd'], 'frog')}, under "
            f"{best['label']}."
        )
    else:
        lines.append(
            f"Even counting every stroke within "
            f"{100 * (1 - result['near_optimal']):.0f} % of the optimum as optimal, no "
            f"objective puts a frog within 1 s.d. of one."
        )
    vanishing = [x["label"] for x in inst if x["vanishing_stroke"]]
    if vanishing:
        lines.append(
            f"The optimum of {', '.join(vanishing)} is the grid's smallest stroke: the "
            f"value grows as the stroke vanishes, so it has no finite optimum."
        )
    own = result["own_power_cap"]
    fractions = [f["fraction_of_optimum"] for f in own]
    lines.append(
        f"Within its own mean stroke's peak joint power, each frog reaches "
        f"{min(fractions):.2f}-{max(fractions):.2f} of the fastest stroke's peak "
        f"velocity; that stroke rotates the foot at "
        f"{min(f['optimum']['rot'] for f in own):.0f}-"
        f"{max(f['optimum']['rot'] for f in own):.0f} rad/s with a lag of "
        f"{min(f['optimum']['phase'] for f in own):.2f}-"
        f"{max(f['optimum']['phase'] for f in own):.2f} (mean distance "
        f"{np.mean([f['distance'] for f in own]):.2f} s.d.)."
    )
    lag = [x for x in inst if x["optimum"]["phase"] > 0]
    frog_phase = [f["mean"]["phase"] for f in result["frogs"]]
    matching = [x for x in inst if all(abs(r["z"]["phase"]) <= 1.0 for r in x["frogs"])]
    own_lag = [x for x in inst if all(abs(r["best_phase_z"]) <= 1.0 for r in x["frogs"])]
    lines.append(
        f"Phase: the frogs lag rotation behind translation by {min(frog_phase):.2f}-"
        f"{max(frog_phase):.2f} of the stroke. {len(lag)} of the {len(inst)} optima have "
        f"a positive lag; {len(matching)} within 1 s.d. of every frog's; at each frog's "
        f"own amplitudes, {_count(len(own_lag), 'objective')} choose a lag within 1 s.d. "
        f"of every frog's."
    )
    return {
        "text": " ".join(lines),
        "closest": closest["label"],
        "objectives_with_a_frog_within_1sd": [x["label"] for x in within],
        "positive_lag_optima": [x["label"] for x in lag],
        "phase_within_1sd_of_every_frog": [x["label"] for x in matching],
        "own_amplitude_phase_within_1sd_of_every_frog": [x["label"] for x in own_lag],
    }


# ---------------------------------------------------------------------------------------
# Report


def _pm(mean: float, sd: float, digits: int) -> str:
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def _fraction(x) -> str:
    return "-" if x is None else f"{x:.2f}"


def _join(values, spec: str) -> str:
    return ", ".join(format(v, spec) for v in values)


def _scan_rows(instances: list[dict], first: str = "parameter") -> list[str]:
    """Table of optima and distances; the first column is each row's `first` key."""
    rows = [
        f"| {first} | trans (m/s) | rot (rad/s) | phase | optimum | mean distance (95 % CI) "
        "| distance per frog | near-optimal distance per frog "
        "| value at frog means / optimum |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in instances:
        o, (lo, hi) = x["optimum"], x["mean_distance_ci95"]
        rows.append(
            f"| {x[first]} | {o['trans']:.3f} "
            f"| {o['rot']:.2f} | {o['phase']:+.2f}{' (bound)' if x['phase_on_bound'] else ''}"
            f"{' (vanishing stroke)' if x['vanishing_stroke'] else ''} "
            f"| {o['value']:.4g} | {x['mean_distance']:.2f} ({lo:.2f}-{hi:.2f}) "
            f"| {_join((f['distance'] for f in x['frogs']), '.2f')} "
            f"| {_join((f['near_optimal_distance'] for f in x['frogs']), '.2f')} "
            f"| {', '.join(_fraction(r['fraction_of_optimum']) for r in x['frogs'])} |"
        )
    return rows


def biology_markdown(r: dict) -> str:
    """The report, made from `biology.json` alone (tests regenerate it from the file)."""
    ref, g = r["reference"], r["grid"]
    lines = [
        "# Which objective do live frogs' strokes optimise?",
        "",
        f"Produced by `{r['command']}` (frog_env {r['version']}; the analysis, without PPO, "
        f"took {r['seconds']:.1f} s). Every "
        "number here is in `biology.json`. Method and caveats: docs/biology.md.",
        "",
        "## Verdict",
        "",
        r["verdict"]["text"],
        "",
        "## Frogs and reference stroke",
        "",
        f"Strokes: peak foot translational velocity trans (m/s), rotational velocity rot (rad/s), "
        f"phase = lag of the rotation peak behind the translation peak (fraction of the stroke). "
        f"Reference stroke (the cost's unit and the cap's): trans {ref['stroke']['trans']:g}, rot "
        f"{ref['stroke']['rot']:g}, phase 0, from rest; joint work {ref['joint_work_J']:.4g} J, "
        f"peak joint power {ref['peak_joint_power_W']:.4g} W.",
        "",
        "| frog | strokes | trans | rot | phase | peak joint power (W, / reference) "
        "| joint work (J, / reference) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for f in r["frogs"]:
        m, s = f["mean"], f["sd"]
        lines.append(
            f"| {f['frog']} | {f['strokes']} | {_pm(m['trans'], s['trans'], 2)} "
            f"| {_pm(m['rot'], s['rot'], 2)} | {_pm(m['phase'], s['phase'], 2)} "
            f"| {f['peak_joint_power_W']:.3f} ({f['peak_joint_power_fraction']:.3f}) "
            f"| {f['joint_work_J']:.4f} ({f['joint_work_fraction']:.3f}) |"
        )
    lines += [
        "",
        "## Optimal strokes and the frogs' distances",
        "",
        f"Exhaustive grid of {g['trans']} x {g['rot']} x {g['phase']} strokes (phase in "
        f"[-{g['phase_range']:g}, {g['phase_range']:g}]) from rest. Distance: Mahalanobis, over "
        "(trans, rot, phase), of the frog's mean stroke from the optimum under the frog's s.d. "
        f"(diagonal). Near-optimal distance: to the nearest grid stroke reaching "
        f"{100 * r['near_optimal']:.0f} % of the optimum. 95 % intervals: bootstrap of "
        f"{r['bootstrap']['replicates']} replicates (seed {r['bootstrap']['seed']}; "
        f"{r['bootstrap']['method']}). Frogs in the order "
        f"{_join((f['frog'] for f in r['frogs']), 'd')}.",
        "",
        "### Objectives without a parameter",
        "",
        *_scan_rows([x for x in r["instances"] if x["parameter"] is None], "objective"),
    ]
    for name, fam in r["families"].items():
        lo, hi = fam["best_parameter_ci95"]
        counts = ", ".join(f"{p}: {c}" for p, c in fam["bootstrap_best_parameter"].items())
        unit = (
            "m/s per reference joint work"
            if fam["parameter"] == "cost_weight"
            else "fraction of the reference peak joint power"
        )
        lines += [
            "",
            f"### {name} (scan of {fam['parameter']}, {unit})",
            "",
            f"Closest to the frogs: {fam['best_label']}, mean distance "
            f"{fam['best_mean_distance']:.2f}; the minimising parameter's 95 % bootstrap "
            f"interval {lo:g}-{hi:g} (replicates choosing each value: {counts}).",
        ]
        if fam["parameter"] == "power_cap":
            own = [f["peak_joint_power_fraction"] for f in r["frogs"]]
            lines.append(
                f"The frogs' own strokes need {min(own):.3f}-{max(own):.3f} of the "
                "reference peak joint power: a cap below that scales their own value "
                "down by (cap / power)^8."
            )
        lines += ["", *_scan_rows([x for x in r["instances"] if x["objective"] == name])]
    lines += [
        "",
        "### Speed within each frog's own peak joint power",
        "",
        "The power cap set to the frog's own mean stroke's peak joint power: the fastest "
        "stroke within it, and the frog's peak velocity as a fraction of that stroke's.",
        "",
        "| frog | cap (W) | trans | rot | phase | peak velocity (m/s) | distance | z "
        "(trans, rot, phase) | frog's speed / optimum |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for f in r["own_power_cap"]:
        o = f["optimum"]
        lines.append(
            f"| {f['frog']} | {f['power_cap_W']:.3f} | {o['trans']:.3f} | {o['rot']:.2f} "
            f"| {o['phase']:+.2f} | {o['value']:.3f} | {f['distance']:.2f} "
            f"| {_join(f['z'].values(), '+.2f')} | {f['fraction_of_optimum']:.2f} |"
        )
    rh = r["rhythm"]
    lines += [
        "",
        "## Multi-stroke: the best constant stroke-and-glide rhythm",
        "",
        f"{rh['strokes']} strokes from rest, each followed by a glide of "
        f"0-{rh['max_glide']:g} s (the env's glide_action option; grid "
        f"{_join(rh['grid'], 'd').replace(', ', ' x ')} of "
        "trans, rot, phase, glide): the rhythm with the largest distance per time, "
        "unconstrained and with its mean joint power W / T within a budget (a fraction of "
        f"the reference stroke's work over its duration, {rh['power_unit_W']:.3f} W).",
        "",
        "| power budget | trans | rot | phase | glide (s) | D / T (m/s) | W / T (W) "
        "| distance per frog |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in rh["rows"]:
        budget = "none" if x["power_budget"] is None else f"{x['power_budget']:g}"
        lines.append(
            f"| {budget} | {x['trans']:.3f} | {x['rot']:.2f} | {x['phase']:+.2f} "
            f"| {x['glide']:.3f} | {x['distance_per_time']:.4f} "
            f"| {x['mean_power_W']:.4f} | {_join(x['frog_distances'], '.2f')} |"
        )
    lines += [
        "",
        "## Phase",
        "",
        "The frogs' lags against each optimum's (z = (optimum - frog) / s.d.), and the lag "
        "each objective would choose at the frog's own mean amplitudes.",
        "",
        "| objective | optimum phase | lags within 1 % of the optimum | phase z per frog "
        "| best phase at each frog's amplitudes |",
        "| --- | --- | --- | --- | --- |",
    ]
    shown = [x for x in r["instances"] if x["parameter"] is None]
    shown += [
        x
        for x in r["instances"]
        if x["label"] in {fam["best_label"] for fam in r["families"].values()}
    ]
    for x in shown:
        lo, hi = x["phase_range_within_1pct"]
        lines.append(
            f"| {x['label']} | {x['optimum']['phase']:+.2f} | {lo:+.2f} to {hi:+.2f} "
            f"| {_join((f['z']['phase'] for f in x['frogs']), '+.2f')} "
            f"| {_join((f['best_phase_at_own_amplitudes'] for f in x['frogs']), '+.3f')}"
            " |"
        )
    lines += ["", "Lists from the verdict:", ""]
    for key in (
        "positive_lag_optima",
        "phase_within_1sd_of_every_frog",
        "own_amplitude_phase_within_1sd_of_every_frog",
        "objectives_with_a_frog_within_1sd",
    ):
        items = r["verdict"][key]
        lines.append(
            f"- {key.replace('_', ' ')} ({len(items)}): {', '.join(items) if items else 'none'}"
        )
    if "ppo" in r:
        lines += [
            "",
            "## PPO on a subset",
            "",
            "PPO with configs/ppo_peak_velocity.yaml, its reward swapped; the learned "
            "(deterministic) stroke against the optimum above and the frogs.",
            "",
            "| objective | timesteps | seed | trans | rot | phase | value / optimum "
            "| distance per frog | mean distance |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for p in r["ppo"]:
            s = p["learned"]
            lines.append(
                f"| {p['objective']} | {p['timesteps']} | {p['seed']} | {s['trans']:.3f} "
                f"| {s['rot']:.2f} | {s['phase']:+.2f} | {p['fraction_of_optimum']:.3f} "
                f"| {_join(p['frog_distances'], '.2f')} | {p['mean_distance']:.2f} |"
            )
    lines += [
        "",
        "## Figures",
        "",
        "- `objective_maps.png`: each objective over trans x rot (best phase at each), % of "
        "its optimum, with the frogs' mean strokes and 1-s.d. ellipses",
        "- `optimum_path.png`: the optimal stroke as the cost weight or the cap grows",
        "- `distance.png`: the frogs' mean distance against the cost weight and the cap, "
        "with the bootstrap band",
        "- `phase.png`: lags chosen at the frogs' own amplitudes",
        "",
    ]
    return "\n".join(lines)


def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def _frog_ellipses(ax, frogs: list[dict]) -> None:
    from matplotlib.patches import Ellipse

    for f in frogs:
        m, s = f["mean"], f["sd"]
        ax.add_patch(
            Ellipse(
                (m["rot"], m["trans"]),
                2 * s["rot"],
                2 * s["trans"],
                fill=False,
                ec="orange",
                lw=1.0,
            )
        )
        ax.plot(m["rot"], m["trans"], "o", color="orange", mec="black", ms=4)


def shown_instances(r: dict) -> list[dict]:
    """The parameter-free objectives and each family at its parameter closest to the frogs."""
    best = {fam["best_label"] for fam in r["families"].values()}
    return [x for x in r["instances"] if x["parameter"] is None or x["label"] in best]


def objective_maps(r: dict, maps: dict, model: FrogModel, path: Path) -> None:
    s = model.config.stroke
    shown = shown_instances(r)
    fig = _figure(16, 4.2 * ((len(shown) + 3) // 4))
    for k, x in enumerate(shown):
        ax = fig.add_subplot((len(shown) + 3) // 4, 4, k + 1)
        best = maps[x["label"]]
        top = x["optimum"]["value"]
        z = 100 * best / top if top > 0 else best
        trans = np.linspace(0, s.max_translational_velocity, best.shape[0])
        rot = np.linspace(0, s.max_rotational_velocity, best.shape[1])
        mesh = ax.pcolormesh(rot, trans, np.clip(z, 0, None), shading="auto", cmap="viridis")
        ax.contour(rot, trans, z, levels=[50, 80, 90, 95], colors="white", linewidths=0.6)
        fig.colorbar(mesh, ax=ax, label="% of optimum (best phase)")
        _frog_ellipses(ax, r["frogs"])
        ax.plot(x["optimum"]["rot"], x["optimum"]["trans"], "*", color="red", mec="black", ms=12)
        ax.set_title(f"{x['label']}\noptimum phase {x['optimum']['phase']:+.2f}", fontsize=8)
        ax.set_xlabel("W_r (rad/s)")
        ax.set_ylabel("V_t (m/s)")
    _save(fig, path)


def _family(r: dict, name: str):
    rows = [x for x in r["instances"] if x["objective"] == name and x["parameter"] > 0]
    return rows, np.array([x["parameter"] for x in rows])


def optimum_path(r: dict, path: Path) -> None:
    fig = _figure(12, 8)
    names = list(r["families"])
    for col, name in enumerate(names):
        rows, params = _family(r, name)
        for row, axis in enumerate(STROKE_AXES):
            ax = fig.add_subplot(3, len(names), row * len(names) + col + 1)
            for f in r["frogs"]:
                m, s = f["mean"][axis], f["sd"][axis]
                ax.axhspan(m - s, m + s, color="orange", alpha=0.08)
                ax.axhline(m, color="orange", lw=0.8)
            ax.plot(params, [x["optimum"][axis] for x in rows], "k.-")
            ax.set_xscale("log")
            ax.set_ylabel(axis)
            if row == 0:
                ax.set_title(name, fontsize=9)
            if row == 2:
                ax.set_xlabel(r["families"][name]["parameter"])
    _save(fig, path)


def distance_curves(r: dict, path: Path) -> None:
    fig = _figure(12, 3.8)
    names = list(r["families"])
    for col, name in enumerate(names):
        rows, params = _family(r, name)
        fam = r["families"][name]
        keep = [
            k
            for k, x in enumerate(x for x in r["instances"] if x["objective"] == name)
            if x["parameter"] > 0
        ]
        lo, hi = (np.array(b)[keep] for b in fam["band_ci95"])
        ax = fig.add_subplot(1, len(names), col + 1)
        ax.fill_between(params, lo, hi, color="grey", alpha=0.3, label="95 % bootstrap")
        ax.plot(params, [x["mean_distance"] for x in rows], "k.-", label="mean over frogs")
        ax.axhline(1.0, color="red", ls="--", lw=0.8, label="1 s.d.")
        ax.set_xscale("log")
        ax.set_xlabel(fam["parameter"])
        ax.set_ylabel("Mahalanobis distance")
        ax.set_title(name, fontsize=9)
        ax.legend(fontsize=7)
    _save(fig, path)


def phase_figure(r: dict, path: Path) -> None:
    shown = shown_instances(r)
    fig = _figure(10, 4.5)
    ax = fig.add_subplot()
    for k, f in enumerate(r["frogs"]):
        m, s = f["mean"]["phase"], f["sd"]["phase"]
        ax.errorbar(-1 + 0.1 * k, m, yerr=s, fmt="o", color="orange", mec="black", capsize=2)
        ax.plot(
            np.arange(len(shown)) + 0.1 * k,
            [x["frogs"][k]["best_phase_at_own_amplitudes"] for x in shown],
            "s",
            ms=4,
            label=f"frog {f['frog']}: best lag at its amplitudes",
        )
    ax.plot(
        np.arange(len(shown)),
        [x["optimum"]["phase"] for x in shown],
        "r*",
        ms=10,
        label="lag of the optimum",
    )
    ax.set_xticks(
        np.arange(-1, len(shown)),
        ["frogs (mean ± s.d.)"] + [x["label"] for x in shown],
        rotation=30,
        ha="right",
        fontsize=7,
    )
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_ylabel("phase (rotation lag, fraction of the stroke)")
    ax.legend(fontsize=7)
    _save(fig, path)


def write_report(
    model: FrogModel,
    out_dir: str | Path,
    grid=GRID,
    replicates: int = REPLICATES,
    seed: int = 0,
    command: str = "frogswim biology",
    ppo=None,
    rhythm_grid=RHYTHM_GRID,
) -> dict:
    """`analyse`, then biology.json, biology.md and the figures in `out_dir`. `ppo`, if
    given, is called as ppo(result, out_dir) and its rows are reported as the PPO check
    (`frog_env.agents.biology.ppo_subset`, which `frogswim biology --ppo` hands in)."""
    out = Path(out_dir)
    result, maps = analyse(
        model, grid, replicates=replicates, seed=seed, command=command, rhythm_grid=rhythm_grid
    )
    if ppo is not None:
        result["ppo"] = ppo(result, out)
    write_json(out / "biology.json", result)
    write_text(out / "biology.md", biology_markdown(result))
    objective_maps(result, maps, model, out / "objective_maps.png")
    optimum_path(result, out / "optimum_path.png")
    distance_curves(result, out / "distance.png")
    phase_figure(result, out / "phase.png")
    return result
