"""`frogswim biology`: under which objective would live frogs' strokes be optimal?
(docs/biology.md)

Part 2 of the report, the single-objective scan: for every objective of
`frog_env.objectives`, at every scanned cost weight and power cap, the optimal stroke
(trans, rot, phase) on the exhaustive grid; each live frog's Mahalanobis distance from it
under that frog's s.d.; the objective at the frog's mean stroke as a fraction of the
optimum; the phase each objective would choose at the frog's own amplitudes; the parameter
that brings the frogs closest, with a bootstrap. Part 1, inverse optimal control, is
`ioc_study` (`--ioc`). `write_report` computes the record (`biology.json`) and hands it to
`biology_report` and `biology_figures`, which read nothing else.

    frogswim biology --out runs/biology [--ioc]
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .. import __version__, objectives, progress
from ..io import write_json, write_text
from ..model import FrogModel
from .biology_budgets import RHYTHM_GRID, own_power_caps, rhythm_scan
from .biology_grid import (
    GRID,
    PHASE_RANGE,
    best_index,
    check_finite,
    check_grid,
    grid_steps,
    refine,
    stroke_fields,
    stroke_grid,
)
from .frogs import STROKE_AXES, bootstrap_mean_distances, live_frogs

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
    rhythm_grid=RHYTHM_GRID,
) -> dict:
    """The single-objective scan as a plain-JSON record: every number of part 2 of the
    report, and (`maps`) the shown objectives' best value over the phase at each trans x rot
    of the grid, for the figures."""
    start = time.perf_counter()
    grid = check_grid(grid)
    frogs = live_frogs()
    s = model.config.stroke
    trans, rot, phase = stroke_grid(model, grid)
    points = np.stack([trans.ravel(), rot.ravel(), phase.ravel()], axis=1)
    steps = grid_steps(model, grid)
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
        # An optimum on the smallest strokes of the grid is the limit of a vanishing stroke
        # (economy: the work per distance falls with the speed): no finite optimum to polish.
        vanishing = bool(np.all(points[i, :2] <= steps[:2] * (1 + 1e-9)))
        on_grid, grid_top = points[i], float(v.ravel()[i])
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
    result["maps"] = {x["label"]: maps[x["label"]].tolist() for x in shown_instances(result)}
    result["seconds"] = time.perf_counter() - start
    check_finite(result)
    return result


def shown_instances(r: dict) -> list[dict]:
    """The parameter-free objectives and each family at its parameter closest to the frogs."""
    best = {fam["best_label"] for fam in r["families"].values()}
    return [x for x in r["instances"] if x["parameter"] is None or x["label"] in best]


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


def write_report(
    model: FrogModel,
    out_dir: str | Path,
    grid=GRID,
    replicates: int = REPLICATES,
    seed: int = 0,
    command: str = "frogswim biology",
    ppo=None,
    rhythm_grid=RHYTHM_GRID,
    ioc: bool = False,
    ioc_replicates: int | None = None,
    ioc_options: dict | None = None,
) -> dict:
    """The record (`analyse`, and with `ioc` part 1: `ioc_study.run`), then biology.json,
    biology.md and the figures in `out_dir`, rendered from the record alone. `ppo`, if
    given, is called as ppo(scan, out_dir) and its rows are reported as the PPO check
    (`frog_env.agents.biology.ppo_subset`, which `frogswim biology --ppo` hands in).
    `ioc_options`: further keywords of `ioc_study.run`. A progress bar of the parts on a
    terminal (`frog_env.progress`)."""
    from . import biology_figures, biology_report, ioc_study

    start = time.perf_counter()
    out = Path(out_dir)
    bar = progress.bar(total=3 if ioc else 2, desc="biology", unit="part")
    bar.set_postfix_str("single objectives")
    scan = analyse(model, grid, replicates=replicates, seed=seed, rhythm_grid=rhythm_grid)
    bar.update()
    record = {"command": command, "version": __version__, "seconds": None, "verdict": None}
    if ioc:
        part = time.perf_counter()
        record["ioc"] = ioc_study.run(
            model,
            scan,
            grid,
            replicates=ioc_study.REPLICATES if ioc_replicates is None else ioc_replicates,
            seed=seed,
            progress=bar.set_postfix_str,
            **(ioc_options or {}),
        )
        record["ioc"]["seconds"] = time.perf_counter() - part
        bar.update()
    record["scan"] = scan
    record["verdict"] = {"text": (record["ioc"] if ioc else scan)["verdict"]["text"]}
    record["seconds"] = time.perf_counter() - start
    if ppo is not None:
        scan["ppo"] = ppo(scan, out)
    check_finite(record)
    bar.set_postfix_str("report")
    write_json(out / "biology.json", record)
    write_text(out / "biology.md", biology_report.biology_markdown(record))
    biology_figures.write_figures(record, out, biology_report.figure_names(record))
    bar.update()
    bar.close()
    return record
