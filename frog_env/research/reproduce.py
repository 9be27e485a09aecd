"""`frogswim reproduce`: the paper's simulation results from the shipped configuration, and
a report that sets each number beside the published one (docs/model.md §5-7; how to read
it: docs/reproduction.md)."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import numpy as np

from .. import __version__
from ..io import write_json, write_text
from ..model import FrogModel
from . import calibration, figures, sweeps

# Published results not used in the fit (Richards 2008, abstract): the most negative thrust
# as a fraction of the peak positive thrust, per stroke.
PUBLISHED_NEGATIVE_TO_POSITIVE = {"pure_translation": 0.70, "pure_rotation": 0.35}
PLS_OUTPUTS = ("peak_velocity", "glide_velocity", "com_work", "joint_work", "efficiency")
WORK_READINGS = ("absolute", "net")  # readings.work (docs/model.md §5)
WORK_COLUMNS = ("com_work", "joint_work", "efficiency")
# What the paper says about the Fig. 8 maps (its words; it gives no numbers for these).
PAPER_FIG8 = {
    "efficiency": 'efficiency is "almost entirely a function of rotational velocity, with '
    "maximal efficiency predicted for strokes with maximum rotational velocity and ~50% "
    'maximum translational velocity" (Fig. 8C)',
    "joint_work": 'translation and rotation have "nearly the same effect on simulated joint work"',
    "com_work": "",
}


def _argmax_stroke(table, column):
    i = int(np.argmax(table[column]))
    return {
        "value": float(table[column][i]),
        "peak_translational_velocity": float(table["peak_translational_velocity"][i]),
        "peak_rotational_velocity": float(table["peak_rotational_velocity"][i]),
    }


def stroke_results(model: FrogModel, table) -> dict[str, dict[str, float]]:
    """Every §4-5 summary of the Fig. 5/6 strokes, with the ratios the paper discusses."""
    names, res = sweeps.paper_strokes(model, work=True)
    glide_max = float(np.max(table["glide_velocity"]))
    peak_max = float(np.max(table["peak_velocity"]))
    out = {}
    for i, name in enumerate(names):
        s = res.summary(i)
        s["peak_velocity_pct_of_map_max"] = 100 * s["peak_velocity"] / peak_max
        s["glide_velocity_pct_of_map_max"] = 100 * s["glide_velocity"] / glide_max
        s["negative_to_positive_peak_thrust"] = s["peak_negative_thrust"] / s["peak_thrust"]
        s["added_mass_to_drag_peak_thrust"] = s["peak_added_mass_thrust"] / s["peak_drag_thrust"]
        out[name] = s
    return out


def efficiency_profile(model: FrogModel, table) -> dict:
    """Where efficiency peaks on the map and along W_r = W_r,max, and its value at the stroke
    the paper names best (W_r,max, half of V_t,max) as a fraction of the map maximum."""
    s = model.config.stroke
    full = table["peak_rotational_velocity"] == np.max(table["peak_rotational_velocity"])
    trans, eff = table["peak_translational_velocity"][full], table["efficiency"][full]
    best = int(np.argmax(eff))
    named = float(
        model.simulate(
            0.5 * s.max_translational_velocity, s.max_rotational_velocity, series=False
        ).efficiency
    )
    map_max = float(np.max(table["efficiency"]))
    return {
        "map_max": _argmax_stroke(table, "efficiency"),
        "full_rotation": {
            "peak_rotational_velocity": float(s.max_rotational_velocity),
            "peak_translational_velocity": trans.tolist(),
            "efficiency": eff.tolist(),
            "max": float(eff[best]),
            "max_at_peak_translational_velocity": float(trans[best]),
            "max_at_pct_of_max_translation": 100
            * float(trans[best])
            / s.max_translational_velocity,
        },
        "half_translation_full_rotation": named,
        "half_translation_full_rotation_to_map_max": named / map_max if map_max > 0 else 0.0,
    }


def work_readings(model: FrogModel, tables: dict) -> dict:
    """COM work, joint work and efficiency under both work readings: PLS shares, maxima and
    the efficiency profile, beside the paper's words about Fig. 8."""
    out = {"paper": PAPER_FIG8}
    for reading in WORK_READINGS:
        table = tables[reading]
        out[reading] = {
            "pls_shares": {c: sweeps.pls_shares(table, c) for c in WORK_COLUMNS},
            "maps": {c: _argmax_stroke(table, c) for c in WORK_COLUMNS},
            "efficiency": efficiency_profile(_with_work_reading(model, reading), table),
        }
    return out


