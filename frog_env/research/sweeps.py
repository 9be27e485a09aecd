"""The paper's performance space (docs/model.md §6): its named strokes, the sweep over V_t x W_r,
PLS shares and the C_D sensitivity study.

These sweeps are the project's scripted baseline strokes: they call `model.simulate`, which
is also what `FrogSwim-v0` steps, so the env and the sweep agree stroke by stroke.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_path
from ..model import SUMMARY_FIELDS, FrogModel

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


def pls_shares(table: dict[str, np.ndarray], output: str) -> dict[str, float]:
    """Share of the explained variance of `output` due to each input (docs/model.md §6): a PLS
    regression on the standardised inputs, beta_i^2 / sum beta^2 of its coefficients."""
    from sklearn.cross_decomposition import PLSRegression

    x = np.column_stack([table["peak_translational_velocity"], table["peak_rotational_velocity"]])
    y = np.asarray(table[output], dtype=float)
    x = (x - x.mean(0)) / x.std(0)
    y = (y - y.mean()) / y.std()
    beta = PLSRegression(n_components=1, scale=False).fit(x, y).coef_.ravel()
    share = beta**2 / np.sum(beta**2)
    return {"translational": float(share[0]), "rotational": float(share[1])}


def drag_coefficient_sensitivity(
    model: FrogModel, draws: int = 500, low: float = 1.1, high: float = 2.0, seed: int = 0
) -> dict[str, dict]:
    """The paper's sensitivity test (docs/model.md §6): the Fig. 5/6 strokes rerun with C_D drawn
    uniformly from [low, high], all else fixed; spread of net drag impulse and peak velocity."""
    rng = np.random.default_rng(seed)
    coefficients = rng.uniform(low, high, draws)
    names = list(PAPER_STROKES)
    impulse, peak = np.empty((draws, len(names))), np.empty((draws, len(names)))
    for i, cd in enumerate(coefficients):
        _, res = paper_strokes(
            model.with_overrides({"foot": {"drag_coefficient": float(cd)}}), work=False
        )
        impulse[i], peak[i] = res.impulse_drag, res.peak_velocity

    def spread(values):
        return {
            "mean": float(values.mean()),
            "sd": float(values.std(ddof=1)),
            "min": float(values.min()),
            "max": float(values.max()),
            "cv_pct": float(100 * values.std(ddof=1) / abs(values.mean()))
            if values.mean()
            else 0.0,
        }

    return {
        name: {"drag_impulse": spread(impulse[:, j]), "peak_velocity": spread(peak[:, j])}
        for j, name in enumerate(names)
    } | {"_draws": {"n": draws, "low": low, "high": high, "seed": seed}}
