"""The stroke box of `frogswim biology` as an exhaustive grid, and its optimum polished
(docs/biology.md, Method): shared by the single-objective scan (`biology`) and inverse
optimal control (`ioc`). Strokes are (trans m/s, rot rad/s, phase), phase over [-0.5, 0.5],
the env's action box."""

from __future__ import annotations

import numpy as np

from ..model import FrogModel

GRID = (33, 33, 21)  # steps of trans, rot and phase
PHASE_RANGE = 0.5
FIELDS = (
    "peak_velocity",
    "glide_velocity",
    "distance",
    "efficiency",
    "joint_work",
    "peak_joint_power",
    "peak_thrust",
)


def stroke_fields(model: FrogModel, trans, rot, phase, v0=0.0) -> dict[str, np.ndarray]:
    """The summaries the objectives and features read (broadcast shapes), for strokes that
    start at body speed v0 (m/s)."""
    res = model.simulate(trans, rot, phase, v0, series=False, work=True)
    return {name: np.asarray(res[name]) for name in FIELDS}


def check_grid(grid) -> tuple[int, int, int]:
    if len(grid) != 3 or min(grid) < 2:
        raise ValueError(f"grid must be 3 step counts >= 2 (trans, rot, phase) (got {tuple(grid)})")
    return tuple(int(n) for n in grid)


