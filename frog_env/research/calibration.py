"""Calibration of the morphology the paper does not give to its published results
(docs/model.md §7, docs/calibration.md): the targets, the spec of bounds, least-squares and
minimax fits, and the bound's analysis (the scaling argument, the paper's two conflicts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ..config import ConfigError, load_config, read_yaml, shipped_configs
from ..model import FrogModel
from .sweeps import paper_strokes


@dataclass(frozen=True)
class Target:
    """A published result of the paper's sweep used for calibration (docs/model.md §7)."""

    name: str
    description: str
    paper: float
    unit: str


TARGETS = (
    Target(
        "peak_velocity_max",
        "peak stroke velocity, V_t = 0.8 m/s and W_r = 60 rad/s (map maximum)",
        1.2,
        "m/s",
    ),
    Target(
        "peak_velocity_rotation",
        "peak stroke velocity, pure rotation (V_t = 0, W_r = 60 rad/s)",
        0.54,
        "m/s",
    ),
    Target(
        "peak_velocity_translation",
        "peak stroke velocity, pure translation (V_t = 0.8 m/s, W_r = 0)",
        0.38,
        "m/s",
    ),
    Target(
        "peak_velocity_half_pct",
        "peak stroke velocity at 50 % of both maxima, % of the map maximum",
        35.0,
        "%",
    ),
    Target("deceleration_rotation", "percentage deceleration, pure rotation", 32.0, "%"),
    Target("deceleration_half", "percentage deceleration, 50 % of both maxima", 45.0, "%"),
    Target("deceleration_translation", "percentage deceleration, pure translation", 62.0, "%"),
)


def target_values(model: FrogModel) -> dict[str, float]:
    """The model's value of every `TARGETS` entry. The map maximum is taken at V_t,max and
    W_r,max, where the paper's map peaks (and the model's: its peak velocity grows with
    both inputs)."""
    names, res = paper_strokes(model, work=False)
    peak = dict(zip(names, res.peak_velocity.tolist(), strict=True))
    decel = dict(zip(names, res.deceleration_pct.tolist(), strict=True))
    return {
        "peak_velocity_max": peak["both_maximal"],
        "peak_velocity_rotation": peak["pure_rotation"],
        "peak_velocity_translation": peak["pure_translation"],
        "peak_velocity_half_pct": (
            100.0 * peak["half_both"] / peak["both_maximal"] if peak["both_maximal"] > 0 else 0.0
        ),
        "deceleration_rotation": decel["pure_rotation"],
        "deceleration_half": decel["half_both"],
        "deceleration_translation": decel["pure_translation"],
    }


def calibration_spec(path: str | Path | None = None) -> dict[str, Any]:
    """configs/calibration.yaml (or `path`), checked: `parameters` and `readings` mappings;
    in `parameters` and every other `*_parameters` group, each key a config key with
    `bounds: [low, high]`; each reading a valid config override."""
    path = path or shipped_configs()["calibration"]
    spec = read_yaml(path, "calibration spec")
    if spec is None:
        raise ConfigError(f"{path}: the calibration spec is empty")
    if not isinstance(spec, dict):
        raise ConfigError(f"{path}: a calibration spec is a mapping (got a {type(spec).__name__})")
    for section in ("parameters", "readings"):
        if not isinstance(spec.get(section), dict) or not spec[section]:
            raise ConfigError(
                f"{path}: {section} must be a non-empty mapping (got {spec.get(section)!r})"
            )
    defaults = load_config()
    for group in (g for g in spec if str(g).endswith("parameters")):
        if not isinstance(spec[group], dict):
            raise ConfigError(f"{path}: {group} must be a mapping (got {spec[group]!r})")
        for key, entry in spec[group].items():
            where = f"{path}: {group}.{key}"
            section, _, name = str(key).partition(".")
            if not hasattr(getattr(defaults, section, None), name):
                raise ConfigError(f"{where}: not a config key (section.name)")
            bounds = entry.get("bounds") if isinstance(entry, dict) else None
            if (
                not isinstance(bounds, list)
                or len(bounds) != 2
                or not all(
                    isinstance(b, (int, float)) and not isinstance(b, bool) and math.isfinite(b)
                    for b in bounds
                )
                or bounds[0] >= bounds[1]
            ):
                raise ConfigError(
                    f"{where}.bounds must be [low, high] with low < high (got {bounds!r})"
                )
    for reading, overrides in spec["readings"].items():
        try:
            load_config(overrides or {})
        except ConfigError as exc:
            raise ConfigError(f"{path}: readings.{reading}: {exc}") from None
    return spec