def _with_work_reading(model: FrogModel, reading: str) -> FrogModel:
    if model.config.readings.work == reading:
        return model
    return model.with_overrides({"readings": {"work": reading}})


def calibration_report(
    model: FrogModel, spec: dict | None = None, starts: int = 4, samples: int = 4096
) -> dict:
    """Both fits over the calibration box and whether the configuration holds the shipped
    one; the bound (both objectives over the wider box); the scaling argument, at the
    configuration and at each bound fit; the paper's conflicts (docs/model.md §7)."""
    spec = spec or calibration.calibration_spec()
    shipped = calibration.shipped_objective(spec)
    fits = calibration.calibration_fits(model, spec, starts=starts, samples=samples)
    bound = calibration.calibration_bound(model, spec, starts=starts, samples=samples)
    box = {
        key: {"bounds": entry["bounds"], "reason": " ".join(entry["reason"].split())}
        for section in ("parameters", "bound_parameters")
        for key, entry in spec[section].items()
    }
    differences = calibration.config_differences(model, fits[shipped])
    return {
        "starts": starts,
        "samples": samples,
        "shipped_objective": shipped,
        "shipped_reason": " ".join(spec["shipped"]["reason"].split()),
        "config_holds_shipped_fit": not differences,
        "config_differences": {
            k: {"configured": a, "fitted": b} for k, (a, b) in differences.items()
        },
        "config_on_bound": calibration.parameters_on_bounds(model, spec),
        "box": box,
        "fits": {objective: fit.to_dict() for objective, fit in fits.items()},
        "bound": {objective: fit.to_dict() for objective, fit in bound.items()},
        "scaling": calibration.amplitude_scaling(model),
        "scaling_exponent_at_bound": {
            objective: calibration.amplitude_scaling(
                calibration.with_parameters(
                    model, {}, list(fit.parameters), fit.parameters.values()
                )
            )["exponent"]
            for objective, fit in bound.items()
        },
        "conflicts": calibration.paper_conflicts(model),
    }


