"""The paper's performance space (docs/model.md §6): its named strokes, the sweep over V_t x W_r,
PLS shares and the C_D sensitivity study.

These sweeps are the project's scripted baseline strokes: they call `model.simulate`, which
is also what `FrogSwim-v0` steps, so the env and the sweep agree stroke by stroke.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..io import atomic_path
from ..model import SUMMARY_FIELDS, FrogModel
from .batch import simulate_many

# The paper's Fig. 5 and 6 strokes, as fractions of (V_t,max, W_r,max), phase 0, from rest.
PAPER_STROKES = {
    "pure_rotation": (0.0, 1.0),
    "half_both": (0.5, 0.5),
    "pure_translation": (1.0, 0.0),
    "both_maximal": (1.0, 1.0),
}

# One row a stroke: its inputs, then every summary of the model (units: SUMMARY_FIELDS).
SWEEP_COLUMNS = (
    "peak_translational_velocity",
    "peak_rotational_velocity",
    "phase",
    *SUMMARY_FIELDS,
)


def paper_strokes(model: FrogModel, work: bool = True, series: bool = False):
    """The Fig. 5/6 strokes simulated together; returns (names, result)."""
    s = model.config.stroke
    names = list(PAPER_STROKES)
    fractions = np.array([PAPER_STROKES[n] for n in names])
    res = model.simulate(
        fractions[:, 0] * s.max_translational_velocity,
        fractions[:, 1] * s.max_rotational_velocity,
        series=series,
        work=work,
    )
    return names, res


def sweep(model: FrogModel, n: int = 33, phases=(0.0,)) -> dict[str, np.ndarray]:
    """The paper's performance space: V_t and W_r each in n even steps from 0 to their
    maxima, for each phase, from rest (docs/model.md §6). Columns of `SWEEP_COLUMNS`, one row a
    stroke, ordered phase, then V_t, then W_r."""
    if n < 2:
        raise ValueError(f"n must be >= 2 grid steps (got {n})")
    s = model.config.stroke
    phase, trans, rot = np.meshgrid(
        np.asarray(phases, dtype=float),
        np.linspace(0.0, s.max_translational_velocity, n),
        np.linspace(0.0, s.max_rotational_velocity, n),
        indexing="ij",
    )
    res = model.simulate(trans.ravel(), rot.ravel(), phase.ravel(), series=False, work=True)
    out = {
        "peak_translational_velocity": trans.ravel(),
        "peak_rotational_velocity": rot.ravel(),
        "phase": phase.ravel(),
    }
    out.update({name: res[name] for name in SWEEP_COLUMNS[3:]})
    return out


def write_sweep_csv(path: str | Path, table: dict[str, np.ndarray]) -> None:
    columns = list(table)
    data = np.column_stack([table[c] for c in columns])
    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(columns), comments="", fmt="%.10g")


def pls_coefficient_shares(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Each input's share of the explained variance (docs/model.md §6): a one-component
    partial least squares regression of y (..., n) on the standardised inputs x (n, p),
    beta_i^2 / sum beta^2 of its coefficients. One PLS component's coefficients are
    proportional to X^T y, so the shares are those of the inputs' covariances with the
    output, batched over y's leading axes; NaN for a constant output."""
    x = np.asarray(x, dtype=float)
    z = (x - x.mean(axis=0)) / x.std(axis=0)
    y = np.asarray(y, dtype=float)
    c = (y - y.mean(axis=-1, keepdims=True)) @ z
    total = np.sum(c**2, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, c**2 / np.where(total > 0, total, 1.0), np.nan)


def pls_shares(table: dict[str, np.ndarray], output: str) -> dict[str, float]:
    """The translational and rotational shares of `output` over a sweep's strokes
    (`pls_coefficient_shares`)."""
    x = np.column_stack([table["peak_translational_velocity"], table["peak_rotational_velocity"]])
    share = pls_coefficient_shares(x, table[output])
    return {"translational": float(share[0]), "rotational": float(share[1])}


# What "net drag" of the paper's C_D test may mean (docs/model.md §9, row V12).
DRAG_MEANINGS = {
    "impulse_drag": "impulse of the feet's drag-based thrust (Eq. 1)",
    "impulse_body_drag": "impulse of the body's drag",
    "impulse_all_drag": "impulse of every drag force: the feet's drag-based thrust and the "
    "body's drag",
    "impulse_net": "net impulse of thrust and body drag (the body's momentum gain)",
    "peak_drag_thrust": "peak drag-based thrust",
    "peak_velocity": "peak stroke velocity",
}
CD_RANGE = (1.1, 2.0)  # the paper's foot C_D range (docs/model.md §6)
_STUDY_FIELDS = (
    "impulse_drag",
    "impulse_body_drag",
    "impulse_total",
    "peak_drag_thrust",
    "peak_velocity",
)


