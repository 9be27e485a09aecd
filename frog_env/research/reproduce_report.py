"""report.md and the figures of `frogswim reproduce`, made from its record alone
(frog_env.research.reproduce.reproduction_record; docs/reproduction.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import write_text
from . import calibration_report, figures, validation_report

STROKE_KEYS = (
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
    ("peak_negative_added_mass_thrust", "peak negative added-mass thrust (N)"),
    ("added_mass_to_drag_thrust", "peak added-mass / peak drag thrust, positive peaks"),
    (
        "added_mass_to_drag_peak_magnitude",
        "the same, each thrust's largest excursion either way",
    ),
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
    ("leg_extension_max", "largest leg extension (of thigh + shank)"),
)
WORK_COLUMNS = ("com_work", "joint_work", "efficiency")


def _most_rows_peak_lines(found: dict | None) -> list[str]:
    """Row V4 under each meaning of "peak" at the setting holding the most rows."""
    if found is None:
        return []
    ratios = "; ".join(
        f"{e['label']}{' (judged)' if e['judged'] else ''} "
        + " and ".join(f"{value:.3f}" for value in e["ratio"].values())
        for e in found["meanings"].values()
    )
    strokes = " and ".join(s.replace("_", " ") for s in found["paper"])
    return [
        "",
        f"At the setting that holds the most rows ({found['rows']}, under {found['reading']}), "
        f"row V4 ({strokes}; the paper "
        + " and ".join(f"{v:g}" for v in found["paper"].values())
        + f') under each meaning of "peak": {ratios}.',
    ]


def readings_markdown(w: dict) -> list[str]:
    readings = [r for r in w if r != "paper"]
    lines = [
        "",
        "## Work readings and the paper's Fig. 8 (docs/model.md §5)",
        "",
        "`absolute`: COM work = distance x time-average of |net force on the body|, joint work "
        "= sum over joints of the integral of |M omega|. `net`: mean net force x distance and "
        "the signed Eq. 10 work. Maps `map_<quantity>.png` under the configured reading, "
        "`map_<quantity>_<reading>.png` under the other.",
        "",
        "| quantity | the paper | reading | rotational PLS share | maximum | at V_t (m/s) "
        "| at W_r (rad/s) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for column in WORK_COLUMNS:
        for reading in readings:
            r = w[reading]
            m = r["maps"][column]
            lines.append(
                f"| {column} | {w['paper'][column] if reading == readings[0] else ''} "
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
    for reading in readings:
        e = w[reading]["efficiency"]
        f = e["full_rotation"]
        lines.append(
            f"| {reading} | {f['max']:.4g} | {f['max_at_peak_translational_velocity']:.3f} "
            f"| {f['max_at_pct_of_max_translation']:.0f} % "
            f"| {e['half_translation_full_rotation_to_map_max']:.3f} |"
        )
    return lines


def sensitivity_markdown(r: dict) -> list[str]:
    d = r["sensitivity"]["_draws"]
    lines = [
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
    if "unavailable" in r["elasticities"]:
        lines.append(f"Not computed: {r['elasticities']['unavailable']}.")
    else:
        from .sensitivity import sensitivity_markdown as elasticities

        lines.append(elasticities(r["elasticities"]))
    return lines


def report_markdown(r: dict) -> str:
    v = r["validation"]
    lines = [
        "# Reproduction of Richards (2008): simulation results",
        "",
        f"Produced by `{r['command']}` (frog_env {r['frog_env_version']}) in {r['seconds']:.1f} s "
        + (f"from `{r['config_file']}` merged over " if r["config_file"] else "from ")
        + "the shipped configuration (`configs/xenopus.yaml`, calibrated by `frogswim "
        f"calibrate`), work reading `{r['sweep']['work_reading']}`.",
        "",
        "## Every result the paper prints, beside the model (`frogswim validate`)",
        "",
        f"Tolerance: {v['tolerance']}; a bound or a range counts from its edge; a row is "
        "reproduced when every one of its numbers is (docs/reproduction.md). At the shipped "
        "fit the rows it was fitted to are fits, not predictions: the cross-validation below "
        "gives each row's out-of-sample error.",
        "",
        "**" + validation_report.counts_sentence(v["counts"]) + ".**",
        "",
    ]
    lines += validation_report.table_markdown(v)
    lines += ["", "### How the paper's words are read", ""]
    lines += validation_report.words_markdown(v)
    lines += ["", '### What the C_D test\'s "net drag" may mean', ""]
    lines += validation_report.drag_markdown(v["drag_meanings"])
    lines += ["", '### What row V4\'s "peak" may mean', ""]
    lines += validation_report.peak_markdown(v["peak_meanings"])
    lines += ["", "### Each fit `frogswim calibrate` offers", ""]
    lines += validation_report.fits_markdown(v)
    lines += calibration_report.row_bounds_markdown(r["row_bounds"], v["rows"])
    lines += _most_rows_peak_lines(r["most_rows_peak_meanings"])
    lines += calibration_report.kinematics_markdown(r["kinematics"])
    lines += calibration_report.calibration_markdown(r["calibration"])
    lines += ["", "## The Fig. 5 and 6 strokes (from rest, phase 0)", ""]
    names = list(r["strokes"])
    lines += [
        "| quantity | " + " | ".join(figures.STROKE_TITLES.get(n, n) for n in names) + " |",
        "| --- |" + " --- |" * len(names),
    ]
    lines += [
        f"| {label} | " + " | ".join(f"{r['strokes'][n][k]:.4g}" for n in names) + " |"
        for k, label in STROKE_KEYS
    ]
    lines += [
        "",
        f"## Performance space ({r['sweep']['strokes']} strokes, `sweep.csv`, maps `map_*.png`)",
        "",
        "| map | maximum | at V_t (m/s) | at W_r (rad/s) |",
        "| --- | --- | --- | --- |",
    ]
    lines += [
        f"| {k} | {m['value']:.4g} | {m['peak_translational_velocity']:.3f} "
        f"| {m['peak_rotational_velocity']:.2f} |"
        for k, m in r["maps"].items()
    ]
    lines += [
        "",
        "## Share of variance explained (PLS on standardised inputs, docs/model.md §6)",
        "",
        "| output | translational velocity | rotational velocity |",
        "| --- | --- | --- |",
    ]
    lines += [
        f"| {k} | {s['translational']:.3f} | {s['rotational']:.3f} |"
        for k, s in r["pls_shares"].items()
    ]
    lines += readings_markdown(r["work_readings"])
    lines += sensitivity_markdown(r)
    lines += [
        "",
        "Figures: `map_*.png` (Fig. 7-8 style), `stroke_*.png` (Fig. 5-6 style), "
        "`sensitivity.png` (elasticities).",
        "",
    ]
    return "\n".join(lines)


def write_figures(r: dict, out: Path) -> None:
    """The maps under the configured work reading (`map_<quantity>.png`) and the work maps
    under the other (`map_<quantity>_<reading>.png`), the named strokes' time series and
    the elasticities."""
    f = r["figures"]
    trans, rot = np.asarray(f["trans"]), np.asarray(f["rot"])
    configured = r["sweep"]["work_reading"]
    for reading, maps in f["maps"].items():
        for column, z in maps.items():
            if reading == configured:
                figures.performance_map(trans, rot, z, column, out / f"map_{column}.png")
            elif column in WORK_COLUMNS:
                figures.performance_map(
                    trans,
                    rot,
                    z,
                    column,
                    out / f"map_{column}_{reading}.png",
                    title_note=f", work reading {reading}",
                )
    for name, series in f["series"].items():
        title = figures.STROKE_TITLES.get(name, name)
        figures.stroke_series(series, title, out / f"stroke_{name}.png")
    if "unavailable" not in r["elasticities"]:
        from .sensitivity import sensitivity_figure

        sensitivity_figure(r["elasticities"], out / "sensitivity.png")


def write_report(r: dict, out: str | Path) -> None:
    out = Path(out)
    write_text(out / "report.md", report_markdown(r))
    write_figures(r, out)