OBJECTIVES = ("least_squares", "minimax")


@dataclass
class Fit:
    """One calibration: the objective, parameters, targets and residuals."""

    reading: str
    parameters: dict[str, float]
    bounds: dict[str, tuple[float, float]]
    model_values: dict[str, float]
    overrides: dict[str, Any]
    cost: float
    evaluations: int
    on_bound: dict[str, str] = field(default_factory=dict)
    objective: str = "least_squares"

    def errors_pct(self, targets=TARGETS) -> dict[str, float]:
        return {t.name: 100.0 * (self.model_values[t.name] - t.paper) / t.paper for t in targets}

    @property
    def worst_pct(self) -> float:
        """The largest relative residual over the targets, %."""
        return max(abs(e) for e in self.errors_pct().values())

    def to_dict(self) -> dict[str, Any]:
        errors = self.errors_pct()
        return {
            "reading": self.reading,
            "objective": self.objective,
            "parameters": self.parameters,
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "on_bound": self.on_bound,
            "targets": [
                {
                    "name": t.name,
                    "description": t.description,
                    "unit": t.unit,
                    "paper": t.paper,
                    "model": self.model_values[t.name],
                    "error_pct": errors[t.name],
                }
                for t in TARGETS
            ],
            "cost": self.cost,
            "worst_pct": self.worst_pct,
            "evaluations": self.evaluations,
            "overrides": self.overrides,
        }


def with_parameters(model: FrogModel, overrides: dict, keys, x) -> FrogModel:
    """`model` with `overrides` and the dotted config keys `keys` set to the values `x`."""
    merged: dict[str, Any] = {k: dict(v) for k, v in overrides.items()}
    for key, value in zip(keys, x, strict=True):
        section, name = key.split(".")
        merged.setdefault(section, {})[name] = float(value)
    return model.with_overrides(merged)


def minimax_unit_box(
    residuals, dim: int, samples: int = 4096, starts: int = 4, seed: int = 0
) -> tuple[np.ndarray, float, int]:
    """Minimise max_i |r_i(x)| over the unit box [0, 1]^dim.

    The best `starts` of `samples` Sobol points seed SLSQP on the epigraph form
    min t s.t. -t <= r_i(x) <= t; returns (x, worst |r|, evaluations of `residuals`).
    """
    from scipy.optimize import approx_fprime, minimize
    from scipy.stats import qmc

    evaluations = 0
    cache: dict[bytes, np.ndarray] = {}

    def r(x):
        nonlocal evaluations
        key = np.asarray(x, dtype=float).tobytes()
        if key not in cache:
            evaluations += 1
            cache[key] = np.asarray(residuals(np.asarray(x, dtype=float)), dtype=float)
        return cache[key]

    points = qmc.Sobol(dim, seed=seed).random(samples)
    worst = np.array([np.max(np.abs(r(x))) for x in points])
    cache.clear()
    best_x, best_worst = points[np.argmin(worst)], float(np.min(worst))
    unit_t = np.zeros(dim + 1)
    unit_t[-1] = 1.0

    def epigraph(z):  # >= 0 where |r_i(x)| <= t
        res = r(z[:-1])
        return np.concatenate([z[-1] - res, z[-1] + res])

    def epigraph_jacobian(z):
        jac = approx_fprime(z[:-1], r, 1e-7)
        ones = np.ones((len(jac), 1))
        return np.vstack([np.hstack([-jac, ones]), np.hstack([jac, ones])])

    for i in np.argsort(worst)[:starts]:
        sol = minimize(
            lambda z: z[-1],
            np.append(points[i], worst[i]),
            jac=lambda z: unit_t,
            method="SLSQP",
            bounds=[(0.0, 1.0)] * dim + [(0.0, None)],
            constraints={"type": "ineq", "fun": epigraph, "jac": epigraph_jacobian},
            options={"maxiter": 200, "ftol": 1e-10},
        )
        x = np.clip(sol.x[:-1], 0.0, 1.0)
        value = float(np.max(np.abs(r(x))))
        if value < best_worst:
            best_x, best_worst = x, value
    return best_x, best_worst, evaluations


