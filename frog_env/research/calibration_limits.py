"""Why the paper's results cannot all be met (docs/model.md §7, docs/calibration.md): the
scaling argument for the half-amplitude stroke, the paper's two internal conflicts, the
closest each row can come over the plausible box (`row_bounds`), and what the fitted
stroke means for a live frog (`kinematic_plausibility`), each computed on the model."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import progress
from ..model import FrogModel
from .calibration import (
    TARGETS,
    fit_parameters,
    residual_function,
    target_values,
    with_parameters,
)
from .predictions import predict
from .published import published_rows
from .solvers import Residuals
from .validation import number_entry

# The half-amplitude target of docs/model.md §7: 35 % of the map maximum.
HALF_AMPLITUDE_PCT = next(t.paper for t in TARGETS if t.row == "T4")


def amplitude_scaling(model: FrogModel, k_low: float = 0.5, points: int = 11) -> dict[str, Any]:
    """The scaling argument of docs/model.md §7, checked on the model: peak velocity along the
    diagonal k (V_t,max, W_r,max), k in [k_low, 1], fitted by v ~ k^p (least squares in
    log-log), beside the exponent the 35 % half-amplitude target needs, ln(0.35) / ln(0.5),
    and the exponent in three limits: without body drag (is the stroke drag-limited?),
    added mass alone (pure translation with foot and body drag removed: a linear system,
    p = 1) and a body 1000 times heavier (the body stays much slower than the foot, where
    the foot's quadratic drag takes p towards 2)."""
    s = model.config.stroke
    k = np.linspace(k_low, 1.0, points)

    def exponent(m, trans=s.max_translational_velocity, rot=s.max_rotational_velocity):
        res = m.simulate(k * trans, k * rot, series=False, work=False)
        return float(np.polyfit(np.log(k), np.log(res.peak_velocity), 1)[0]), res

    p, res = exponent(model)
    no_body_drag = model.with_overrides({"body": {"drag_coefficient": 0.0}})
    added_mass = model.with_overrides(
        {"body": {"drag_coefficient": 0.0}, "foot": {"drag_coefficient": 0.0}}
    )
    heavy = model.with_overrides({"body": {"mass": 1000.0 * model.config.body.mass}})
    return {
        "k": k.tolist(),
        "peak_velocity": res.peak_velocity.tolist(),
        "exponent": p,
        "exponent_needed": float(np.log(HALF_AMPLITUDE_PCT / 100.0) / np.log(0.5)),
        "exponent_without_body_drag": exponent(no_body_drag)[0],
        "exponent_added_mass_translation": exponent(added_mass, rot=0.0)[0],
        "exponent_heavy_body": exponent(heavy)[0],
        "body_drag_to_thrust_impulse": float(-res.impulse_body_drag[-1] / res.impulse_total[-1]),
    }


def translation_deceleration_floor(model: FrogModel) -> dict[str, float]:
    """The paper's second conflict (docs/model.md §7), from the model's kinematics: in pure
    translation (V_t,max, W_r = 0) the foot still moves aft at the end of the stroke; if the
    net translational foot velocity stays positive ("no negative drag was produced") the
    body ends slower than the foot, which bounds the deceleration from below."""
    s = model.config.stroke
    res = model.simulate(s.max_translational_velocity, 0.0, series=True, work=False)
    foot_final = float(res.foot_translational_velocity[-1])
    paper_peak = _paper("T3")
    paper_decel = _paper("T7")
    return {
        "foot_velocity_final": foot_final,
        "foot_velocity_final_fraction": foot_final / s.max_translational_velocity,
        "paper_peak_velocity": paper_peak,
        "deceleration_floor_pct": 100.0 * (1.0 - foot_final / paper_peak),
        "paper_deceleration_pct": paper_decel,
        "model_net_foot_velocity_min": float(
            np.min(res.foot_translational_velocity - res.velocity)
        ),
        "model_glide_velocity": float(res.glide_velocity),
        "model_deceleration_pct": float(res.deceleration_pct),
    }


def paper_conflicts(model: FrogModel) -> dict[str, dict[str, Any]]:
    """The paper's two internal conflicts (docs/model.md §7), with the model's numbers."""
    half = target_values(model)[_name("T4")]
    return {
        "linear_increase": {
            "paper_words": 'proportional amplitude increases "predict a linear increase in peak '
            'stroke swimming velocity"',
            "half_amplitude_pct_if_linear": 50.0,
            "half_amplitude_pct_paper": HALF_AMPLITUDE_PCT,
            "half_amplitude_pct_model": half,
        },
        "no_negative_drag": {
            "paper_words": 'for pure translation, net translational foot velocity "was positive '
            'throughout limb extension and no negative drag was produced"',
            **translation_deceleration_floor(model),
        },
    }


def _paper(row: str) -> float:
    return next(t.paper for t in TARGETS if t.row == row)


def _name(row: str) -> str:
    return next(t.name for t in TARGETS if t.row == row)


HELD = 100.0  # how steeply a held number counts as it nears its tolerance's edge


def _bound_fit(model, spec, reading, numbers, kept, starts, samples, label):
    """Minimax over the bound's box of `numbers`' |z|, with every number of `kept` held
    within its tolerance: a held number counts as 1 + HELD (|z| - 1) once that is positive,
    0 below 1 - 1/HELD, so the minimax's value is at most 1 exactly when the row and every
    held number are within tolerance. Values are measured as `frogswim validate` does."""
    box, overrides = spec.bounds(reading, bound=True), spec.readings[reading].overrides
    fn = residual_function(model, box, None, [*numbers, *kept], overrides)
    k = len(numbers)

    def held(U):
        R = fn(U)
        R[:, k:] = np.sign(R[:, k:]) * np.maximum(1.0 + HELD * (np.abs(R[:, k:]) - 1.0), 0.0)
        return R

    fit = fit_parameters(
        model,
        box,
        numbers=[*numbers, *kept],
        overrides=overrides,
        reading=reading,
        objective="minimax",
        starts=starts,
        samples=samples,
        label=label,
        residuals=Residuals(held),
    )
    fitted = with_parameters(model, overrides, list(fit.parameters), fit.parameters.values())
    values = predict(fitted)
    entries = [number_entry(n, values[n.observable]) for n in numbers]
    error = max(abs(n["z"]) for n in entries)
    kept_worst = max((abs(number_entry(n, values[n.observable])["z"]) for n in kept), default=0.0)
    return {
        "error": error,
        # The minimax's own value: above 1 where the row or a held number is off.
        "objective": max(error, 1.0 + HELD * (kept_worst - 1.0)),
        "numbers": {n["observable"]: {"model": n["model"], "z": n["z"]} for n in entries},
        "kept_worst": kept_worst,
        "parameters": fit.parameters,
        "on_bound": fit.on_bound,
    }


def row_bounds(
    model: FrogModel,
    spec,
    rows: Sequence[str],
    kept_rows: Sequence[str] = (),
    readings: Sequence[str] | None = None,
    starts: int = 2,
    samples: int = 1024,
) -> dict[str, Any]:
    """The closest each row of `rows` can come to the paper over the bound's box (the
    calibration box and `bound_parameters`), in tolerance units, by minimax, under each
    reading: alone, and with every row of `kept_rows` (those the shipped fit reproduces)
    held within its tolerance. The rows no reading brings in with the kept ones are then
    fitted together, alone, under each reading (`_together`): above 1, no setting holds
    them at once. The others are added to the held rows one at a time under each reading,
    each time the one that comes closest, until none comes within its tolerance
    (`_most_found`: a setting that holds that many rows at once; docs/calibration.md)."""
    readings = list(readings or spec.readings)
    by_row = {r.id: r for r in published_rows()}
    kept = [n for r in kept_rows for n in by_row[r].numbers]
    bar = progress.bar(total=2 * len(rows) * len(readings), desc="row bounds")

    def per_reading(numbers, held):
        fits = {}
        for reading in readings:
            label = "+".join(sorted({n.row for n in numbers}))
            fits[reading] = _bound_fit(model, spec, reading, numbers, held, starts, samples, label)
            bar.update()
        best = min(fits, key=lambda r: fits[r]["objective"])
        return fits, best

    out, held_fits = {"_kept": list(kept_rows)}, {}
    for row_id in rows:
        numbers = list(by_row[row_id].numbers)
        alone, best = per_reading(numbers, [])
        held, best_held = per_reading(numbers, kept)
        held_fits[row_id] = held
        out[row_id] = {
            "readings": alone,
            "closest_reading": best,
            "error": alone[best]["error"],
            "with_the_reproduced_rows": held[best_held] | {"reading": best_held},
            "with_the_reproduced_rows_by_reading": {
                r: {k: f[k] for k in ("error", "kept_worst", "objective")} for r, f in held.items()
            },
        }
    apart = [r for r in rows if out[r]["with_the_reproduced_rows"]["objective"] > 1.0]
    if len(apart) > 1:
        bar.total += len(readings)
        together, best = per_reading([n for r in apart for n in by_row[r].numbers], [])
        out["_together"] = {
            "rows": apart,
            "readings": together,
            "closest_reading": best,
            "error": together[best]["error"],
            "objective": together[best]["objective"],
        }
    candidates = [r for r in rows if r not in apart]
    out["_most_found"] = _most_found(
        model, spec, readings, candidates, kept_rows, held_fits, starts, samples
    )
    bar.close()
    return out


def _most_found(model, spec, readings, candidates, kept_rows, first_fits, starts, samples):
    """Greedy, under each reading: the candidate row closest to its tolerance with the held
    rows joins them, until none comes within it (the first round is `first_fits`, already
    computed). A reading under which the kept rows do not hold even alone counts None. The
    reading that holds the most rows, and each reading's count."""
    by_row = {r.id: r for r in published_rows()}
    kept = [n for r in kept_rows for n in by_row[r].numbers]
    searches = {}
    for reading in readings:
        held, added = list(kept_rows), []
        fits = {r: first_fits[r][reading] for r in candidates}
        while fits:
            row = min(fits, key=lambda r: fits[r]["objective"])
            if fits[row]["objective"] > 1.0:
                break
            held.append(row)
            added.append({"row": row, **fits.pop(row)})
            numbers = [n for r in held for n in by_row[r].numbers]
            fits = {
                r: _bound_fit(model, spec, reading, by_row[r].numbers, numbers, starts, samples, r)
                for r in fits
            }
        if not added:
            alone = _bound_fit(model, spec, reading, kept, [], starts, samples, "kept")
            if alone["error"] > 1.0:
                held = None
        searches[reading] = {"reading": reading, "rows": held, "added": added}
    count = {r: None if f["rows"] is None else len(f["rows"]) for r, f in searches.items()}
    best = max(count, key=lambda r: -1 if count[r] is None else count[r])
    return searches[best] | {"rows_by_reading": count}


def kinematic_plausibility(model: FrogModel) -> dict[str, Any]:
    """What the fitted stroke means for a live Xenopus: how far the leg extends by the end
    of the stroke, the foot's rotation amplitude and the stroke duration, for the sweep's
    largest stroke and the live frogs' mean strokes (docs/model.md §8), beside the duration
    a full kick would take at their foot velocities."""
    from .frogs import live_frogs

    s, leg = model.config.stroke, model.config.leg
    reach = leg.thigh_length + leg.shank_length
    start = float(np.hypot(leg.ankle_start_forward, leg.ankle_start_lateral)) / reach
    # Ankle travel to a straight leg, from its start (docs/model.md §5.1: the ankle moves aft
    # in a straight line): x with (x0 - x)^2 + y0^2 = reach^2.
    travel_full = float(np.sqrt(reach**2 - leg.ankle_start_lateral**2) + leg.ankle_start_forward)
    strokes = {
        "largest (V_t,max, W_r,max)": (s.max_translational_velocity, s.max_rotational_velocity)
    }
    strokes |= {f"frog {f.frog} mean": (f.trans_mean, f.rot_mean) for f in live_frogs()}
    out = {
        "duration_s": s.duration,
        "leg_reach_m": reach,
        "extension_at_start": start,
        "ankle_travel_to_full_extension_m": travel_full,
        "strokes": {},
    }

    def angle(trans, rot):
        return model.leg_pose(trans, rot, 0.0, [0.0, s.duration])["foot_angle"]

    for name, (trans, rot) in strokes.items():
        extension = float(model.leg_extension(trans))
        out["strokes"][name] = {
            "trans": trans,
            "rot": rot,
            "extension_at_end": extension,
            "ankle_travel_m": float(model.ankle_travel(trans)),
            "rotation_amplitude_deg": float(np.degrees(2.0 * s.duration * rot / np.pi)),
            # theta_f(t_ps) - theta_f(0) at phase 0: A_r tanh(pi/2), as the ankle's A_t
            "rotation_in_stroke_deg": float(np.degrees(np.ptp(angle(trans, rot)))),
            # t_ps for which the ankle's travel A_t tanh(pi/2) = 2 t V tanh(pi/2) / pi
            # reaches a straight leg at this stroke's V_t
            "duration_for_full_extension_s": float(
                np.pi * travel_full / (2.0 * trans * np.tanh(np.pi / 2))
            ),
        }
    return out
