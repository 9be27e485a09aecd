"""Calibration of the morphology the paper does not give to its published results
(docs/model.md §7, docs/calibration.md): to its seven sweep results (`targets="paper"`,
relative residuals) or to every number it prints (`targets="all"`, residuals in tolerance
units, frog_env.research.published), by least squares or minimax, under each reading of
the spec (frog_env.research.calibration_spec).

Every fit evaluates the model through `predictions.predict_batch`, many parameter vectors
a call (`target_values_batch`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import FrogModel
from . import published, solvers, validation
from .batch import with_values
from .calibration_spec import OBJECTIVES, TARGET_SETS, CalibrationSpec, read_spec
from .predictions import predict_batch

# A number the model cannot compute at a parameter vector (the leg out of reach) counts as
# this many tolerance units off: such vectors lie outside the reading's feasible set.
INFEASIBLE_Z = validation.UNDEFINED_Z
# The map of a fit over every number: 9 x 9 holds the named strokes (0, 0.5 and 1 of each
# maximum) and puts the PLS shares within 1 point of the 33 x 33 map's at the fits
# (docs/calibration.md).
FIT_MAP_N = 9


@dataclass(frozen=True)
class Target:
    """A published result of the paper's sweep used for calibration (docs/model.md §7)."""

    name: str  # the observable (frog_env.research.predictions.OBSERVABLES)
    row: str
    description: str
    paper: float
    unit: str


TARGETS = tuple(
    Target(n.observable, row.id, row.quantity, n.paper, n.unit)
    for row in published.published_rows()
    if row.section == "7"
    for n in row.numbers
    if n.fitted
)


def target_values_batch(
    model: FrogModel, keys: Sequence[str], X, names: Sequence[str] | None = None, **kwargs
) -> np.ndarray:
    """The observables `names` (default: the seven `TARGETS`) at each row of X, the config
    keys `keys` set over `model`: (N, len(names)); frogs.* give their worst frog's value
    only through `z_residuals`, so they are not taken here."""
    names = list(names or [t.name for t in TARGETS])
    values = predict_batch(model, keys, X, names, **kwargs)
    return np.column_stack([values[n] for n in names])


def target_values(model: FrogModel) -> dict[str, float]:
    """The model's value of every `TARGETS` entry. The map maximum is taken at V_t,max and
    W_r,max, where the paper's map peaks (and the model's: its peak velocity grows with
    both inputs)."""
    row = target_values_batch(model, [], np.zeros((1, 0)))[0]
    return {t.name: float(v) for t, v in zip(TARGETS, row, strict=True)}


def with_parameters(model: FrogModel, overrides: dict, keys, x) -> FrogModel:
    """`model` with `overrides` and the dotted config keys `keys` set to the values `x`."""
    base = model.with_overrides(overrides) if overrides else model
    return with_values(base, list(keys), list(x))


def z_residuals(numbers, values: dict[str, np.ndarray]) -> np.ndarray:
    """(N, len(numbers)): each number's distance from its claim in tolerance units (for
    frogs.*, the frog farthest from it), `INFEASIBLE_Z` where the model has no value."""
    columns = []
    for n in numbers:
        with np.errstate(invalid="ignore"):  # `z` compares NaN (no value): INFEASIBLE_Z below
            z = np.vectorize(n.z, otypes=[float])(np.asarray(values[n.observable], dtype=float))
        if z.ndim > 1:
            farthest = np.argmax(np.where(np.isnan(z), np.inf, np.abs(z)), axis=1)
            z = z[np.arange(len(z)), farthest]
        columns.append(np.where(np.isnan(z), INFEASIBLE_Z, z))
    return np.column_stack(columns)


@dataclass
class Fit:
    """One calibration: what it fitted, the parameters, residuals and the model's values."""

    reading: str
    parameters: dict[str, float]
    bounds: dict[str, tuple[float, float]]
    model_values: dict[str, float]
    overrides: dict[str, Any]
    cost: float
    evaluations: int
    on_bound: dict[str, str] = field(default_factory=dict)
    objective: str = "least_squares"
    targets: str = "paper"
    residuals: dict[str, float] = field(default_factory=dict)  # name -> relative, or z

    def errors_pct(self, targets=TARGETS) -> dict[str, float]:
        return {t.name: 100.0 * (self.model_values[t.name] - t.paper) / t.paper for t in targets}

    @property
    def worst(self) -> float:
        """The largest |residual| (relative for the seven targets, tolerance units for all)."""
        return max(abs(r) for r in self.residuals.values())

    @property
    def worst_pct(self) -> float:
        """The largest relative residual over the seven targets, %."""
        return max(abs(e) for e in self.errors_pct().values())

    def to_dict(self) -> dict[str, Any]:
        errors = self.errors_pct()
        return {
            "reading": self.reading,
            "objective": self.objective,
            "targets_fitted": self.targets,
            "parameters": self.parameters,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "on_bound": self.on_bound,
            "targets": [
                {
                    "name": t.name,
                    "row": t.row,
                    "description": t.description,
                    "unit": t.unit,
                    "paper": t.paper,
                    "model": self.model_values[t.name],
                    "error_pct": errors[t.name],
                }
                for t in TARGETS
            ],
            "residuals": self.residuals,
            "cost": self.cost,
            "worst": self.worst,
            "worst_pct": self.worst_pct,
            "evaluations": self.evaluations,
            "overrides": self.overrides,
        }