def stroke_grid(model: FrogModel, grid=GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """trans x rot x phase (indexing ij), each axis from 0 (or -0.5) to its maximum."""
    s = model.config.stroke
    return np.meshgrid(
        np.linspace(0.0, s.max_translational_velocity, grid[0]),
        np.linspace(0.0, s.max_rotational_velocity, grid[1]),
        np.linspace(-PHASE_RANGE, PHASE_RANGE, grid[2]),
        indexing="ij",
    )


def grid_steps(model: FrogModel, grid=GRID) -> np.ndarray:
    """The grid's step along trans, rot and phase (as `stroke_grid` spaces them)."""
    s = model.config.stroke
    axes = [
        np.linspace(low, high, n)
        for (low, high), n in zip(
            [
                (0.0, s.max_translational_velocity),
                (0.0, s.max_rotational_velocity),
                (-PHASE_RANGE, PHASE_RANGE),
            ],
            grid,
            strict=True,
        )
    ]
    return np.array([axis[1] - axis[0] for axis in axes])


def best_index(values: np.ndarray, phase: np.ndarray) -> int:
    """Flat index of the largest value; among ties (within 1e-12) the phase nearest 0, so
    that a stroke whose value does not depend on the phase (no rotation, or no stroke at all)
    is reported at the paper's phase."""
    values, phase = values.ravel(), np.broadcast_to(phase, values.shape).ravel()
    top = values.max()
    tied = np.flatnonzero(values >= top - 1e-12 * max(1.0, abs(top)))
    return int(tied[np.argmin(np.abs(phase[tied]))])


def refine(model: FrogModel, value, start: np.ndarray, start_value: float, steps: np.ndarray):
    """One grid optimum polished by Nelder-Mead (scipy, within the stroke box, in units of a
    grid step, to 1 % of a step): (stroke, value); `value(fields)` is the objective of
    `stroke_fields`. The grid stroke stays if nothing beats it, so a value flat in the phase
    keeps the grid's phase. (`polish` does many at once, faster, to the same tolerance in
    value; the scan keeps this one.)"""
    from scipy.optimize import minimize

    s = model.config.stroke
    high = np.array([s.max_translational_velocity, s.max_rotational_velocity, PHASE_RANGE])
    low = np.array([0.0, 0.0, -PHASE_RANGE])

    def loss(u):
        return -float(value(stroke_fields(model, *(u * steps)))[()])

    simplex = [start / steps]
    for k in range(3):  # one grid step along each axis, inwards at an upper bound
        step = np.where(np.arange(3) == k, 1.0, 0.0)
        simplex.append(simplex[0] + step if start[k] + steps[k] <= high[k] else simplex[0] - step)
    sol = minimize(
        loss,
        simplex[0],
        method="Nelder-Mead",
        bounds=list(zip(low / steps, high / steps, strict=True)),
        options={
            "initial_simplex": np.array(simplex),
            "xatol": 0.01,
            "fatol": 1e-9 * max(1.0, abs(start_value)),
            "maxfev": 400,
        },
    )
    if -sol.fun > start_value:
        return np.asarray(sol.x) * steps, float(-sol.fun)
    return start, start_value


# The 26 neighbours of a point on a 3 x 3 x 3 stencil (the compass search's moves).
NEIGHBOURS = (
    np.array([d for d in np.ndindex(3, 3, 3) if d != (1, 1, 1)], dtype=float).reshape(-1, 3) - 1.0
)
FINEST = 1 / 128  # the compass search stops at this fraction of a grid step


def polish(model: FrogModel, values, starts, steps: np.ndarray, v0: float = 0.0):
    """Grid optima polished on the model, all at once: a compass search (Kolda, Lewis &
    Torczon 2003, SIAM Rev. 45:385) from each of `starts` (P, 3) within the stroke box. Each
    iteration simulates the 26 neighbours of every unfinished point at its spacing (first one
    grid step) in one batched call; a point moves to its best neighbour where that beats it,
    otherwise halves its spacing, down to `FINEST` of a step. `values(fields)` maps
    `stroke_fields` of shape (P, n) to each point's objective (P, n). A start that nothing
    beats stays, so a value flat in the phase keeps the grid's phase. Returns (strokes (P, 3),
    values (P,))."""
    s = model.config.stroke
    low = np.array([0.0, 0.0, -PHASE_RANGE])
    high = np.array([s.max_translational_velocity, s.max_rotational_velocity, PHASE_RANGE])
    x = np.array(starts, dtype=float).reshape(-1, 3)
    best = np.asarray(values(stroke_fields(model, *x.T[:, :, None], v0)), dtype=float)[:, 0]
    spacing = np.ones(len(x))
    while True:
        todo = np.flatnonzero(spacing >= FINEST)
        if not todo.size:
            return x, best
        trial = np.clip(
            x[todo, None] + NEIGHBOURS[None] * (spacing[todo, None, None] * steps), low, high
        )
        fields = stroke_fields(model, trial[..., 0], trial[..., 1], trial[..., 2], v0)
        every = np.full((len(x), len(NEIGHBOURS)), -np.inf)
        every[todo] = _rows(values, fields, todo, len(x))
        j = np.argmax(every[todo], axis=1)
        top = every[todo, j]
        better = top > best[todo] + 1e-12 * np.maximum(1.0, np.abs(best[todo]))
        moved = todo[better]
        x[moved], best[moved] = trial[better, j[better]], top[better]
        spacing[todo[~better]] /= 2


def _rows(values, fields: dict, todo: np.ndarray, n: int) -> np.ndarray:
    """`values` of the trial points of the unfinished starts `todo`: the fields are padded
    back to all n starts (rows of finished ones repeat the first), so that `values` always
    sees one row per start."""
    where = np.zeros(n, dtype=int)
    where[todo] = np.arange(len(todo))
    full = {k: v[where] for k, v in fields.items()}
    return np.asarray(values(full), dtype=float)[todo]


def check_finite(data, where: str = "result") -> None:
    """Every number in `data` (nested dicts and lists) is finite, or a ValueError names it."""
    if isinstance(data, dict):
        for key, value in data.items():
            check_finite(value, f"{where}.{key}")
    elif isinstance(data, (list, tuple)):
        for k, value in enumerate(data):
            check_finite(value, f"{where}[{k}]")
    elif isinstance(data, float) and not np.isfinite(data):
        raise ValueError(f"{where} is not finite ({data}): the model gave no usable stroke")
