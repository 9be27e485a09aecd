"""Calibration chosen by what it predicts (docs/calibration.md): leave-one-group-out
cross-validation over every number the paper prints, a group being one row of
frog_env/data/published.yaml (T1-T7, V1-V12, V14).

A candidate is a way to calibrate: its targets (docs/model.md §7's seven, by relative
residuals, or every published number, in tolerance units), its objective (least squares or
minimax) and its reading (configs/calibration.yaml). For each group the candidate is fitted
without it and the group is predicted; a group's error is its worst number's distance from
the paper in tolerance units (1 = the edge of agreement), measured as `frogswim validate`
measures it. The score is the mean error over the groups; the candidate with the lowest
ships. `frogswim calibrate --cross-validate --out FILE` runs it once and records it."""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import progress
from ..io import write_json
from ..model import FrogModel
from . import calibration, solvers, validation
from .calibration_spec import OBJECTIVES, TARGET_SETS, CalibrationSpec
from .published import published_rows


def groups() -> list[str]:
    """The comparable rows, each a group of the cross-validation."""
    return [row.id for row in published_rows() if row.reproducible]


class _Columns(solvers.Residuals):
    """The residuals of some columns of another `Residuals`, sharing its evaluations."""

    def __init__(self, full: solvers.Residuals, keep: np.ndarray):
        super().__init__(lambda U: full.many(U)[:, keep])
        self.full, self.keep = full, keep

    def one(self, x):
        return self.full.one(x)[self.keep]


def _held_out(model: FrogModel, fit: calibration.Fit, rows: Sequence[str], draws: int):
    """group -> its error (worst |z|), each number's z and the fit's parameters, for the
    groups `rows` at `fit`, as `frogswim validate` measures them."""
    fitted = validation.fit_model(model, {"overrides": fit.overrides, "parameters": fit.parameters})
    entries = {r["id"]: r for r in validation.table(fitted, draws=draws)["rows"]}
    return {
        g: {
            "error": entries[g]["error"],
            "z": {n["observable"]: n["z"] for n in entries[g]["numbers"]},
            "parameters": fit.parameters,
        }
        for g in rows
    }


def _family(
    model: FrogModel,
    spec: CalibrationSpec,
    reading: str,
    targets: str,
    objectives: Sequence[str],
    folds: Sequence[str],
    starts: int,
    samples: int,
    draws: int,
    loss: str,
    bound: bool,
    fit_repeats: bool,
    tick,
) -> list[dict[str, Any]]:
    """Every candidate of one reading and target set: its fold fits and its full fit."""
    entry = spec.readings[reading]
    box = spec.bounds(reading, bound=bound)
    if targets == "paper":
        rows = np.array([t.row for t in calibration.TARGETS])
        fn = calibration.residual_function(
            model, box, calibration.paper_targets(), None, entry.overrides
        )
    else:
        numbers = calibration.comparable_numbers(repeats=fit_repeats)
        fn = calibration.residual_function(model, box, None, numbers, entry.overrides)
    full = solvers.Residuals(fn)
    sobol = None
    if "minimax" in objectives:  # one Sobol stage for every fold: each takes its columns
        sobol = solvers.sobol_worst(full, len(box), samples, seed=0, reduce=False)
    out = []
    for objective in objectives:
        held_out, candidate = {}, {"targets": targets, "objective": objective, "reading": reading}
        for fold in [*folds, None]:
            if targets == "paper":
                keep = np.flatnonzero(rows != fold)
            else:  # less the numbers that repeat the fold's (comparable_numbers)
                kept = calibration.comparable_numbers([fold], repeats=fit_repeats)
                keep = np.flatnonzero([n in kept for n in numbers])
            kwargs = dict(
                reading=reading,
                overrides=entry.overrides,
                starts=starts,
                objective=objective,
                samples=samples,
                loss=loss,
                residuals=_Columns(full, keep),
                sobol=None
                if sobol is None
                else (sobol[0], np.max(np.abs(sobol[1][:, keep]), axis=1)),
            )
            if targets == "paper":
                fit = calibration.fit_parameters(
                    model, box, calibration.paper_targets([fold]), **kwargs
                )
            else:
                fit = calibration.fit_parameters(model, box, numbers=kept, label="all", **kwargs)
            if fold is not None:
                held_out[fold] = _held_out(model, fit, [fold], draws)[fold]
            else:
                errors = _held_out(model, fit, groups(), draws)
                candidate["fit"] = {
                    "parameters": fit.parameters,
                    "overrides": fit.overrides,
                    "on_bound": fit.on_bound,
                    "cost": fit.cost,
                    "worst": fit.worst,
                    "errors": {g: e["error"] for g, e in errors.items()},
                    "reproduced": sum(e["error"] <= 1.0 for e in errors.values()),
                }
                if targets == "paper":  # a fit to §7's rows predicts every V row
                    held_out |= {g: e for g, e in errors.items() if g.startswith("V")}
            tick()
        candidate["out_of_sample"] = held_out
        errors = np.array([e["error"] for e in held_out.values()])
        candidate["score"] = {
            "mean_error": float(np.mean(errors)),
            "rms_error": float(np.sqrt(np.mean(errors**2))),
            "reproduced": int(np.sum(errors <= 1.0)),
            "groups": len(errors),
        }
        out.append(candidate)
    return out