def _unit_box(bounds: dict[str, tuple[float, float]]):
    keys = list(bounds)
    low = np.array([bounds[k][0] for k in keys], dtype=float)
    high = np.array([bounds[k][1] for k in keys], dtype=float)
    for key, lo, hi in zip(keys, low, high, strict=True):
        if not lo < hi:
            raise ValueError(
                f"calibration bounds of {key} must be [low, high] with low < high "
                f"(got [{lo:g}, {hi:g}])"
            )
    return keys, low, high


def residual_function(
    model: FrogModel,
    bounds: dict[str, tuple[float, float]],
    targets: dict[str, float] | None = None,
    numbers: Sequence[published.PublishedNumber] | None = None,
    overrides: dict | None = None,
):
    """The batched residuals r(U) (N, m) of unit-box points U (N, len(bounds)): relative,
    value / paper - 1, for `targets` (observable -> published value), or in tolerance units
    for `numbers` (frog_env.research.published)."""
    keys, low, high = _unit_box(bounds)
    base = model.with_overrides(overrides) if overrides else model
    if numbers is not None:
        names = list(dict.fromkeys(n.observable for n in numbers))

        def batch(U):
            values = predict_batch(base, keys, low + U * (high - low), names, map_n=FIT_MAP_N)
            return z_residuals(numbers, values)

        return batch
    names = list(targets)
    goal = np.array([targets[n] for n in names], dtype=float)
    for name, value in zip(names, goal, strict=True):
        if not np.isfinite(value) or value == 0:
            raise ValueError(
                f"calibration target {name} must be finite and non-zero "
                f"(relative residuals; got {value})"
            )

    def relative(U):
        values = target_values_batch(base, keys, low + U * (high - low), names)
        return values / goal - 1.0

    return relative


