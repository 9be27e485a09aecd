"""`frogswim validate`: every number the paper prints beside the model's, with its tolerance
and a verdict (docs/reproduction.md), under the configuration and under each fit that
`frogswim calibrate` offers (their record: frog_env/data/calibration_fits.json).

How rows are counted: a row is one id of frog_env/data/published.yaml (T1-T7, V1-V14: 21
rows); the comparable rows are those marked reproducible (20: all but V13). A number is
reproduced when its distance from the paper's claim is at most one tolerance unit (15 % of
the printed value, or 5 points for a percentage; a bound or range counts from its edge), and
a row when every one of its numbers is."""

from __future__ import annotations

import functools
import json
import time
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..model import FrogModel
from .batch import with_values
from .calibration_spec import read_spec
from .predictions import predict, predict_batch
from .published import PublishedRow, published_rows
from .sweeps import DRAG_MEANINGS, drag_coefficient_sensitivity

VERDICTS = ("reproduced", "off", "not reproducible")
# Row V4's "peak": each candidate meaning (an observable, stroke by stroke) -> (label,
# description); the one judged is the observable of V4's numbers in published.yaml.
PEAK_MEANINGS = {
    "added_mass_to_drag_peak_magnitude": (
        "largest excursions",
        "each thrust's largest excursion either way, positive or negative",
    ),
    "added_mass_to_drag_thrust": ("positive peaks", "each thrust's largest positive value"),
}
# How far off a number is that the model cannot compute, in tolerance units (the fits'
# frog_env.research.calibration.INFEASIBLE_Z).
UNDEFINED_Z = 10.0


def fits_record_path() -> Path:
    return Path(str(resources.files("frog_env") / "data" / "calibration_fits.json"))


@functools.cache
def fits_record() -> dict | None:
    """The shipped record of `frogswim calibrate --cross-validate` (None if absent)."""
    path = fits_record_path()
    return json.loads(path.read_text()) if path.exists() else None


def number_entry(number, value) -> dict[str, Any]:
    """One number's line: the paper, the model, its distance in tolerance units, a verdict.
    A per-frog value (frogs.*) is judged by the frog farthest from the claim. A value the
    model cannot compute (its leg cannot reach the stroke's ankle path) is off by
    `UNDEFINED_Z`, as in the fits."""
    values = np.atleast_1d(np.asarray(value, dtype=float))
    undefined = bool(np.any(np.isnan(values)))
    zs = np.array([number.z(v) for v in values])
    z = UNDEFINED_Z if undefined else float(zs[np.argmax(np.abs(zs))])
    model = float(values[0]) if np.ndim(value) == 0 else values.tolist()
    if undefined:
        model = None
    error = None
    if number.claim == "value" and not undefined and np.ndim(value) == 0:
        error = (
            model - number.paper
            if number.tolerance == "points"
            else (100.0 * (model - number.paper) / number.paper)
        )
    return {
        "observable": number.observable,
        "claim": number.claim,
        "paper": list(number.paper) if number.claim == "range" else number.paper,
        "paper_text": number.paper_text(),
        "unit": number.unit,
        "tolerance": number.tolerance_text(),
        "words": number.words,
        "repeats": list(number.repeats),  # not fitted: it follows from these rows' numbers
        "model": model,
        "error": error,  # points, or % of the printed value
        "z": z,
        "verdict": "reproduced" if abs(z) <= 1.0 else "off",
        "undefined": undefined,
    }


def row_entries(rows: tuple[PublishedRow, ...], values: dict) -> list[dict[str, Any]]:
    out = []
    for row in rows:
        numbers = [number_entry(n, values[n.observable]) for n in row.numbers]
        if not row.reproducible:
            verdict = "not reproducible"
        else:
            verdict = "reproduced" if all(n["verdict"] == "reproduced" for n in numbers) else "off"
        out.append(
            {
                "id": row.id,
                "section": row.section,
                "quantity": row.quantity,
                "quote": row.quote,
                "where": row.where,
                "reason": row.reason,
                "numbers": numbers,
                "error": max((abs(n["z"]) for n in numbers), default=None),
                "verdict": verdict,
            }
        )
    return out


def counts(entries: list[dict]) -> dict[str, int]:
    comparable = [r for r in entries if r["verdict"] != "not reproducible"]
    numbers = [n for r in comparable for n in r["numbers"]]
    return {
        "rows": len(entries),
        "comparable": len(comparable),
        "reproduced": sum(r["verdict"] == "reproduced" for r in comparable),
        "numbers": len(numbers),
        "numbers_reproduced": sum(n["verdict"] == "reproduced" for n in numbers),
    }


def table(model: FrogModel, draws: int = 500, map_n: int = 33) -> dict[str, Any]:
    """Every row of published.yaml at `model`: the rows with their numbers and verdicts, and
    the counts."""
    entries = row_entries(published_rows(), predict(model, map_n=map_n, draws=draws))
    return {"rows": entries, "counts": counts(entries)}


