"""Many parameter vectors through one function: `simulate_many` runs the same strokes under
each row of a matrix of config values. Calibration's objective, its Jacobians, the Sobol
stage of minimax and the paper's C_D test all evaluate the model this way."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from ..config import physical_keys
from ..model import WORK_FIELDS, FrogModel

# Strokes a call while the model is built per parameter vector: small calls run on the
# serial ahead-of-time kernel, whose time a shared, loaded machine does not stretch as it
# does the threaded kernel's (which waits for its slowest thread): 13 x faster for the 89
# strokes of a fit's map on two busy cores.
CHUNK = 32


def with_values(model: FrogModel, keys: Sequence[str], x) -> FrogModel:
    """`model` with the dotted config keys `keys` set to `x`: the model `with_overrides`
    would build (the same validated configuration), made without re-reading it."""
    config, sections = model.config, {}
    for key, value in zip(keys, x, strict=True):
        section, name = key.split(".")
        sections.setdefault(section, {})[name] = float(value)
    return FrogModel(
        dataclasses.replace(
            config,
            **{s: dataclasses.replace(getattr(config, s), **v) for s, v in sections.items()},
        )
    )


def _check_range(model: FrogModel, trans: np.ndarray, rot: np.ndarray) -> None:
    limits = model.operating_range()
    for name, values in (("trans", trans), ("rot", rot)):
        low, high = limits[name]
        if values.min() < low or values.max() > high:
            raise ValueError(
                f"{name}={values.max():g} lies outside the operating range [{low:.4g}, "
                f"{high:.4g}] at stroke.duration={model.config.stroke.duration:g} s "
                f"(docs/numerics.md §8): narrow the box of the parameters"
            )


def _longest_stroke(model: FrogModel, keys: list[str], X: np.ndarray) -> FrogModel:
    """The model of X's longest stroke: at a fixed step count the operating range narrows as
    the stroke lengthens (docs/numerics.md §8), so it is the one to check."""
    if "stroke.duration" not in keys:
        return with_values(model, keys, X[0]) if keys else model
    return with_values(model, keys, X[np.argmax(X[:, keys.index("stroke.duration")])])


def simulate_many(
    model: FrogModel,
    keys: Sequence[str],
    X,
    trans: np.ndarray,
    rot: np.ndarray,
    phase: np.ndarray,
    fields: Sequence[str],
    work: bool = False,
) -> dict[str, np.ndarray]:
    """The strokes (trans, rot, phase; 1-D, from rest) under each row of X (N, len(keys)):
    field -> (N, strokes). A row whose ankle path leaves the leg's reach, where the work (or,
    under `readings.velocity_reference: body`, the velocity) is undefined, is NaN in the
    fields that need the leg (every field under the body-velocity reading)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    trans, rot, phase = (np.ascontiguousarray(a, dtype=float) for a in (trans, rot, phase))
    zeros = np.zeros_like(trans)
    out = {f: np.full((len(X), len(trans)), np.nan) for f in fields}
    keys = list(keys)
    _check_range(_longest_stroke(model, keys, X), trans, rot)
    if keys and set(keys) <= set(physical_keys()):
        _rows_in_one_batch(model, keys, X, trans, rot, phase, out, work)
        return out
    for i, x in enumerate(X):
        m = with_values(model, keys, x) if keys else model
        if "numerics.steps" in keys:
            _check_range(m, trans, rot)
        body = m.config.readings.velocity_reference == "body"
        reach = not (work or body) or bool(np.all(m.leg_extension(trans) < 1.0))
        if body and not reach:
            continue
        for a in range(0, len(trans), CHUNK):
            part = slice(a, a + CHUNK)
            res = m.simulate_batch(
                trans[part], rot[part], phase[part], zeros[part], work=work and reach
            )
            for f in fields:
                if res.with_work or f not in WORK_FIELDS:
                    out[f][i, part] = res[f]
    return out


def _rows_in_one_batch(model, keys, X, trans, rot, phase, out, work) -> None:
    """`simulate_many` where every key is physical: the rows' strokes as one batch, each
    stroke with its row's parameters (`simulate(..., params=...)`), in at most two compiled
    calls (the rows whose every stroke is in the leg's reach, and, without work, the rest)."""
    rows, n = X.shape[0], len(trans)
    values = {key: np.repeat(X[:, j], n) for j, key in enumerate(keys)}
    tiled = [np.tile(a, rows) for a in (trans, rot, phase)]
    reach = (model.leg_extension(tiled[0], model.stroke_parameters(values)) < 1.0).reshape(rows, n)
    in_reach = reach.all(axis=1)
    groups = [(in_reach, work)]
    if model.config.readings.velocity_reference != "body":  # a body point's needs the leg
        groups.append((~in_reach, False))
    for chosen, with_work in groups:
        if not chosen.any():
            continue
        strokes = np.repeat(chosen, n)
        params = model.stroke_parameters({k: v[strokes] for k, v in values.items()})
        start = np.zeros(int(strokes.sum()))
        res = model.simulate_batch(
            *(a[strokes] for a in tiled), start, work=with_work, params=params
        )
        for f in out:
            if res.with_work or f not in WORK_FIELDS:
                out[f][chosen] = np.asarray(res[f]).reshape(-1, n)
