"""`frogswim reproduce`: the paper's simulation results from the shipped configuration as
one JSON-able record (`reproduction_record`), which frog_env.research.reproduce_report
turns into report.md and the figures (docs/model.md §5-7; how to read it:
docs/reproduction.md)."""

from __future__ import annotations

import importlib.util
import json
import time
from importlib import resources
from pathlib import Path

import numpy as np

from .. import __version__, progress
from ..io import write_json
from ..model import FrogModel
from . import calibration, calibration_limits, sweeps, validation
from .calibration_spec import CalibrationSpec, read_spec
from .crossval import choice_cross_validated
from .predictions import added_mass_to_drag_peak_magnitude, added_mass_to_drag_thrust

PLS_OUTPUTS = ("peak_velocity", "glide_velocity", "com_work", "joint_work", "efficiency")
WORK_READINGS = ("absolute", "net")  # readings.work (docs/model.md §5)
WORK_COLUMNS = ("com_work", "joint_work", "efficiency")
MAP_COLUMNS = (
    "peak_velocity",
    "glide_velocity",
    "com_work",
    "joint_work",
    "efficiency",
    "deceleration_pct",
)
SERIES = (
    "velocity",
    "thrust",
    "thrust_translational",
    "thrust_rotational",
    "thrust_drag",
    "thrust_added_mass",
)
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
        s["added_mass_to_drag_thrust"] = float(added_mass_to_drag_thrust(s))
        s["added_mass_to_drag_peak_magnitude"] = float(added_mass_to_drag_peak_magnitude(s))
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


def with_work_reading(model: FrogModel, reading: str) -> FrogModel:
    if model.config.readings.work == reading:
        return model
    return model.with_overrides({"readings": {"work": reading}})


def work_readings(model: FrogModel, tables: dict) -> dict:
    """COM work, joint work and efficiency under both work readings: PLS shares, maxima and
    the efficiency profile, beside the paper's words about Fig. 8."""
    out = {"paper": PAPER_FIG8}
    for reading in WORK_READINGS:
        table = tables[reading]
        out[reading] = {
            "pls_shares": {c: sweeps.pls_shares(table, c) for c in WORK_COLUMNS},
            "maps": {c: _argmax_stroke(table, c) for c in WORK_COLUMNS},
            "efficiency": efficiency_profile(with_work_reading(model, reading), table),
        }
    return out


def shipped_fit(spec: CalibrationSpec, record: dict | None) -> dict | None:
    """The recorded fit of the spec's shipped candidate (frogswim calibrate
    --cross-validate), or None without a record."""
    shipped = spec.shipped
    for c in (record or {}).get("candidates", []):
        if (c["targets"], c["objective"], c["reading"]) == (
            shipped.targets,
            shipped.objective,
            shipped.reading,
        ):
            return c
    return None


def bound_candidates(bound: dict) -> dict:
    """The bound's fits (`frogswim calibrate --bound`, which no record holds) as candidates
    of a cross-validation record, so that the report's table of every fit gives their
    verdicts on every row beside the recorded ones."""
    return {
        "candidates": [
            {
                "targets": "paper",
                "objective": objective,
                "reading": "decisions, the bound's box",  # calibration_bound's reading
                "fit": {"parameters": fit["parameters"], "overrides": fit["overrides"]},
            }
            for objective, fit in bound.items()
        ]
    }