def drag_meanings(model: FrogModel, draws: int = 500) -> dict[str, Any]:
    """Row V12: the spread (coefficient of variation, %) of each candidate meaning of the
    paper's "net drag" over its C_D test, per named stroke."""
    study = drag_coefficient_sensitivity(model, draws=draws)
    strokes = [name for name in study if not name.startswith("_")]
    return {
        "draws": study["_draws"],
        "meanings": {
            meaning: {
                "description": text,
                "cv_pct": {s: study[s]["meanings"][meaning]["cv_pct"] for s in strokes},
            }
            for meaning, text in DRAG_MEANINGS.items()
        },
    }


def _v4_numbers() -> dict[str, Any]:
    """Row V4's published numbers by stroke."""
    (row,) = [r for r in published_rows() if r.id == "V4"]
    return {n.observable.partition(".")[2]: n for n in row.numbers}


def peak_meanings(model: FrogModel) -> dict[str, Any]:
    """Row V4: the ratio of peak added-mass to peak drag thrust under each meaning of
    "peak" (`PEAK_MEANINGS`), on each of the row's strokes, beside the paper's values."""
    numbers = _v4_numbers()
    paper = {stroke: n.paper for stroke, n in numbers.items()}
    judged = next(iter(numbers.values())).observable.partition(".")[0]
    names = [f"{m}.{s}" for m in PEAK_MEANINGS for s in paper]
    values = predict_batch(model, [], np.zeros((1, 0)), names, map_n=0)
    return {
        "paper": paper,
        "meanings": {
            m: {
                "label": label,
                "description": text,
                "judged": m == judged,
                "ratio": {s: float(values[f"{m}.{s}"][0]) for s in paper},
            }
            for m, (label, text) in PEAK_MEANINGS.items()
        },
    }


def peak_meanings_out_of_sample(model: FrogModel, record: dict | None) -> dict[str, Any] | None:
    """Row V4 predicted under each meaning of "peak" by each recorded candidate's fit
    without V4 (`frogswim calibrate --cross-validate`): that fit never sees the row, so it
    is the same whichever meaning V4 is judged by. Per meaning, how many candidates'
    predictions reproduce the row, and each of its numbers. None without a record."""
    if record is None:
        return None
    by_stroke = _v4_numbers()
    predicted = {m: [] for m in PEAK_MEANINGS}
    for candidate in record["candidates"]:
        fold = {"overrides": candidate["fit"]["overrides"]} | candidate["out_of_sample"]["V4"]
        meanings = peak_meanings(fit_model(model, fold))["meanings"]
        for m, entry in meanings.items():
            zs = {s: by_stroke[s].z(v) for s, v in entry["ratio"].items()}
            predicted[m].append(
                {k: candidate[k] for k in ("targets", "objective", "reading")}
                | {"ratio": entry["ratio"], "within": {s: abs(z) <= 1.0 for s, z in zs.items()}}
            )
    return {
        "candidates": len(record["candidates"]),
        "meanings": {
            m: {
                "reproduced": sum(all(c["within"].values()) for c in rows),
                "within_by_stroke": {s: sum(c["within"][s] for c in rows) for s in by_stroke},
                "range": {
                    s: [min(c["ratio"][s] for c in rows), max(c["ratio"][s] for c in rows)]
                    for s in by_stroke
                },
                "per_candidate": rows,
            }
            for m, rows in predicted.items()
        },
    }


def fit_model(model: FrogModel, entry: dict) -> FrogModel:
    """`model` under a recorded fit: docs/model.md's decisions (configs/calibration.yaml's
    `decisions` reading), its reading's overrides over them, then its parameters."""
    decisions = read_spec().readings["decisions"].overrides
    base = model.with_overrides(decisions).with_overrides(entry["overrides"])
    return with_values(base, list(entry["parameters"]), list(entry["parameters"].values()))


def fits_tables(model: FrogModel, record: dict | None, draws: int = 500) -> list[dict]:
    """The verdict of every row under each recorded fit (frogswim calibrate's), beside
    the configuration's."""
    out = []
    for candidate in (record or {}).get("candidates", []):
        fitted = table(fit_model(model, candidate["fit"]), draws=draws)
        out.append(
            {
                "targets": candidate["targets"],
                "objective": candidate["objective"],
                "reading": candidate["reading"],
                "parameters": candidate["fit"]["parameters"],
                "verdicts": {r["id"]: r["verdict"] for r in fitted["rows"]},
                "errors": {r["id"]: r["error"] for r in fitted["rows"]},
                "counts": fitted["counts"],
            }
        )
    return out


def validate(model: FrogModel, config: str | None = None, draws: int = 500) -> dict[str, Any]:
    """The whole validation record: the configuration's table, the V12 and V4 meanings, and the
    table under each recorded fit, with the command and its time."""
    start = time.perf_counter()
    record = fits_record()
    out = {
        "command": "frogswim validate" + (f" --config {config}" if config else ""),
        "config_file": config,
        "tolerance": "15 % of the printed value, or 5 points for a percentage",
        **table(model, draws=draws),
        "drag_meanings": drag_meanings(model, draws=draws),
        "peak_meanings": peak_meanings(model)
        | {"out_of_sample": peak_meanings_out_of_sample(model, record)},
        "fits": fits_tables(model, record, draws=draws),
        "cross_validation": None if record is None else record.get("summary"),
    }
    out["seconds"] = time.perf_counter() - start
    return out
