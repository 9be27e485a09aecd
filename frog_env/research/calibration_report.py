"""Markdown of the calibration parts of `frogswim reproduce`'s record (the cross-validation
that chose the shipped fit, both fits to the seven targets and the bound, why the
half-amplitude stroke stays near 40 %, the paper's two conflicts, the bound of each row
still off and the kinematic plausibility of the fit), made from the record alone; and the
text `frogswim calibrate` prints."""

from __future__ import annotations

from collections.abc import Sequence

from .calibration import TARGETS
from .crossval import choice_cross_validated


def _label(name: str) -> str:
    return name.replace("_", " ")


def cross_validation_markdown(c: dict) -> list[str]:
    lines = ["", "## The shipped fit, chosen by cross-validation (docs/calibration.md)", ""]
    s = c["shipped"]
    lines.append(
        f"Shipped: targets **{s['targets']}**, **{_label(s['objective'])}**, reading "
        f"**{s['reading']}** (`configs/calibration.yaml`, `shipped:`). {s['reason']}"
    )
    if c["cross_validation"] is None:
        return lines + ["", "No cross-validation record is shipped."]
    lines += [
        "",
        f"Leave one row out, fit the rest, predict the row (`{c['cross_validation_command']}`): "
        "the mean and RMS over the rows of each row's out-of-sample error, in tolerance units "
        "(a row's error is its worst number's distance from the paper; 1 is the edge of "
        "agreement), the rows reproduced out of sample, and the rows its fit to every group "
        "reproduces (a fit, not a prediction).",
        "",
        "| targets | objective | reading | mean error | RMS error | reproduced out of sample "
        "| reproduced by the fit |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in c["cross_validation"]:
        lines.append(
            f"| {row['targets']} | {_label(row['objective'])} | {row['reading']} "
            f"| {row['mean_error']:.3f} | {row['rms_error']:.3f} "
            f"| {row['reproduced']} / {row['groups']} | {row['reproduced_in_sample']} |"
        )
    lines += ["", choice_sentence(c["cross_validation_choice"])]
    if c["config_holds_shipped_fit"]:
        holds = "`configs/xenopus.yaml` holds the shipped fit."
    else:
        holds = "`configs/xenopus.yaml` does **not** hold the shipped fit: " + ", ".join(
            f"`{k}` {v['configured']:.5g} (fit {v['fitted']:.5g})"
            for k, v in c["config_differences"].items()
        )
    on_bound = c["config_on_bound"]
    lines += [
        "",
        holds
        + " Configured parameters on a bound of their box: "
        + (", ".join(f"`{k}` ({v})" for k, v in on_bound.items()) if on_bound else "none")
        + ".",
    ]
    return lines


def _fit_rows(fits: dict) -> list[str]:
    """Markdown rows: each target's residual under each fit, then cost and worst."""
    lines = [
        "| target | paper | " + " | ".join(_label(o) for o in fits) + " |",
        "| --- | --- |" + " --- |" * len(fits),
    ]
    for i, t in enumerate(TARGETS):
        cells = [
            f"{f['targets'][i]['model']:.3f} ({f['targets'][i]['error_pct']:+.1f} %)"
            for f in fits.values()
        ]
        lines.append(f"| {t.row} {t.description} | {t.paper:g} | " + " | ".join(cells) + " |")
    lines.append(
        "| worst residual | | "
        + " | ".join(f"{f['worst_pct']:.2f} %" for f in fits.values())
        + " |"
    )
    lines.append(
        "| cost 0.5 sum r^2 | | " + " | ".join(f"{f['cost']:.4f}" for f in fits.values()) + " |"
    )
    return lines


def _parameter_rows(c: dict, fits: dict) -> list[str]:
    keys = list(next(iter(fits.values()))["parameters"])
    lines = [
        f"| parameter | box | {' | '.join(_label(o) for o in fits)} | reason |",
        "| --- | --- |" + " --- |" * len(fits) + " --- |",
    ]
    for key in keys:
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
    lines = cross_validation_markdown(c)
    lines += [
        "",
        "## Fits to the seven targets of docs/model.md §7",
        "",
        "Both objectives over the box of `configs/calibration.yaml` (docs/model.md's decisions; "
        "`frogswim calibrate --targets paper --objective least_squares|minimax`):",
        "",
    ]
    lines += _fit_rows(c["fits"]) + [""] + _parameter_rows(c, c["fits"])
    lines += [
        "",
        "## The bound (`frogswim calibrate --targets paper --bound`)",
        "",
        "Both objectives with body mass, foot and body drag coefficients and the body's "
        "added-mass coefficient free as well:",
        "",
    ]
    lines += _fit_rows(c["bound"]) + [""] + _parameter_rows(c, c["bound"])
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
        + ", ".join(f"{p:.3f} ({_label(o)})" for o, p in c["scaling_exponent_at_bound"].items())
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


def _values(numbers: dict) -> str:
    def shown(v):
        return "undefined" if v is None else f"{v if isinstance(v, float) else max(v):.3g}"

    return "; ".join(f"`{k}` {shown(v['model'])}" for k, v in numbers.items())


def row_bounds_markdown(bounds: dict | None, rows: list[dict]) -> list[str]:
    """Each row the configuration leaves off: the closest the equations get to it over the
    bound's box, alone under each reading and with the rows the configuration reproduces
    held within tolerance (docs/calibration.md gives the reasons)."""
    lines = ["", "## How close each row still off can come (`frogswim calibrate --row-bounds`)", ""]
    off = [r for r in rows if r["verdict"] == "off"]
    if not off:
        return lines + ["Every comparable row is reproduced."]
    if bounds is None:
        return lines + ["No record of the row bounds is shipped."]
    reproduced = [r["id"] for r in rows if r["verdict"] == "reproduced"]
    if "_kept" in bounds and set(bounds["_kept"]) != set(reproduced):
        lines += [
            f"The record holds {', '.join(bounds['_kept'])}, the rows reproduced where it was "
            f"made; this configuration reproduces {', '.join(reproduced) or 'none'}: rerun "
            "`frogswim calibrate --row-bounds` for its bounds.",
            "",
        ]
    lines += [
        "Each row fitted by minimax over the bound's box (the calibration box with body mass, "
        "the foot and body drag coefficients and the body's added-mass coefficient free): "
        "alone and with every row the configuration reproduces held within its tolerance, "
        "under each reading (the smallest error and where). "
        "Errors in tolerance units: at most 1 reproduces the row. Why no setting gets "
        "nearer: docs/calibration.md.",
        "",
        "| row | error here | alone: smallest error, under | with the reproduced rows held: "
        "smallest error, under | the model there |",
        "| --- | --- | --- | --- | --- |",
    ]
    for row in off:
        b = bounds.get(row["id"])
        if b is None:
            lines.append(f"| {row['id']} | {row['error']:.2f} | not recorded | | | |")
            continue
        held = b["with_the_reproduced_rows"]
        lines.append(
            f"| {row['id']} | {row['error']:.2f} | {b['error']:.2f}, {b['closest_reading']} "
            f"| {held['error']:.2f}, {held['reading']} | {_values(held['numbers'])} |"
        )
    comparable = sum(r["verdict"] != "not reproducible" for r in rows)
    off_ids = [r["id"] for r in off]
    return lines + ["", most_rows_at_once(bounds, comparable, off_ids)]


def most_rows_at_once(bounds: dict, comparable: int, off: Sequence[str] = ()) -> str:
    """What the row bounds' fits imply about how many rows any one setting reproduces (as
    bounds, the best fits found): a row that no reading brings in with the reproduced ones
    costs one of them, and rows that no reading holds together cost one of themselves;
    and how many the greedy search of `row_bounds` found one setting to hold. `off`: the
    rows the configuration leaves off, to name those the record has no bound for."""
    apart = [r for r, b in bounds.items() if not r.startswith("_")]
    apart = [r for r in apart if bounds[r]["with_the_reproduced_rows"]["objective"] > 1.0]
    found = _most_found_text(bounds.get("_most_found"), comparable)
    unrecorded = [r for r in off if r not in bounds]
    missing = (
        f"The record has no bound for {', '.join(unrecorded)}: rerun "
        "`frogswim calibrate --row-bounds`. "
        if unrecorded
        else ""
    )
    if not apart:
        every = "Every recorded row" if unrecorded else "Every row"
        return (
            f"{missing}{every} still off can be brought within tolerance with the reproduced "
            f"ones.{found}"
        )
    together = bounds.get("_together")
    if together is not None and together["error"] > 1.0:
        return (
            f"{missing}No reading brings {' or '.join(apart)} within tolerance with the "
            f"reproduced rows, and none holds {' and '.join(apart)} together (smallest joint "
            f"error {together['error']:.2f}, {together['closest_reading']}): over the box, by "
            f"the best fits found, at most {comparable - 2} of the {comparable} comparable "
            f"rows hold at once.{found}"
        )
    joint = ""
    if together is not None:
        joint = (
            f" (fitted together alone, {' and '.join(apart)} come within "
            f"{together['error']:.2f}, under {together['closest_reading']})"
        )
    return (
        f"{missing}No reading brings {' or '.join(apart)} within tolerance with the "
        f"reproduced rows{joint}: over the box, by the best fits found, at most "
        f"{comparable - 1} of the {comparable} comparable rows hold at once.{found}"
    )


def _most_found_text(found: dict | None, comparable: int) -> str:
    if found is None:
        return ""
    if found["rows"] is None:
        return " Under no reading do the reproduced rows hold together over the box."
    if not found["added"]:
        return (
            " Under no reading does any other row still off come within its tolerance with "
            "the reproduced ones held."
        )
    return (
        " Adding the others to the held rows one at a time, the closest first, under each "
        f"reading brings in the most under {found['reading']}: "
        f"{', '.join(a['row'] for a in found['added'])}, so one setting over the box "
        f"reproduces {len(found['rows'])} of the {comparable} at once, the most found."
    )


def kinematics_markdown(k: dict) -> list[str]:
    lines = [
        "",
        "## Kinematic plausibility of the fit",
        "",
        f"The fitted stroke lasts {1e3 * k['duration_s']:.1f} ms. The leg (thigh + shank "
        f"{100 * k['leg_reach_m']:.1f} cm) starts flexed at {100 * k['extension_at_start']:.0f} % "
        "of its reach; the ankle follows the foot's aft travel (docs/model.md §5.1), and a "
        f"straight leg needs {100 * k['ankle_travel_to_full_extension_m']:.1f} cm of it. "
        "Extension is the hip-ankle distance over the leg's reach (a full kick ends near "
        "100 %). The project's live-frog data (docs/model.md §8) give the foot velocities "
        "and phase, not the stroke duration, the leg's extension or the foot's rotation "
        "amplitude, so these are what the fit implies, with no measured value beside them.",
        "",
        "| stroke | V_t (m/s) | W_r (rad/s) | ankle travel (cm) | leg extension at the end "
        "| foot's turn in the stroke, of its amplitude A_r (deg) | duration a full kick "
        "would take (ms) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, s in k["strokes"].items():
        lines.append(
            f"| {name} | {s['trans']:.2f} | {s['rot']:.1f} | {100 * s['ankle_travel_m']:.2f} "
            f"| {100 * s['extension_at_end']:.0f} % | {s['rotation_in_stroke_deg']:.0f} of "
            f"{s['rotation_amplitude_deg']:.0f} "
            f"| {1e3 * s['duration_for_full_extension_s']:.0f} |"
        )
    return lines


def choice_sentence(check: dict) -> str:
    """`crossval.choice_cross_validated`'s result in words."""
    return (
        f"Chosen again without each group in turn, the winner is chosen {check['kept']} of "
        f"{check['groups']} times: choosing by the score predicts a mean error of "
        f"{check['mean_error']:.3f} and {check['reproduced']} of {check['groups']} rows."
    )


def cross_validation_text(record: dict) -> str:
    lines = [
        "Leave-one-group-out cross-validation (docs/calibration.md): mean out-of-sample error",
        "of each group in tolerance units (1 = the edge of agreement), best first",
        f"{'targets':<8}{'objective':<15}{'reading':<24}{'mean':>7}{'rms':>7}"
        f"{'reproduced':>12}{'fitted':>8}",
    ]
    for c in record["summary"]:
        lines.append(
            f"{c['targets']:<8}{c['objective']:<15}{c['reading']:<24}{c['mean_error']:>7.3f}"
            f"{c['rms_error']:>7.3f}{c['reproduced']:>8} / {c['groups']:<3}"
            f"{c['reproduced_in_sample']:>6}"
        )
    w = record["winner"]
    lines.append(f"winner: targets {w['targets']}, {w['objective']}, reading {w['reading']}")
    lines.append(choice_sentence(choice_cross_validated(record)))
    return "\n".join(lines)


def calibration_text(fits) -> str:
    labels = [f"{f.reading}, {f.objective}" for f in fits]
    width = max(len(label) for label in labels) + 2
    lines = [
        "Targets (docs/model.md §7): paper, and the model (error) for each fit "
        f"(fitted to: {fits[0].targets})"
    ]
    lines.append(f"{'':<44}{'paper':>8}" + "".join(f"{label:>{width}}" for label in labels))
    for t in TARGETS:
        row = f"{t.row + ' ' + t.name:<44}{t.paper:>8g}"
        row += "".join(
            f"{f.model_values[t.name]:>{width - 10}.3f} ({f.errors_pct()[t.name]:+5.1f}%)"
            for f in fits
        )
        lines.append(row)
    lines.append("")
    for f in fits:
        what = "worst residual" if f.targets == "paper" else "worst |z| (tolerance units)"
        worst = f"{f.worst_pct:.2f} %" if f.targets == "paper" else f"{f.worst:.3f}"
        lines.append(
            f"reading {f.reading}, {f.objective}: {what} {worst}, "
            f"cost 0.5 sum r^2 = {f.cost:.4g} ({f.evaluations} model evaluations)"
        )
        for key, value in f.parameters.items():
            low, high = f.bounds[key]
            flag = f"  ON {f.on_bound[key].upper()} BOUND" if key in f.on_bound else ""
            lines.append(f"  {key:<24} {value:.5g}   bounds [{low:g}, {high:g}]{flag}")
    return "\n".join(lines)