def reproduce(
    model: FrogModel,
    out_dir: str | Path,
    n: int = 33,
    draws: int = 500,
    progress: bool = True,
    calibration_starts: int = 2,
    calibration_samples: int = 1024,
    config: str | None = None,
) -> dict:
    """Sweeps, figures, PLS, calibration and its bound, sensitivity and the report; returns
    the report's data. `calibration_*`: the fits' starting points and minimax samples (fewer
    than `frogswim calibrate`'s 4 and 4096, which reach the same optima here); `config`:
    the user's config file `model` was loaded from, for the report's command line."""
    from tqdm import tqdm

    start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=7, desc="reproduce", disable=not progress, unit="step")

    bar.set_postfix_str("sweeps")
    shipped_reading = model.config.readings.work
    tables = {r: sweeps.sweep(_with_work_reading(model, r), n=n) for r in WORK_READINGS}
    table = tables[shipped_reading]
    sweeps.write_sweep_csv(out / "sweep.csv", table)
    for reading in WORK_READINGS:
        if reading != shipped_reading:
            sweeps.write_sweep_csv(out / f"sweep_work_{reading}.csv", tables[reading])
    bar.update()

    bar.set_postfix_str("maps")
    for column in figures.MAPS:
        figures.performance_map(table, column, out / f"map_{column}.png")
    for reading in WORK_READINGS:
        for column in WORK_COLUMNS:
            figures.performance_map(
                tables[reading],
                column,
                out / f"map_{column}_{reading}.png",
                note=f", readings.work: {reading}",
            )
    bar.update()

    bar.set_postfix_str("strokes")
    names, series = sweeps.paper_strokes(model, work=True, series=True)
    for i, name in enumerate(names):
        figures.stroke_series(series, i, name.replace("_", " "), out / f"stroke_{name}.png")
    strokes = stroke_results(model, table)
    bar.update()

    bar.set_postfix_str("PLS")
    pls = {column: sweeps.pls_shares(table, column) for column in PLS_OUTPUTS}
    readings = work_readings(model, tables)
    bar.update()

    bar.set_postfix_str("calibration bound")
    fits = calibration_report(model, starts=calibration_starts, samples=calibration_samples)
    bar.update()

    bar.set_postfix_str("C_D sensitivity")
    sensitivity = sweeps.drag_coefficient_sensitivity(model, draws=draws)
    elasticities = elasticity_table(model, sensitivity, out)
    bar.update()

    values = calibration.target_values(model)
    report = {
        "command": f"frogswim reproduce --out {out_dir}"
        + (f" --config {config}" if config else ""),
        "config_file": config,
        "frog_env_version": __version__,
        "config": model.config.to_dict(),
        "targets": [
            {
                "name": t.name,
                "description": t.description,
                "unit": t.unit,
                "paper": t.paper,
                "model": values[t.name],
                "error_pct": 100 * (values[t.name] - t.paper) / t.paper,
            }
            for t in calibration.TARGETS
        ],
        "published_not_fitted": [
            {
                "stroke": s,
                "quantity": "peak negative / peak positive thrust",
                "paper": v,
                "model": strokes[s]["negative_to_positive_peak_thrust"],
            }
            for s, v in PUBLISHED_NEGATIVE_TO_POSITIVE.items()
        ],
        "strokes": strokes,
        "maps": {column: _argmax_stroke(table, column) for column in PLS_OUTPUTS},
        "pls_shares": pls,
        "work_readings": readings,
        "calibration": fits,
        "sensitivity": sensitivity,
        "elasticities": elasticities,
        "sweep": {
            "n": n,
            "strokes": int(len(table["peak_velocity"])),
            "file": "sweep.csv",
            "work_reading": shipped_reading,
        },
    }
    report["seconds"] = time.perf_counter() - start
    write_json(out / "report.json", report)
    write_text(out / "report.md", report_markdown(report))
    bar.set_postfix_str("done")
    bar.update()
    bar.close()
    return report


def _fit_rows(fits: dict) -> list[str]:
    """Markdown rows: each target's residual under each fit, then cost and worst."""
    objectives = list(fits)
    lines = [
        "| target | paper | " + " | ".join(o.replace("_", " ") for o in objectives) + " |",
        "| --- | --- |" + " --- |" * len(objectives),
    ]
    for i, t in enumerate(calibration.TARGETS):
        cells = [
            f"{f['targets'][i]['model']:.3f} ({f['targets'][i]['error_pct']:+.1f} %)"
            for f in fits.values()
        ]
        lines.append(f"| {t.description} | {t.paper:g} | " + " | ".join(cells) + " |")
    lines.append(
        "| worst residual | | "
        + " | ".join(f"{f['worst_pct']:.2f} %" for f in fits.values())
        + " |"
    )
    lines.append(
        "| cost 0.5 sum r^2 | | " + " | ".join(f"{f['cost']:.4f}" for f in fits.values()) + " |"
    )
    return lines


def _parameter_rows(c: dict, fits: dict, sections: list[str]) -> list[str]:
    names = " | ".join(o.replace("_", " ") for o in fits)
    lines = [
        f"| parameter | box | {names} | reason |",
        "| --- | --- |" + " --- |" * len(fits) + " --- |",
    ]
    for key in sections:
        entry = c["box"][key]
        cells = []
        for fit in fits.values():
            flag = f" ({fit['on_bound'][key]} bound)" if key in fit["on_bound"] else ""
            cells.append(f"{fit['parameters'][key]:.4g}{flag}")
        low, high = entry["bounds"]
        lines.append(
            f"| `{key}` | {low:g} - {high:g} | " + " | ".join(cells) + f" | {entry['reason']} |"
        )
    return lines