def drag_coefficient_study(
    model: FrogModel,
    coefficients,
    weights=None,
    keys: Sequence[str] = (),
    X=None,
) -> dict[str, dict[str, np.ndarray]]:
    """The named strokes rerun at each foot C_D of `coefficients`, all else fixed, under each
    row of X (the config keys `keys` set; default: `model` alone): for each meaning of
    `DRAG_MEANINGS`, the mean, s.d. and coefficient of variation (%) per parameter vector and
    stroke, (N, len(PAPER_STROKES)). A sample (s.d. with ddof 1), or with quadrature
    `weights` summing to 1 a population. One batch (`batch.simulate_many`) of every
    (vector, C_D) pair."""
    coefficients = np.asarray(coefficients, dtype=float)
    X = np.zeros((1, 0)) if X is None else np.atleast_2d(np.asarray(X, dtype=float))
    n, k = len(X), len(coefficients)
    pairs = np.column_stack([np.repeat(X, k, axis=0), np.tile(coefficients, n)])
    s = model.config.stroke
    fractions = np.array(list(PAPER_STROKES.values()))
    values = simulate_many(
        model,
        [*keys, "foot.drag_coefficient"],
        pairs,
        fractions[:, 0] * s.max_translational_velocity,
        fractions[:, 1] * s.max_rotational_velocity,
        np.zeros(len(fractions)),
        _STUDY_FIELDS,
    )
    v = {f: a.reshape(n, k, -1) for f, a in values.items()}
    meanings = {
        "impulse_drag": v["impulse_drag"],
        "impulse_body_drag": v["impulse_body_drag"],
        "impulse_all_drag": v["impulse_drag"] + v["impulse_body_drag"],
        "impulse_net": v["impulse_total"] + v["impulse_body_drag"],
        "peak_drag_thrust": v["peak_drag_thrust"],
        "peak_velocity": v["peak_velocity"],
    }
    out = {}
    for meaning, a in meanings.items():
        if weights is None:
            mean, sd = a.mean(axis=1), a.std(axis=1, ddof=1)
        else:
            w = np.asarray(weights, dtype=float)[None, :, None]
            mean = np.sum(w * a, axis=1)
            sd = np.sqrt(np.maximum(np.sum(w * (a - mean[:, None]) ** 2, axis=1), 0.0))
        with np.errstate(invalid="ignore", divide="ignore"):
            cv = 100.0 * sd / np.abs(mean)
        out[meaning] = {"mean": mean, "sd": sd, "cv_pct": cv, "min": a.min(1), "max": a.max(1)}
    return out


def drag_coefficient_quadrature(
    nodes: int = 6, low: float = CD_RANGE[0], high: float = CD_RANGE[1]
):
    """Gauss-Legendre nodes and weights (summing to 1) of the uniform law on [low, high]: the
    C_D study's population moments without sampling error, for fits."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    return low + (x + 1.0) * (high - low) / 2.0, w / 2.0


def drag_coefficient_sensitivity(
    model: FrogModel,
    draws: int = 500,
    low: float = CD_RANGE[0],
    high: float = CD_RANGE[1],
    seed: int = 0,
) -> dict[str, dict]:
    """The paper's sensitivity test (docs/model.md §6): the Fig. 5/6 strokes rerun with C_D
    drawn uniformly from [low, high], all else fixed, as one batched study: the spread of
    every candidate meaning of its "net drag" (`DRAG_MEANINGS`) per stroke."""
    coefficients = np.random.default_rng(seed).uniform(low, high, draws)
    study = drag_coefficient_study(model, coefficients)

    def spread(entry, j):
        return {
            "mean": float(entry["mean"][0, j]),
            "sd": float(entry["sd"][0, j]),
            "min": float(entry["min"][0, j]),
            "max": float(entry["max"][0, j]),
            "cv_pct": float(entry["cv_pct"][0, j]) if entry["mean"][0, j] else 0.0,
        }

    out = {
        name: {
            "drag_impulse": spread(study["impulse_drag"], j),
            "peak_velocity": spread(study["peak_velocity"], j),
            "meanings": {m: spread(study[m], j) for m in DRAG_MEANINGS},
        }
        for j, name in enumerate(PAPER_STROKES)
    }
    return out | {"_draws": {"n": draws, "low": low, "high": high, "seed": seed}}
