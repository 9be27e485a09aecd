"""The model's value of every number the paper prints (`OBSERVABLES`, the names that
`frog_env/data/published.yaml` uses), for one model or for many parameter vectors at once.

All of them come from one batch of strokes from rest: the paper's four named strokes, the
four live frogs' mean strokes (docs/model.md §8) and the `map_n` x `map_n` map of
docs/model.md §6; the C_D study (row V12) reruns the named strokes at other foot drag
coefficients. `predict_batch` is the one function that evaluates many parameter vectors:
calibration's objective, its Jacobians and the Sobol stage of minimax all go through it.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Sequence

import numpy as np

from ..model import FrogModel
from .batch import simulate_many
from .frogs import live_frogs
from .sweeps import (
    CD_RANGE,
    DRAG_MEANINGS,
    PAPER_STROKES,
    drag_coefficient_quadrature,
    drag_coefficient_study,
    pls_coefficient_shares,
)

STROKES = tuple(PAPER_STROKES)
MAP_COLUMNS = (
    "peak_velocity",
    "glide_velocity",
    "deceleration_pct",
    "com_work",
    "joint_work",
    "efficiency",
)
WORK_COLUMNS = ("com_work", "joint_work", "efficiency")
LOCATED = ("efficiency", "deceleration_pct")  # maps whose maximum's place the paper names
FROG_FIELDS = {  # field -> (unit, scale from SI)
    "peak_thrust": ("N", 1.0),
    "peak_velocity": ("m/s", 1.0),
    "impulse_rotational": ("N ms", 1e3),
    "impulse_translational": ("N ms", 1e3),
}
SUMMARIES = (
    "peak_velocity",
    "glide_velocity",
    "deceleration_pct",
    "peak_thrust",
    "peak_negative_thrust",
    "peak_drag_thrust",
    "peak_added_mass_thrust",
    "peak_negative_drag_thrust",
    "peak_negative_added_mass_thrust",
    "peak_thrust_time_frac",
    "impulse_first_half",
    "impulse_second_half",
    "impulse_rotational",
    "impulse_translational",
)


def _observables() -> dict[str, str]:
    out = {}
    for s in STROKES:
        out |= {
            f"peak_velocity.{s}": "m/s",
            f"peak_velocity_pct_of_max.{s}": "%",
            f"glide_velocity_pct_of_max.{s}": "%",
            f"deceleration_pct.{s}": "%",
            f"peak_thrust.{s}": "N",
            f"negative_to_positive_thrust_pct.{s}": "%",
            f"positive_to_negative_thrust.{s}": "1",
            f"added_mass_to_drag_thrust.{s}": "1",
            f"added_mass_to_drag_peak_magnitude.{s}": "1",
            f"peak_thrust_time_frac.{s}": "1",
        }
    out["positive_then_negative_impulse_pct.map"] = "%"
    out |= {f"rotational_share_pct.{c}": "%" for c in MAP_COLUMNS}
    for c in LOCATED:
        out[f"max_location_translation_pct.{c}"] = "% of V_t,max"
        out[f"max_location_rotation_pct.{c}"] = "% of W_r,max"
    out |= {f"drag_coefficient_cv_pct.{m}": "%" for m in DRAG_MEANINGS}
    out |= {f"frogs.{f}": unit for f, (unit, _) in FROG_FIELDS.items()}
    return out


OBSERVABLES = _observables()  # name -> unit (frogs.*: one value per frog)


def needs(observables: Iterable[str]) -> tuple[bool, bool, bool]:
    """(the map, the leg's work, the C_D study): what `observables` need computed."""
    names = list(observables)
    work = any(n.split(".")[-1] in WORK_COLUMNS for n in names)
    on_map = work or any(
        n.startswith(("rotational_share", "max_location", "positive_then")) for n in names
    )
    return on_map, work, any(n.startswith("drag_coefficient_cv") for n in names)


def stroke_grid(model: FrogModel, map_n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(trans, rot, phase) of the batch: the named strokes, the frogs' mean strokes, then
    the map's strokes (V_t-major, `map_n` even steps from 0 to each maximum); phase 0 but
    the frogs'."""
    s = model.config.stroke
    return _stroke_grid(s.max_translational_velocity, s.max_rotational_velocity, map_n)


@functools.cache
def _frog_strokes() -> np.ndarray:
    return np.array([f.mean for f in live_frogs()])


@functools.lru_cache(maxsize=8)
def _stroke_grid(max_trans: float, max_rot: float, map_n: int):
    top = np.array([max_trans, max_rot])
    named = np.array([PAPER_STROKES[n] for n in STROKES]) * top
    frogs = _frog_strokes()
    trans, rot = np.meshgrid(
        np.linspace(0.0, top[0], map_n), np.linspace(0.0, top[1], map_n), indexing="ij"
    )
    grid = (
        np.concatenate([named[:, 0], frogs[:, 0], trans.ravel()]),
        np.concatenate([named[:, 1], frogs[:, 1], rot.ravel()]),
        np.concatenate([np.zeros(len(named)), frogs[:, 2], np.zeros(trans.size)]),
    )
    for a in grid:
        a.flags.writeable = False  # shared by every call
    return grid


def _refined(z: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The grid index of the maximum of each line z (N, n) at `index`, refined by the
    parabola through it and its two neighbours (the edge itself where it lies on one)."""
    n = z.shape[1]
    k = np.clip(index, 1, n - 2)
    rows = np.arange(len(z))
    left, mid, right = z[rows, k - 1], z[rows, k], z[rows, k + 1]
    curvature = left - 2.0 * mid + right
    with np.errstate(invalid="ignore", divide="ignore"):
        shift = np.where(curvature < 0, 0.5 * (left - right) / curvature, 0.0)
    inner = (index > 0) & (index < n - 1)
    return np.where(inner, k + np.clip(shift, -0.5, 0.5), index).astype(float)


def max_location_pct(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where each map z (N, n_trans, n_rot) peaks, as % of V_t,max and of W_r,max: the grid
    maximum, refined along each axis by a parabola through its neighbours."""
    n_t, n_r = z.shape[1:]
    i, j = np.unravel_index(np.argmax(z.reshape(len(z), -1), axis=1), (n_t, n_r))
    rows = np.arange(len(z))
    trans = _refined(z[rows, :, j], i) / (n_t - 1)
    rot = _refined(z[rows, i, :], j) / (n_r - 1)
    undefined = np.isnan(z).any(axis=(1, 2))
    return np.where(undefined, np.nan, 100.0 * trans), np.where(undefined, np.nan, 100.0 * rot)


def added_mass_to_drag_thrust(s):
    """Row V4's ratio as judged (docs/model.md §7): each thrust's largest positive value,
    from a stroke's (or batch's) summaries `s`."""
    return s["peak_added_mass_thrust"] / s["peak_drag_thrust"]


def added_mass_to_drag_peak_magnitude(s):
    """Row V4's ratio under docs/model.md §7's other reading: each thrust's largest
    excursion either way, max |T_amass| / max |T_drag|, from a stroke's (or batch's)
    summaries `s`."""
    return np.maximum(s["peak_added_mass_thrust"], s["peak_negative_added_mass_thrust"]) / (
        np.maximum(s["peak_drag_thrust"], s["peak_negative_drag_thrust"])
    )


# Observables of one named stroke j, from the batch's summaries s (N, strokes); "both" is
# the both-maximal stroke, where the peak and glide maps peak: both grow with both inputs
# (tests/test_paper.py).
_PER_STROKE = {
    "peak_velocity": lambda s, j, both: s["peak_velocity"][:, j],
    "peak_velocity_pct_of_max": lambda s, j, both: (
        100.0 * s["peak_velocity"][:, j] / s["peak_velocity"][:, both]
    ),
    "glide_velocity_pct_of_max": lambda s, j, both: (
        100.0 * s["glide_velocity"][:, j] / s["glide_velocity"][:, both]
    ),
    "deceleration_pct": lambda s, j, both: s["deceleration_pct"][:, j],
    "peak_thrust": lambda s, j, both: s["peak_thrust"][:, j],
    "negative_to_positive_thrust_pct": lambda s, j, both: (
        100.0 * s["peak_negative_thrust"][:, j] / s["peak_thrust"][:, j]
    ),
    "positive_to_negative_thrust": lambda s, j, both: (
        s["peak_thrust"][:, j] / s["peak_negative_thrust"][:, j]
    ),
    "added_mass_to_drag_thrust": lambda s, j, both: added_mass_to_drag_thrust(s)[:, j],
    "added_mass_to_drag_peak_magnitude": (
        lambda s, j, both: added_mass_to_drag_peak_magnitude(s)[:, j]
    ),
    "peak_thrust_time_frac": lambda s, j, both: s["peak_thrust_time_frac"][:, j],
}


# The summaries each per-stroke observable reads (the rest read the one of their name).
_READS = {
    "peak_velocity_pct_of_max": ("peak_velocity",),
    "glide_velocity_pct_of_max": ("glide_velocity",),
    "negative_to_positive_thrust_pct": ("peak_thrust", "peak_negative_thrust"),
    "positive_to_negative_thrust": ("peak_thrust", "peak_negative_thrust"),
    "added_mass_to_drag_thrust": ("peak_added_mass_thrust", "peak_drag_thrust"),
    "added_mass_to_drag_peak_magnitude": (
        "peak_added_mass_thrust",
        "peak_negative_added_mass_thrust",
        "peak_drag_thrust",
        "peak_negative_drag_thrust",
    ),
}


def _reads(name: str, field: str) -> bool:
    quantity, _, stroke = name.partition(".")
    if quantity == "frogs":
        return field == stroke
    return field in _READS.get(quantity, (quantity,))


def _from_summaries(s, grid, map_n: int, wanted) -> dict[str, np.ndarray]:
    """The observables `wanted` but the C_D study's, from the batch's summaries (N, strokes)."""
    k, f = len(STROKES), len(_frog_strokes())
    both = STROKES.index("both_maximal")
    out = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for name in wanted:
            quantity, _, stroke = name.partition(".")
            if quantity in _PER_STROKE:
                out[name] = _PER_STROKE[quantity](s, STROKES.index(stroke), both)
            elif quantity == "frogs":
                out[name] = FROG_FIELDS[stroke][1] * s[stroke][:, k : k + f]
    if not map_n:
        return out
    on_map = slice(k + f, None)
    moving = slice(k + f + 1, None)  # the map less its first stroke, without foot motion
    first, second = s["impulse_first_half"][:, moving], s["impulse_second_half"][:, moving]
    out["positive_then_negative_impulse_pct.map"] = np.where(
        np.isnan(first).any(axis=1), np.nan, 100.0 * np.mean((first > 0) & (second < 0), axis=1)
    )
    x = np.column_stack([grid[0][on_map], grid[1][on_map]])
    for column in MAP_COLUMNS:
        if column in s:
            shares = pls_coefficient_shares(x, s[column][:, on_map])
            out[f"rotational_share_pct.{column}"] = 100.0 * shares[:, 1]
    for column in LOCATED:
        if column in s:
            z = s[column][:, on_map].reshape(-1, map_n, map_n)
            trans, rot = max_location_pct(z)
            out[f"max_location_translation_pct.{column}"] = trans
            out[f"max_location_rotation_pct.{column}"] = rot
    return out


def predict_batch(
    model: FrogModel,
    keys: Sequence[str],
    X,
    observables: Iterable[str] = OBSERVABLES,
    map_n: int = 9,
    cd_nodes: int = 4,
) -> dict[str, np.ndarray]:
    """The observables at each row of X (N, len(keys)), the dotted config keys `keys` set
    over `model`: name -> (N,) (frogs.*: (N, frogs)). The map is `map_n` x `map_n`; the C_D
    study is the population coefficient of variation over C_D ~ U(1.1, 2.0) by `cd_nodes`-
    point Gauss-Legendre quadrature. Where a parameter vector puts the ankle path out of the
    leg's reach, the observables that need the leg are NaN."""
    observables = list(observables)
    unknown = [n for n in observables if n not in OBSERVABLES]
    if unknown:
        raise ValueError(f"no observable {unknown[0]!r} (frog_env.research.predictions)")
    X = np.atleast_2d(np.asarray(X, dtype=float))
    on_map, work, cd = needs(observables)
    map_n = map_n if on_map else 0
    grid = stroke_grid(model, map_n)
    fields = SUMMARIES + (WORK_COLUMNS if work else ())
    if not on_map:  # the named strokes' and frogs' observables name what they read
        fields = tuple(f for f in fields if any(_reads(n, f) for n in observables))
    summaries = simulate_many(model, keys, X, *grid, fields, work=work)
    out = _from_summaries(summaries, grid, map_n, observables)
    if cd:
        study = drag_coefficient_study(model, *drag_coefficient_quadrature(cd_nodes), keys, X)
        for meaning, entry in study.items():
            out[f"drag_coefficient_cv_pct.{meaning}"] = np.min(entry["cv_pct"], axis=1)
    return {n: out[n] for n in observables}


def predict(model: FrogModel, map_n: int = 33, draws: int = 500, seed: int = 0) -> dict:
    """Every observable of `model` as the validation table reports it: on the paper's
    33 x 33 map, and for row V12 the paper's own test, `draws` draws of C_D ~ U(1.1, 2.0)
    (seed `seed`). name -> float (frogs.*: an array, one value per frog)."""
    names = [n for n in OBSERVABLES if not n.startswith("drag_coefficient_cv")]
    values = predict_batch(model, [], np.zeros((1, 0)), names, map_n=map_n)
    out = {n: float(v[0]) if v.ndim == 1 else v[0] for n, v in values.items()}
    coefficients = np.random.default_rng(seed).uniform(*CD_RANGE, draws)
    for meaning, entry in drag_coefficient_study(model, coefficients).items():
        out[f"drag_coefficient_cv_pct.{meaning}"] = float(np.min(entry["cv_pct"]))
    return out