def fit_parameters(
    model: FrogModel,
    bounds: dict[str, tuple[float, float]],
    targets: dict[str, float] | None = None,
    overrides: dict | None = None,
    reading: str = "decisions",
    starts: int = 4,
    seed: int = 0,
    objective: str = "least_squares",
    samples: int = 4096,
    numbers: Sequence[published.PublishedNumber] | None = None,
    label: str = "paper",
    sobol=None,
    residuals: solvers.Residuals | None = None,
    loss: str = "linear",
) -> Fit:
    """Fit the parameters in `bounds` by least squares (cost 0.5 sum r^2, `starts` starting
    points) or minimax (the smallest worst |r|, `samples` Sobol points then SLSQP from the
    best `starts`): to `targets` (observable -> value) by relative residuals, or to the
    published `numbers` by their distances in tolerance units. `sobol`, `residuals`: an
    earlier Sobol stage of the same residual function, to reuse (cross-validation);
    `loss`: least squares' loss (`solvers.LOSSES`), whose scale is 1: a robust one weighs
    residuals beyond one tolerance unit (`numbers`) less than their squares, and relative
    residuals (`targets`) only beyond 100 %, where it is all but r^2."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)} (got {objective!r})")
    check_loss(loss, [objective])
    overrides = overrides or {}
    keys, low, high = _unit_box(bounds)
    if residuals is None:
        residuals = solvers.Residuals(residual_function(model, bounds, targets, numbers, overrides))
    before = residuals.evaluations
    if objective == "least_squares":
        unit, _ = solvers.least_squares_unit_box(
            residuals, len(keys), starts=starts, seed=seed, loss=loss
        )
    else:
        unit, _, _ = solvers.minimax_unit_box(
            residuals, len(keys), samples=samples, starts=starts, seed=seed, sobol=sobol
        )
    x = low + unit * (high - low)
    r = residuals.one(unit)
    if not np.all(np.isfinite(r)):
        raise ValueError(
            f"calibration ({objective}) ended at parameters where a residual is not finite: "
            f"{dict(zip(keys, x.tolist(), strict=True))}"
        )
    fitted = with_parameters(model, overrides, keys, x)
    names = [n.id for n in numbers] if numbers is not None else list(targets)
    return Fit(
        reading=reading,
        parameters=dict(zip(keys, x.tolist(), strict=True)),
        bounds={k: (float(bounds[k][0]), float(bounds[k][1])) for k in keys},
        model_values=target_values(fitted),
        overrides=overrides,
        cost=0.5 * float(np.sum(r**2)),
        evaluations=residuals.evaluations - before,
        on_bound={
            k: ("low" if u < 1e-4 else "high")
            for k, u in zip(keys, unit, strict=True)
            if u < 1e-4 or u > 1 - 1e-4
        },
        objective=objective,
        targets=label if numbers is not None else "paper",
        residuals=dict(zip(names, r.tolist(), strict=True)),
    )


def check_loss(loss: str, objectives: Sequence[str]) -> None:
    """A one-line error unless `loss` is one of `solvers.LOSSES`, robust ones with least
    squares alone."""
    if loss not in solvers.LOSSES:
        raise ValueError(f"loss must be one of {', '.join(solvers.LOSSES)} (got {loss!r})")
    if loss != "linear" and set(objectives) != {"least_squares"}:
        raise ValueError(
            f"loss {loss!r} needs the least_squares objective alone (got {', '.join(objectives)})"
        )


def comparable_numbers(
    exclude: Sequence[str] = (), repeats: bool = False
) -> tuple[published.PublishedNumber, ...]:
    """Every published number of a reproducible row that a fit takes, less the rows
    `exclude`: the numbers that repeat others (`PublishedNumber.repeats`) only with
    `repeats`, and never one that repeats an excluded row (it would hand the fit that row)."""
    return tuple(
        n
        for row in published.published_rows()
        if row.id not in exclude
        for n in row.numbers
        if n.fitted or (repeats and not set(n.repeats) & set(exclude))
    )


def paper_targets(exclude: Sequence[str] = ()) -> dict[str, float]:
    """The seven targets of docs/model.md §7 (less the rows `exclude`): observable -> value."""
    return {t.name: t.paper for t in TARGETS if t.row not in exclude}


def fit(
    model: FrogModel,
    spec: CalibrationSpec,
    reading: str = "decisions",
    objective: str = "minimax",
    targets: str = "paper",
    bound: bool = False,
    starts: int = 4,
    samples: int = 4096,
) -> Fit:
    """One fit of the spec: `reading`'s box (and the bound's, with `bound`), to the seven
    targets (`targets="paper"`) or every published number (`"all"`)."""
    if targets not in TARGET_SETS:
        raise ValueError(f"targets must be one of {', '.join(TARGET_SETS)} (got {targets!r})")
    entry = spec.readings[reading]
    kwargs = dict(
        reading="bound" if bound else reading,
        overrides=entry.overrides,
        starts=starts,
        objective=objective,
        samples=samples,
    )
    box = spec.bounds(reading, bound=bound)
    if targets == "paper":
        return fit_parameters(model, box, paper_targets(), **kwargs)
    return fit_parameters(model, box, numbers=comparable_numbers(), label="all", **kwargs)


def calibrate(
    model: FrogModel,
    spec: CalibrationSpec | None = None,
    starts: int = 4,
    objective: str | None = None,
    targets: str | None = None,
    samples: int = 4096,
) -> list[Fit]:
    """Fit every reading of the calibration spec (docs/model.md §7), by `objective` to
    `targets` (defaults: the spec's shipped ones)."""
    spec = spec or read_spec()
    objective = objective or spec.shipped.objective
    targets = targets or spec.shipped.targets
    return [
        fit(model, spec, r, objective, targets, starts=starts, samples=samples)
        for r in spec.readings
    ]


def calibration_fits(
    model: FrogModel, spec: CalibrationSpec | None = None, starts: int = 4, samples: int = 4096
) -> dict[str, Fit]:
    """Both objectives to the seven targets over the calibration box, docs/model.md's
    decisions. Returns {objective: Fit}."""
    spec = spec or read_spec()
    return {o: fit(model, spec, "decisions", o, starts=starts, samples=samples) for o in OBJECTIVES}


def calibration_bound(
    model: FrogModel, spec: CalibrationSpec | None = None, starts: int = 4, samples: int = 4096
) -> dict[str, Fit]:
    """The bound of docs/model.md §7: the least-squares optimum and the smallest worst-case
    residual of the seven targets over the plausible box (`parameters` and
    `bound_parameters` of the spec), docs/model.md's decisions. Returns {objective: Fit}."""
    spec = spec or read_spec()
    return {
        o: fit(model, spec, "decisions", o, bound=True, starts=starts, samples=samples)
        for o in OBJECTIVES
    }


def config_differences(model: FrogModel, fit: Fit, rel: float = 1e-3) -> dict[str, tuple]:
    """The fitted parameters whose value in `model`'s configuration differs from `fit`'s by
    more than `rel`: key -> (configured, fitted)."""
    out = {}
    for key, fitted in fit.parameters.items():
        section, name = key.split(".")
        configured = getattr(getattr(model.config, section), name)
        if abs(configured - fitted) > rel * abs(fitted):
            out[key] = (configured, fitted)
    return out


def parameters_on_bounds(
    model: FrogModel, spec: CalibrationSpec | None = None, tolerance: float = 1e-4
) -> dict[str, str]:
    """The calibrated parameters of `model` that sit on a bound of the spec's box
    (within `tolerance` of the box width): key -> "low" | "high"."""
    out = {}
    for key, (low, high) in (spec or read_spec()).bounds().items():
        section, name = key.split(".")
        unit = (getattr(getattr(model.config, section), name) - low) / (high - low)
        if unit < tolerance or unit > 1 - tolerance:
            out[key] = "low" if unit < 0.5 else "high"
    return out