def calibration_markdown(c: dict) -> list[str]:
    shipped = c["shipped_objective"]
    lines = [
        "",
        "## Calibration (docs/calibration.md)",
        "",
        "Both objectives over the box of `configs/calibration.yaml` (docs/model.md's decisions; "
        "`frogswim calibrate --objective least_squares|minimax`):",
        "",
    ]
    lines += _fit_rows(c["fits"])
    lines += [""] + _parameter_rows(c, c["fits"], list(c["fits"][shipped]["parameters"]))
    if c["config_holds_shipped_fit"]:
        holds = "`configs/xenopus.yaml` holds this fit."
    else:
        holds = (
            "`configs/xenopus.yaml` does **not** hold this fit: "
            + ", ".join(
                f"`{k}` {v['configured']:.5g} (fit {v['fitted']:.5g})"
                for k, v in c["config_differences"].items()
            )
            + "."
        )
    on_bound = c["config_on_bound"]
    lines += [
        "",
        f"Shipped fit: **{shipped.replace('_', ' ')}**; {holds} " + c["shipped_reason"],
        "",
        "Configured parameters on a bound of their box: "
        + (", ".join(f"`{k}` ({v})" for k, v in on_bound.items()) if on_bound else "none")
        + ".",
        "",
        "## The bound (`frogswim calibrate --bound`)",
        "",
        "Both objectives with body mass, foot and body drag coefficients and the body's "
        "added-mass coefficient free as well:",
        "",
    ]
    lines += _fit_rows(c["bound"])
    lines += [""] + _parameter_rows(c, c["bound"], list(c["box"]))
    s = c["scaling"]
    lines += [
        "",
        "## Why the half-amplitude stroke stays near 40 %",
        "",
        f"Along the diagonal k (V_t,max, W_r,max), k from {s['k'][0]:g} to 1, peak velocity "
        f"goes as k^p with p = {s['exponent']:.3f}; 35 % at k = 0.5 needs "
        f"p = ln 0.35 / ln 0.5 = {s['exponent_needed']:.3f}. The exponent is 1 where added mass "
        f"alone drives the body (pure translation without foot or body drag: "
        f"p = {s['exponent_added_mass_translation']:.4f}) and grows towards 2 where the foot's "
        f"drag dominates while the body stays slower than the foot (body 1000 x heavier: "
        f"p = {s['exponent_heavy_body']:.3f}). Body drag does not set it (without body drag "
        f"p = {s['exponent_without_body_drag']:.3f}; at full amplitude the body's drag "
        f"impulse is {100 * s['body_drag_to_thrust_impulse']:.1f} % of the thrust impulse): "
        "the stroke is inertia-limited. At the bound's fits p = "
        + ", ".join(
            f"{p:.3f} ({o.replace('_', ' ')})" for o, p in c["scaling_exponent_at_bound"].items()
        )
        + ".",
    ]
    a, b = c["conflicts"]["linear_increase"], c["conflicts"]["no_negative_drag"]
    lines += [
        "",
        "## The paper's two internal conflicts",
        "",
        f"1. The paper says {a['paper_words']}: a linear increase puts the half-amplitude "
        f"stroke at {a['half_amplitude_pct_if_linear']:g} % of the maximum, but the paper "
        f"reports {a['half_amplitude_pct_paper']:g} % (the model: "
        f"{a['half_amplitude_pct_model']:.1f} %).",
        f"2. The paper says {b['paper_words']}. The prescribed foot still moves aft at "
        f"{b['foot_velocity_final']:.4f} m/s at the end of the stroke "
        f"({b['foot_velocity_final_fraction']:.4f} V_t, sech^2(pi/2)), so a body that never "
        f"overtakes the foot ends below that speed, and from the paper's "
        f"{b['paper_peak_velocity']:g} m/s peak the deceleration is at least "
        f"**{b['deceleration_floor_pct']:.1f} %**, not the {b['paper_deceleration_pct']:g} % "
        f"printed. The model's stroke obeys the premise (smallest net translational foot "
        f"velocity {b['model_net_foot_velocity_min']:.4f} m/s > 0), ends at "
        f"{b['model_glide_velocity']:.4f} m/s and decelerates {b['model_deceleration_pct']:.1f} %.",
    ]
    return lines