def calibration_report(
    model: FrogModel, spec: CalibrationSpec | None = None, starts: int = 4, samples: int = 4096
) -> dict:
    """Both fits to the seven targets over the calibration box; the bound (both objectives
    over the wider box); whether the configuration holds the shipped fit; the scaling
    argument, at the configuration and at each bound fit; the paper's conflicts
    (docs/model.md §7); the cross-validation that chose the shipped fit."""
    spec = spec or read_spec()
    fits = calibration.calibration_fits(model, spec, starts=starts, samples=samples)
    bound = calibration.calibration_bound(model, spec, starts=starts, samples=samples)
    record = validation.fits_record()
    shipped = shipped_fit(spec, record)
    differences = {}
    if shipped is not None:
        fitted = calibration.Fit(
            spec.shipped.reading, shipped["fit"]["parameters"], {}, {}, {}, 0.0, 0
        )
        differences = calibration.config_differences(model, fitted)
    return {
        "starts": starts,
        "samples": samples,
        "shipped": {
            "targets": spec.shipped.targets,
            "objective": spec.shipped.objective,
            "reading": spec.shipped.reading,
            "reason": spec.shipped.reason,
            "score": spec.shipped.score,
            "parameters": None if shipped is None else shipped["fit"]["parameters"],
        },
        "config_holds_shipped_fit": shipped is not None and not differences,
        "config_differences": {
            k: {"configured": a, "fitted": b} for k, (a, b) in differences.items()
        },
        "config_on_bound": calibration.parameters_on_bounds(model, spec),
        "box": {
            key: {"bounds": list(b.bounds), "reason": b.reason} for key, b in spec.reasons().items()
        },
        "fits": {objective: fit.to_dict() for objective, fit in fits.items()},
        "bound": {objective: fit.to_dict() for objective, fit in bound.items()},
        "scaling": calibration_limits.amplitude_scaling(model),
        "scaling_exponent_at_bound": {
            objective: calibration_limits.amplitude_scaling(
                calibration.with_parameters(
                    model, fit.overrides, list(fit.parameters), fit.parameters.values()
                )
            )["exponent"]
            for objective, fit in bound.items()
        },
        "conflicts": calibration_limits.paper_conflicts(model),
        "cross_validation": None if record is None else record["summary"],
        "cross_validation_command": None if record is None else record.get("command"),
        "cross_validation_choice": None if record is None else choice_cross_validated(record),
    }


def row_bounds_record() -> dict | None:
    """The shipped record of `frogswim calibrate --row-bounds` (None if absent)."""
    path = Path(str(resources.files("frog_env") / "data" / "row_bounds.json"))
    return json.loads(path.read_text()) if path.exists() else None


def most_rows_peak_meanings(model: FrogModel, bounds: dict | None) -> dict | None:
    """Row V4 under each meaning of "peak" at the setting the row bounds' greedy search
    found to hold the most rows (None without one)."""
    found = (bounds or {}).get("_most_found")
    if not found or not found["added"]:
        return None
    fit = found["added"][-1]
    setting = calibration.with_parameters(
        model,
        read_spec().readings[found["reading"]].overrides,
        list(fit["parameters"]),
        list(fit["parameters"].values()),
    )
    return {"rows": len(found["rows"]), "reading": found["reading"]} | validation.peak_meanings(
        setting
    )


def elasticity_table(model: FrogModel, sampled: dict) -> dict:
    """The torch twin's elasticities of the paper's strokes (`frogswim sensitivity`), checked
    against the sampled C_D study; {"unavailable": why} without torch installed or for a
    configuration the twin does not model."""
    if importlib.util.find_spec("torch") is None:
        return {"unavailable": "the torch twin needs `pip install 'frog_env[agents]'`"}
    from .sensitivity import sensitivity_table

    try:
        return sensitivity_table(model.config, sampled=sampled)
    except ValueError as exc:  # a reading the twin refuses, in its own words
        return {"unavailable": f"the torch twin refuses this configuration: {exc}"}


def figure_data(model: FrogModel, tables: dict, n: int) -> dict:
    """What the figures draw: every map column on the (V_t, W_r) grid under both work
    readings, and the named strokes' time series."""
    s = model.config.stroke
    names, series = sweeps.paper_strokes(model, work=True, series=True)
    return {
        "trans": np.linspace(0.0, s.max_translational_velocity, n).tolist(),
        "rot": np.linspace(0.0, s.max_rotational_velocity, n).tolist(),
        "maps": {
            reading: {c: table[c][table["phase"] == 0].reshape(n, n).tolist() for c in MAP_COLUMNS}
            for reading, table in tables.items()
        },
        "series": {
            name: {"t": series.t.tolist()} | {k: series[k][i].tolist() for k in SERIES}
            for i, name in enumerate(names)
        },
    }