def _part_path(parts, task) -> Path:
    return Path(parts) / f"{task[2]}.{task[3]}.json"


def _part(parts, task, settings) -> list | None:
    """A task's kept result, if `parts` holds one made with the same settings."""
    if parts is None or not _part_path(parts, task).exists():
        return None
    kept = json.loads(_part_path(parts, task).read_text())
    return kept["candidates"] if kept["settings"] == settings else None


def _keep(parts, task, settings, result: list) -> list:
    if parts is not None:
        write_json(_part_path(parts, task), {"settings": settings, "candidates": result})
    return result


def _task(arguments) -> list[dict[str, Any]]:
    """One (reading, target set) of the cross-validation, in a worker process."""
    return _family(*arguments, lambda: None)


def cross_validate(
    model: FrogModel,
    spec: CalibrationSpec,
    readings: Sequence[str] | None = None,
    target_sets: Sequence[str] = TARGET_SETS,
    objectives: Sequence[str] = OBJECTIVES,
    folds: Sequence[str] | None = None,
    starts: int = 4,
    samples: int = 4096,
    draws: int = 500,
    workers: int = 1,
    parts: str | Path | None = None,
    loss: str = "linear",
    bound: bool = False,
    fit_repeats: bool = False,
) -> dict[str, Any]:
    """Leave-one-group-out cross-validation of every candidate (targets x objective x
    reading); `folds`: the groups left out in turn (default: all of them; a §7 fit predicts
    every V row without leaving it out); `workers`: processes, each taking one reading and
    target set at a time; `parts`: a folder that keeps each reading and target set's result
    as it is done, and from which a rerun with the same settings takes it; `loss`: least
    squares' (`calibration.fit_parameters`; a robust one only with least squares alone);
    `bound`: fit over the bound's wider box; `fit_repeats`: the fits to every number take
    the numbers that repeat others too (published.yaml's `repeats`). Returns the JSON-able
    record: each candidate's out-of-sample errors, its score, its fit to every group, and
    the winner."""
    calibration.check_loss(loss, objectives)
    for name, flag in (("bound", bound), ("fit_repeats", fit_repeats)):
        if not isinstance(flag, bool):
            raise ValueError(f"{name} must be True or False (got {flag!r})")
    start = time.perf_counter()
    readings = list(readings or spec.readings)
    folds = list(folds or groups())
    t_folds = [g for g in folds if g.startswith("T")]
    tasks = [
        (
            model,
            spec,
            r,
            t,
            objectives,
            t_folds if t == "paper" else folds,
            starts,
            samples,
            draws,
            loss,
            bound,
            fit_repeats,
        )
        for r, t in itertools.product(readings, target_sets)
    ]
    settings = {"objectives": list(objectives), "folds": folds, "starts": starts}
    settings |= {"samples": samples, "draws": draws, "loss": loss, "bound": bound}
    settings |= {"fit_repeats": fit_repeats}
    done = {i: _part(parts, task, settings) for i, task in enumerate(tasks)}
    todo = [i for i, result in done.items() if result is None]
    if workers > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        # Not fork: a process that has run the threaded kernel cannot fork (GNU OpenMP).
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            results = pool.map(_task, [tasks[i] for i in todo])
            parts_done = progress.bar(
                zip(todo, results, strict=True), total=len(todo), desc="cross-validation"
            )
            for i, result in parts_done:
                done[i] = _keep(parts, tasks[i], settings, result)
    else:
        total = sum(len(objectives) * (len(tasks[i][5]) + 1) for i in todo)
        bar = progress.bar(total=total, desc="cross-validation", unit="fit")
        for i in todo:
            bar.set_postfix_str(f"{tasks[i][2]}, {tasks[i][3]}")
            done[i] = _keep(parts, tasks[i], settings, _family(*tasks[i], bar.update))
        bar.close()
    candidates = [c for i in range(len(tasks)) for c in done[i]]
    ranked = sorted(candidates, key=lambda c: (c["score"]["mean_error"], -c["score"]["reproduced"]))
    best = ranked[0]
    return {
        "folds": folds,
        "starts": starts,
        "samples": samples,
        "draws": draws,
        "loss": loss,
        "bound": bound,
        "fit_repeats": fit_repeats,
        "box": {r: spec.bounds(r, bound=bound) for r in readings},
        "candidates": candidates,
        "winner": {k: best[k] for k in ("targets", "objective", "reading")},
        "summary": [
            {k: c[k] for k in ("targets", "objective", "reading")}
            | c["score"]
            | {"reproduced_in_sample": c["fit"]["reproduced"]}
            for c in ranked
        ],
        "seconds": time.perf_counter() - start,
    }