def fit_parameters(
    model: FrogModel,
    bounds: dict[str, tuple[float, float]],
    targets: dict[str, float],
    overrides: dict | None = None,
    reading: str = "decisions",
    starts: int = 4,
    seed: int = 0,
    objective: str = "least_squares",
    samples: int = 4096,
) -> Fit:
    """Fit the parameters in `bounds` to `targets` (name -> value of `TARGETS`) by their
    relative residuals: least squares (`scipy.optimize.least_squares`, cost 0.5 sum r^2,
    `starts` starting points) or minimax (`minimax_unit_box`: the smallest worst |r|)."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)} (got {objective!r})")
    overrides = overrides or {}
    keys = list(bounds)
    low, high = np.array([bounds[k][0] for k in keys]), np.array([bounds[k][1] for k in keys])
    for key, lo, hi in zip(keys, low, high, strict=True):
        if not lo < hi:
            raise ValueError(
                f"calibration bounds of {key} must be [low, high] with low < high "
                f"(got [{lo:g}, {hi:g}])"
            )
    names = list(targets)
    goal = np.array([targets[n] for n in names], dtype=float)
    for name, value in zip(names, goal, strict=True):
        if not np.isfinite(value) or value == 0:
            raise ValueError(
                f"calibration target {name} must be finite and non-zero "
                f"(relative residuals; got {value})"
            )
    evaluations = 0

    def residuals(unit_x):
        nonlocal evaluations
        evaluations += 1
        values = target_values(with_parameters(model, overrides, keys, low + unit_x * (high - low)))
        return np.array([values[n] for n in names]) / goal - 1.0

    if objective == "least_squares":
        rng = np.random.default_rng(seed)
        starting_points = [np.full(len(keys), 0.5)] + [
            rng.uniform(0.05, 0.95, len(keys)) for _ in range(starts - 1)
        ]
        best = None
        for x0 in starting_points:
            sol = least_squares(
                residuals, x0, bounds=(0.0, 1.0), xtol=1e-10, ftol=1e-10, gtol=1e-10
            )
            if best is None or sol.cost < best.cost:
                best = sol
        unit = best.x
    else:
        unit, _, _ = minimax_unit_box(
            residuals, len(keys), samples=samples, starts=starts, seed=seed
        )
    x = low + unit * (high - low)
    fitted = with_parameters(model, overrides, keys, x)
    values = target_values(fitted)
    bad = [n for n, v in values.items() if not np.isfinite(v)]
    if bad:
        raise ValueError(
            f"calibration ({objective}) ended at parameters where {bad[0]} is not "
            f"finite: {dict(zip(keys, x.tolist(), strict=True))}"
        )
    cost = 0.5 * float(np.sum((np.array([values[n] for n in names]) / goal - 1.0) ** 2))
    on_bound = {
        k: ("low" if u < 1e-4 else "high")
        for k, u in zip(keys, unit, strict=True)
        if u < 1e-4 or u > 1 - 1e-4
    }
    return Fit(
        reading=reading,
        parameters=dict(zip(keys, x.tolist(), strict=True)),
        bounds={k: (float(bounds[k][0]), float(bounds[k][1])) for k in keys},
        model_values=values,
        overrides=overrides,
        cost=cost,
        evaluations=evaluations,
        on_bound=on_bound,
        objective=objective,
    )


def spec_bounds(
    spec: dict[str, Any], section: str = "parameters"
) -> dict[str, tuple[float, float]]:
    """The bounds of one section of the calibration spec, key -> (low, high)."""
    return {k: tuple(v["bounds"]) for k, v in spec[section].items()}


def calibrate(
    model: FrogModel,
    spec: dict[str, Any] | None = None,
    starts: int = 4,
    objective: str | None = None,
) -> list[Fit]:
    """Fit every reading of the calibration spec to the paper's targets (docs/model.md §7), by
    `objective` (default: the spec's shipped one)."""
    spec = spec or calibration_spec()
    objective = objective or shipped_objective(spec)
    paper = {t.name: t.paper for t in TARGETS}
    base_bounds = spec_bounds(spec)
    fits = []
    for reading, overrides in spec["readings"].items():
        bounds = dict(base_bounds)
        if reading == "lateral":
            bounds.update(spec_bounds(spec, "lateral_parameters"))
        fits.append(
            fit_parameters(
                model, bounds, paper, overrides or {}, reading, starts=starts, objective=objective
            )
        )
    return fits


def calibration_fits(
    model: FrogModel, spec: dict[str, Any] | None = None, starts: int = 4, samples: int = 4096
) -> dict[str, Fit]:
    """Both objectives over the calibration box (the spec's `parameters`), docs/model.md's
    decisions. Returns {objective: Fit}."""
    bounds = spec_bounds(spec or calibration_spec())
    paper = {t.name: t.paper for t in TARGETS}
    return {
        objective: fit_parameters(
            model, bounds, paper, starts=starts, objective=objective, samples=samples
        )
        for objective in OBJECTIVES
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


def calibration_bound(
    model: FrogModel, spec: dict[str, Any] | None = None, starts: int = 4, samples: int = 4096
) -> dict[str, Fit]:
    """The bound of docs/model.md §7: the least-squares optimum and the smallest worst-case
    residual over the plausible box (`parameters` and `bound_parameters` of the spec),
    docs/model.md's decisions. Returns {objective: Fit}."""
    spec = spec or calibration_spec()
    bounds = spec_bounds(spec) | spec_bounds(spec, "bound_parameters")
    paper = {t.name: t.paper for t in TARGETS}
    return {
        objective: fit_parameters(
            model,
            bounds,
            paper,
            reading="bound",
            starts=starts,
            objective=objective,
            samples=samples,
        )
        for objective in OBJECTIVES
    }


def shipped_objective(spec: dict[str, Any] | None = None) -> str:
    """The objective whose fit `configs/xenopus.yaml` holds (the spec's `shipped` entry)."""
    objective = (spec or calibration_spec())["shipped"]["objective"]
    if objective not in OBJECTIVES:
        raise ValueError(
            f"calibration spec: shipped.objective must be one of "
            f"{', '.join(OBJECTIVES)} (got {objective!r})"
        )
    return objective


def parameters_on_bounds(
    model: FrogModel, spec: dict[str, Any] | None = None, tolerance: float = 1e-4
) -> dict[str, str]:
    """The calibrated parameters of `model` that sit on a bound of the spec's box
    (within `tolerance` of the box width): key -> "low" | "high"."""
    out = {}
    for key, (low, high) in spec_bounds(spec or calibration_spec()).items():
        section, name = key.split(".")
        unit = (getattr(getattr(model.config, section), name) - low) / (high - low)
        if unit < tolerance or unit > 1 - tolerance:
            out[key] = "low" if unit < 0.5 else "high"
    return out


# The half-amplitude target of docs/model.md §7: 35 % of the map maximum.
HALF_AMPLITUDE_PCT = 35.0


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
    paper_peak = next(t.paper for t in TARGETS if t.name == "peak_velocity_translation")
    paper_decel = next(t.paper for t in TARGETS if t.name == "deceleration_translation")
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
    half = target_values(model)["peak_velocity_half_pct"]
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