def reproduction_record(
    model: FrogModel,
    n: int = 33,
    draws: int = 500,
    calibration_starts: int = 2,
    calibration_samples: int = 1024,
    config: str | None = None,
    out_dir: str | Path = "DIR",
) -> tuple[dict, dict]:
    """Everything the report says, as a JSON-able record, and the sweep tables (for the
    CSV files). `calibration_*`: the fits' starting points and minimax samples (fewer than
    `frogswim calibrate`'s 4 and 4096, which reach the same optima here)."""
    start = time.perf_counter()
    bar = progress.bar(total=6, desc="reproduce", unit="step")
    bar.set_postfix_str("validation")
    checked = validation.validate(model, config=config, draws=draws)
    bar.update()

    bar.set_postfix_str("sweeps")
    shipped_reading = model.config.readings.work
    tables = {r: sweeps.sweep(with_work_reading(model, r), n=n) for r in WORK_READINGS}
    table = tables[shipped_reading]
    strokes = stroke_results(model, table)
    bar.update()

    bar.set_postfix_str("PLS")
    pls = {column: sweeps.pls_shares(table, column) for column in PLS_OUTPUTS}
    readings = work_readings(model, tables)
    bar.update()

    bar.set_postfix_str("calibration")
    fits = calibration_report(model, starts=calibration_starts, samples=calibration_samples)
    checked["fits"] += validation.fits_tables(model, bound_candidates(fits["bound"]), draws=draws)
    bar.update()

    bar.set_postfix_str("C_D sensitivity")
    sensitivity = sweeps.drag_coefficient_sensitivity(model, draws=draws)
    elasticities = elasticity_table(model, sensitivity)
    bar.update()

    values = calibration.target_values(model)
    record = {
        "command": f"frogswim reproduce --out {out_dir}"
        + (f" --config {config}" if config else ""),
        "config_file": config,
        "frog_env_version": __version__,
        "config": model.config.to_dict(),
        "validation": checked,
        "row_bounds": row_bounds_record(),
        "most_rows_peak_meanings": most_rows_peak_meanings(model, row_bounds_record()),
        "kinematics": calibration_limits.kinematic_plausibility(model),
        "targets": [
            {
                "name": t.name,
                "row": t.row,
                "description": t.description,
                "unit": t.unit,
                "paper": t.paper,
                "model": values[t.name],
                "error_pct": 100 * (values[t.name] - t.paper) / t.paper,
            }
            for t in calibration.TARGETS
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
        "figures": figure_data(model, tables, n),
    }
    bar.set_postfix_str("done")
    bar.update()
    bar.close()
    record["seconds"] = time.perf_counter() - start
    return record, tables


def reproduce(
    model: FrogModel,
    out_dir: str | Path,
    n: int = 33,
    draws: int = 500,
    calibration_starts: int = 2,
    calibration_samples: int = 1024,
    config: str | None = None,
) -> dict:
    """The record, then its files: sweep.csv (and sweep_work_<reading>.csv for the other
    work reading), report.json, and report.md and the figures; returns the record.
    `config`: the user's config file `model` was loaded from, for the report's command
    line."""
    from .reproduce_report import write_report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    record, tables = reproduction_record(
        model,
        n=n,
        draws=draws,
        calibration_starts=calibration_starts,
        calibration_samples=calibration_samples,
        config=config,
        out_dir=out_dir,
    )
    shipped_reading = record["sweep"]["work_reading"]
    for reading, table in tables.items():
        name = "sweep.csv" if reading == shipped_reading else f"sweep_work_{reading}.csv"
        sweeps.write_sweep_csv(out / name, table)
    write_json(out / "report.json", record)
    write_report(record, out)
    return record