def choice_cross_validated(record: dict[str, Any]) -> dict[str, Any]:
    """The choice of candidate cross-validated too, from a record of `cross_validate`: for
    each group every candidate predicted, the candidate ranked first on the other groups (by
    mean error, then rows reproduced, as the winner is), and its error on that group. Their
    mean estimates the error of choosing by the score; each fit behind the other groups'
    errors saw the group, so it approximates nested cross-validation, which would refit
    every candidate without it."""
    candidates = record["candidates"]
    groups = [
        g
        for g in candidates[0]["out_of_sample"]
        if all(g in c["out_of_sample"] for c in candidates)
    ]
    if len(groups) < 2:
        raise ValueError(f"the choice needs two groups every candidate predicted (got {groups})")
    errors = np.array([[c["out_of_sample"][g]["error"] for g in groups] for c in candidates])
    names = [(c["targets"], c["objective"], c["reading"]) for c in candidates]
    picks, chosen = {}, []
    for j, group in enumerate(groups):
        rest = np.delete(errors, j, axis=1)
        k = min(range(len(candidates)), key=lambda i: (rest[i].mean(), -np.sum(rest[i] <= 1.0)))
        picks[group] = ", ".join(names[k])
        chosen.append(float(errors[k, j]))
    w = record["winner"]
    winner = ", ".join((w["targets"], w["objective"], w["reading"]))
    return {
        "picks": picks,
        "winner": winner,
        "kept": sum(p == winner for p in picks.values()),
        "mean_error": float(np.mean(chosen)),
        "reproduced": int(np.sum(np.array(chosen) <= 1.0)),
        "groups": len(groups),
    }