def readings_markdown(w: dict) -> list[str]:
    lines = [
        "",
        "## Work readings and the paper's Fig. 8 (docs/model.md §5)",
        "",
        "`absolute`: COM work = distance x time-average of |net force on the body|, joint work "
        "= sum over joints of the integral of |M omega|. `net`: mean net force x distance and "
        "the signed Eq. 10 work. Maps `map_<quantity>_<reading>.png`.",
        "",
        "| quantity | the paper | reading | rotational PLS share | maximum | at V_t (m/s) "
        "| at W_r (rad/s) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for column in WORK_COLUMNS:
        for reading in WORK_READINGS:
            r = w[reading]
            m = r["maps"][column]
            lines.append(
                f"| {column} | {w['paper'][column] if reading == WORK_READINGS[0] else ''} "
                f"| {reading} | {r['pls_shares'][column]['rotational']:.3f} | {m['value']:.4g} "
                f"| {m['peak_translational_velocity']:.3f} | {m['peak_rotational_velocity']:.2f} |"
            )
    lines += [
        "",
        "Efficiency along W_r = W_r,max:",
        "",
        "| reading | maximum | at V_t (m/s) | at % of V_t,max "
        "| at (V_t,max / 2, W_r,max) / map maximum |",
        "| --- | --- | --- | --- | --- |",
    ]
    for reading in WORK_READINGS:
        e = w[reading]["efficiency"]
        f = e["full_rotation"]
        lines.append(
            f"| {reading} | {f['max']:.4g} | {f['max_at_peak_translational_velocity']:.3f} "
            f"| {f['max_at_pct_of_max_translation']:.0f} % "
            f"| {e['half_translation_full_rotation_to_map_max']:.3f} |"
        )
    return lines


def elasticity_table(model: FrogModel, sampled: dict, out: Path) -> dict | None:
    """The torch twin's elasticities of the paper's strokes (`frogswim sensitivity`), checked
    against the sampled C_D study, and `sensitivity.png`; None without torch installed."""
    if importlib.util.find_spec("torch") is None:
        return None
    from .sensitivity import sensitivity_figure, sensitivity_table

    table = sensitivity_table(model.config, sampled=sampled)
    sensitivity_figure(table, out / "sensitivity.png")
    return table


def report_markdown(r: dict) -> str:
    lines = [
        "# Reproduction of Richards (2008): simulation results",
        "",
        f"Produced by `{r['command']}` (frog_env {r['frog_env_version']}) in {r['seconds']:.1f} s "
        + (f"from `{r['config_file']}` merged over " if r["config_file"] else "from ")
        + "the shipped configuration (`configs/xenopus.yaml`, calibrated by `frogswim "
        f"calibrate`), work reading `{r['sweep']['work_reading']}`.",
        "",
        "## Calibration targets (docs/model.md §7)",
        "",
        "| quantity | unit | paper | model | error |",
        "| --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {t['description']} | {t['unit']} | {t['paper']:g} | {t['model']:.3f} "
        f"| {t['error_pct']:+.1f} % |"
        for t in r["targets"]
    ]
    lines += calibration_markdown(r["calibration"])
    lines += [
        "",
        "## Published results not used in the fit",
        "",
        "| stroke | quantity | paper | model |",
        "| --- | --- | --- | --- |",
    ]
    lines += [
        f"| {p['stroke'].replace('_', ' ')} | {p['quantity']} | {p['paper']:.2f} "
        f"| {p['model']:.2f} |"
        for p in r["published_not_fitted"]
    ]
    lines += ["", "## The Fig. 5 and 6 strokes (from rest, phase 0)", ""]
    keys = [
        ("trans", "V_t (m/s)"),
        ("rot", "W_r (rad/s)"),
        ("peak_velocity", "peak velocity (m/s)"),
        ("peak_velocity_pct_of_map_max", "peak velocity (% of map max)"),
        ("glide_velocity", "glide velocity (m/s)"),
        ("glide_velocity_pct_of_map_max", "glide velocity (% of map max)"),
        ("deceleration_pct", "deceleration (%)"),
        ("distance", "distance (m)"),
        ("peak_thrust", "peak thrust (N)"),
        ("peak_thrust_time_frac", "time of peak thrust (fraction)"),
        ("peak_negative_thrust", "peak negative thrust (N)"),
        ("negative_to_positive_peak_thrust", "peak negative / peak positive thrust"),
        ("peak_drag_thrust", "peak drag thrust (N)"),
        ("peak_added_mass_thrust", "peak added-mass thrust (N)"),
        ("added_mass_to_drag_peak_thrust", "peak added-mass / peak drag thrust"),
        ("impulse_total", "net impulse (N s)"),
        ("impulse_first_half", "impulse, first half (N s)"),
        ("impulse_second_half", "impulse, second half (N s)"),
        ("impulse_translational", "translational impulse (N s)"),
        ("impulse_rotational", "rotational impulse (N s)"),
        ("impulse_drag", "drag impulse (N s)"),
        ("impulse_added_mass", "added-mass impulse (N s)"),
        ("com_work", "COM work (J)"),
        ("joint_work", "joint work (J)"),
        ("efficiency", "efficiency"),
        ("joint_work_hip", "hip work, absolute (J)"),
        ("joint_work_knee", "knee work, absolute (J)"),
        ("joint_work_ankle", "ankle work, absolute (J)"),
        ("joint_work_net", "net joint work, signed Eq. 10 (J)"),
        ("joint_work_net_hip", "hip work, net (J)"),
        ("joint_work_net_knee", "knee work, net (J)"),
        ("joint_work_net_ankle", "ankle work, net (J)"),
        ("joint_work_positive", "positive joint work (J)"),
        ("peak_joint_power", "peak joint power (W)"),
    ]
    names = list(r["strokes"])
    lines += [
        "| quantity | " + " | ".join(n.replace("_", " ") for n in names) + " |",
        "| --- |" + " --- |" * len(names),
    ]
    lines += [
        f"| {label} | " + " | ".join(f"{r['strokes'][n][k]:.4g}" for n in names) + " |"
        for k, label in keys
    ]
    lines += [
        "",
        f"## Performance space ({r['sweep']['strokes']} strokes, `sweep.csv`, maps `map_*.png`)",
        "",
        "| map | maximum | at V_t (m/s) | at W_r (rad/s) |",
        "| --- | --- | --- | --- |",
    ]
    lines += [
        f"| {k} | {v['value']:.4g} | {v['peak_translational_velocity']:.3f} "
        f"| {v['peak_rotational_velocity']:.2f} |"
        for k, v in r["maps"].items()
    ]
    lines += [
        "",
        "## Share of variance explained (PLS on standardised inputs, docs/model.md §6)",
        "",
        "| output | translational velocity | rotational velocity |",
        "| --- | --- | --- |",
    ]
    lines += [
        f"| {k} | {v['translational']:.3f} | {v['rotational']:.3f} |"
        for k, v in r["pls_shares"].items()
    ]
    lines += readings_markdown(r["work_readings"])
    d = r["sensitivity"]["_draws"]
    lines += [
        "",
        f"## C_D sensitivity ({d['n']} draws of C_D ~ U({d['low']}, {d['high']}), "
        f"seed {d['seed']})",
        "",
        "| stroke | drag impulse mean (N s) | s.d. | CV | peak velocity mean (m/s) | s.d. | CV |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, v in r["sensitivity"].items():
        if name.startswith("_"):
            continue
        di, pv = v["drag_impulse"], v["peak_velocity"]
        lines.append(
            f"| {name.replace('_', ' ')} | {di['mean']:.4g} | {di['sd']:.2g} "
            f"| {di['cv_pct']:.1f} % "
            f"| {pv['mean']:.4g} | {pv['sd']:.2g} | {pv['cv_pct']:.1f} % |"
        )
    lines += ["", "## Elasticities of every output to every parameter", ""]
    if r["elasticities"] is None:
        lines.append("Not computed: the torch twin needs `pip install 'frog_env[agents]'`.")
    else:
        from .sensitivity import sensitivity_markdown

        lines.append(sensitivity_markdown(r["elasticities"]))
    lines += [
        "",
        "Figures: `map_*.png` (Fig. 7-8 style), `stroke_*.png` (Fig. 5-6 style), "
        "`sensitivity.png` (elasticities).",
        "",
    ]
    return "\n".join(lines)
