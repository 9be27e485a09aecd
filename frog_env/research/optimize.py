"""Optimal strokes: a batched trust-region Newton method on the compiled model, against the
exhaustive grid.

`maximize(objective, low, high)` finds the maximum of a smooth function of a few bounded
variables whose evaluation is batched: `objective` takes points (n, d) and returns their
values (n,), one compiled call for all of them (a stroke's reward through
`frog_env.load_model`, or a constant-stroke episode's return through the env). The search:
1. a coarse grid over the box (`grid` points a side), of which the best `starts` local maxima
   are the starts;
2. from all starts at once, trust-region Newton steps in the box scaled to [0, 1]^d: the
   gradient and Hessian of each start from central differences on a stencil of
   1 + 2d + 2d(d - 1) points around it (all starts' points and stencils in one call of
   `objective`),
   the step maximising the quadratic model within the trust radius, with the coordinates
   held on a bound where the gradient points out of the box; a step is kept where the
   objective rises by at least a twentieth of the model's prediction.
The derivatives are those of the compiled kernel itself (its results are smooth in the
stroke to round-off, 1e-13); tests/test_torch_tools.py holds them to the torch twin's
autograd gradients. docs/torch_model.md says why this route, not the twin, serves
`frogswim optimize` and `frogswim evaluate`.

    found = maximize(objective, low, high)      # found["x"], found["value"], found["trace"]
    best = episode_optimum(gym.make("FrogSwim-v0", reward="efficiency").unwrapped)
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from typing import Any

import numpy as np

PHASE_RANGE = 0.5  # FrogSwim-v0's action box: the phase in [-0.5, 0.5] of the stroke
STEP = 1e-3  # central-difference step, as a fraction of each variable's range
MAX_ITERATIONS = 40
RADIUS = 0.1  # first trust radius, in the box scaled to [0, 1]
ACCEPT = 0.05  # a step is kept where the rise is >= this fraction of the predicted rise
TOLERANCE = 1e-13  # relative: a start stops where the model predicts no larger rise
# Points a side of the starts' grid. The power-capped speed is a ridge with a kink along the
# cap, where Newton stops at the first point of it a start reaches: from a 9-point grid's
# maxima that point lay below 0.999 of the exhaustive grid's best at the shipped fit
# (tests/test_torch_tools.py), and the finer grid's few thousand strokes cost ~0.1 s.
COARSE_GRID = 17
SMALLEST_RADIUS = 1e-7  # or where its trust radius shrinks below this (at a kink, steps fail)


def check_starts(starts: int) -> int:
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1:
        raise ValueError(f"starts must be an integer >= 1 (got {starts!r})")
    return int(starts)


def grid_points(low, high, grid) -> tuple[np.ndarray, tuple[int, ...]]:
    """The points (n, d) of an even grid over the box, `grid` points a side (an int, or one
    per variable), with the grid's shape."""
    sizes = tuple(np.broadcast_to(grid, len(low)).tolist())
    axes = [np.linspace(lo, hi, k) for lo, hi, k in zip(low, high, sizes, strict=True)]
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], -1), sizes


def grid_maximum(objective: Callable, low, high, grid=(33, 33, 21)) -> dict[str, Any]:
    """The best point of an even grid over the box, in one call of `objective`."""
    start = time.perf_counter()
    points, sizes = grid_points(low, high, grid)
    values = np.asarray(objective(points), dtype=float)
    best = int(np.argmax(values))
    return {
        "x": points[best],
        "value": float(values[best]),
        "evaluations": int(values.size),
        "grid": list(sizes),
        "seconds": time.perf_counter() - start,
    }


def _local_maxima(values: np.ndarray) -> np.ndarray:
    """Where a grid's value is no lower than any of its neighbours' (diagonals included;
    the grid's edge repeated outwards)."""
    padded = np.pad(values, 1, mode="edge")
    peak = np.ones(values.shape, dtype=bool)
    for offset in itertools.product((0, 1, 2), repeat=values.ndim):
        neighbour = padded[
            tuple(slice(o, o + n) for o, n in zip(offset, values.shape, strict=True))
        ]
        peak &= values >= neighbour
    return peak


def _stencil(d: int, step: float) -> np.ndarray:
    """Offsets (m, d): the centre, +-step along each axis, and the four corners (+-, +-)
    of each pair of axes."""
    eye = np.eye(d)
    rows = [np.zeros(d)] + [sign * step * eye[i] for i in range(d) for sign in (1, -1)]
    for i, j in itertools.combinations(range(d), 2):
        rows += [step * (si * eye[i] + sj * eye[j]) for si in (1, -1) for sj in (1, -1)]
    return np.array(rows)


def _derivatives(values: np.ndarray, d: int, step: float):
    """(value, gradient (k, d), Hessian (k, d, d)) from the stencil's values (k, m)."""
    f0 = values[:, 0]
    plus, minus = values[:, 1 : 2 * d + 1 : 2], values[:, 2 : 2 * d + 1 : 2]
    gradient = (plus - minus) / (2.0 * step)
    hessian = np.zeros((len(f0), d, d))
    hessian[:, range(d), range(d)] = (plus - 2.0 * f0[:, None] + minus) / step**2
    corners = values[:, 2 * d + 1 :].reshape(len(f0), -1, 4)
    for pair, (i, j) in enumerate(itertools.combinations(range(d), 2)):
        pp, pm, mp, mm = corners[:, pair].T
        hessian[:, i, j] = hessian[:, j, i] = (pp - pm - mp + mm) / (4.0 * step**2)
    return f0, gradient, hessian


def _trust_region_steps(gradient, hessian, radius, held):
    """Steps (k, d) maximising g.s + s.H.s / 2 within |s| <= radius, with the `held`
    coordinates (k, d) fixed: the Newton step where it fits and the model curves down,
    else the boundary step s(lam) = -(H - lam I)^-1 g, lam found by bisection."""
    k, d = gradient.shape
    g = np.where(held, 0.0, gradient)
    # Minimise -(model): B = -H, restricted to the free coordinates (held ones decouple).
    free = ~held
    b = -hessian * (free[:, :, None] & free[:, None, :])
    b[held] = 0.0
    b[np.broadcast_to(np.eye(d, dtype=bool), (k, d, d)) & held[:, :, None]] = 1.0
    eigenvalues, vectors = np.linalg.eigh(b)
    along = np.einsum("kji,kj->ki", vectors, g)  # g in the eigenbasis

    def step(lam):
        return np.einsum("kij,kj->ki", vectors, along / (eigenvalues + lam[:, None]))

    floor = np.maximum(0.0, -eigenvalues[:, 0])  # B + lam I positive definite above it
    newton_ok = eigenvalues[:, 0] > 0.0
    lam = np.where(newton_ok, 0.0, floor + 1e-12 * (1.0 + floor))
    s = step(lam)
    too_long = np.linalg.norm(s, axis=1) > radius
    lo, hi = lam.copy(), lam.copy() + 1.0
    while np.any(too_long & (np.linalg.norm(step(hi), axis=1) > radius)):
        hi = np.where(np.linalg.norm(step(hi), axis=1) > radius, 2.0 * hi + 1.0, hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        long = np.linalg.norm(step(mid), axis=1) > radius
        lo, hi = np.where(long, mid, lo), np.where(long, hi, mid)
    return np.where(too_long[:, None], step(hi), s)


def _predicted_rise(gradient, hessian, s):
    return np.einsum("ki,ki->k", gradient, s) + 0.5 * np.einsum("ki,kij,kj->k", s, hessian, s)


def maximize(
    objective: Callable,
    low,
    high,
    starts: int = 8,
    grid: int = COARSE_GRID,
    progress: Callable[[int, float], None] | None = None,
    initial=None,
) -> dict[str, Any]:
    """The maximum of `objective` over the box [low, high] (see the module doc). Returns the
    best point evaluated, `x` (where the Newton steps end, or a point of a stencil around
    them that is higher still), its `value`, the `evaluations` (points simulated), `iterations`,
    `starts` used, `seconds`, and `trace`: (seconds, evaluations, best value so far) after
    each call. `progress(iteration, best)` is called after each Newton iteration.
    `initial` (k, d): start from these points instead of a grid's maxima (for many
    variables, where no grid is affordable)."""
    starts = check_starts(starts)
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    span, d = high - low, len(low)
    clock = time.perf_counter()
    trace: list[tuple[float, int, float]] = []
    best = {"value": -np.inf}  # the best point evaluated (a stencil's may beat its centre)

    def evaluate(unit_points):
        values = np.asarray(objective(low + span * unit_points), dtype=float)
        if not np.isfinite(values).all():
            raise ValueError("the objective is not finite at some point of the box")
        i = int(np.argmax(values))
        if values[i] > best["value"]:
            best.update(value=float(values[i]), u=unit_points[i].copy())
        evaluations = (trace[-1][1] if trace else 0) + len(values)
        trace.append((time.perf_counter() - clock, evaluations, best["value"]))
        return values

    # 1. Starts: the best local maxima of a coarse grid (a point no lower than its neighbours).
    if initial is None:
        unit_grid, sizes = grid_points(np.zeros(d), np.ones(d), grid)
        coarse = evaluate(unit_grid)
        peaks = np.flatnonzero(_local_maxima(coarse.reshape(sizes)))
        chosen = peaks[np.argsort(-coarse[peaks], kind="stable")][:starts]
        u = unit_grid[chosen]
    else:
        u = np.clip((np.atleast_2d(initial) - low) / span, 0.0, 1.0)

    # 2. Trust-region Newton from every start at once.
    stencil = _stencil(d, STEP)

    def derivatives(points):
        """The value at each point, and the derivatives from the stencil around it (shifted
        inside the box where the point is within a step of a bound)."""
        centres = np.clip(points, STEP, 1.0 - STEP)
        around = (centres[:, None, :] + stencil).reshape(-1, d)
        values = evaluate(np.concatenate((points, around)))
        _, gradient, hessian = _derivatives(values[len(points) :].reshape(len(points), -1), d, STEP)
        return values[: len(points)], gradient, hessian

    f, g, h = derivatives(u)
    radius = np.full(len(u), RADIUS)
    active = np.ones(len(u), dtype=bool)
    iterations = 0
    for iterations in range(1, MAX_ITERATIONS + 1):
        index = np.flatnonzero(active)
        held = ((u <= 0.0) & (g < 0.0)) | ((u >= 1.0) & (g > 0.0))
        s = _trust_region_steps(g[index], h[index], radius[index], held[index])
        trial = np.clip(u[index] + s, 0.0, 1.0)
        s = trial - u[index]
        predicted = _predicted_rise(g[index], h[index], s)
        done = predicted <= TOLERANCE * np.maximum(np.abs(f[index]), 1e-300)
        active[index[done]] = False
        index, trial, s, predicted = index[~done], trial[~done], s[~done], predicted[~done]
        if not index.size:
            break
        f_new, g_new, h_new = derivatives(trial)
        rise = f_new - f[index]
        accepted = (rise >= ACCEPT * predicted) & (rise > 0.0)
        length = np.linalg.norm(s, axis=1)
        grow = accepted & (rise > 0.75 * predicted) & (length > 0.99 * radius[index])
        radius[index] = np.where(
            accepted,
            np.minimum(np.where(grow, 2.0, 1.0) * radius[index], 1.0),
            0.25 * np.minimum(length, radius[index]),
        )
        keep = index[accepted]
        u[keep], f[keep] = trial[accepted], f_new[accepted]
        g[keep], h[keep] = g_new[accepted], h_new[accepted]
        active[index[radius[index] < SMALLEST_RADIUS]] = False
        if progress is not None:
            progress(iterations, float(f.max()))
    return {
        "x": low + span * best["u"],
        "value": best["value"],
        "evaluations": trace[-1][1],
        "iterations": iterations,
        "starts": len(u),
        "seconds": time.perf_counter() - clock,
        "trace": trace,
    }


def stroke_names(env) -> tuple[str, ...]:
    """The variables of a FrogSwim-v0 env's constant stroke: trans, rot, phase (unless
    fixed) and glide (with the glide action)."""
    names = ("trans", "rot") + (("phase",) if env.options.fixed_phase is None else ())
    return names + (("glide",) if env.options.glide_action else ())


def stroke_box(env) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of `stroke_names(env)` in physical units: the env's action box."""
    stroke, options = env.model.config.stroke, env.options
    low, high = [0.0, 0.0], [stroke.max_translational_velocity, stroke.max_rotational_velocity]
    if options.fixed_phase is None:
        low.append(-PHASE_RANGE)
        high.append(PHASE_RANGE)
    if options.glide_action:
        low.append(0.0)
        high.append(options.max_glide)
    return np.array(low), np.array(high)


def episode_objective(env) -> Callable:
    """Points (n, d) of `stroke_names(env)` -> the returns of whole episodes repeating each
    stroke: the env's own `episode_returns` (its rewards, glides and start speed)."""
    names = stroke_names(env)

    def objective(points):
        column = dict(zip(names, points.T, strict=True))
        phase = column.get("phase", 0.0)  # a fixed phase is the env's own
        return env.episode_returns(column["trans"], column["rot"], phase, column.get("glide"))

    return objective


def episode_optimum(
    env, starts: int = 8, grid=None, progress: Callable[[int, float], None] | None = None
) -> dict[str, Any]:
    """The best constant stroke of a FrogSwim-v0 env (`env.unwrapped`) by `maximize`: its
    `stroke` (physical units), `reward` (the episode's return), evaluations, seconds and
    trace; with `grid` (points per variable, e.g. (33, 33, 21)), also the grid's best
    (`grid_optimum`) and `ratio` = reward / the grid's (None unless the grid's is > 0)."""
    names, objective = stroke_names(env), episode_objective(env)
    low, high = stroke_box(env)
    found = maximize(objective, low, high, starts=starts, progress=progress)
    result = {
        "stroke": dict(zip(names, found["x"].tolist(), strict=True)),
        "reward": found["value"],
        **{k: found[k] for k in ("evaluations", "iterations", "starts", "seconds", "trace")},
    }
    if env.fixed_phase is not None:
        result["stroke"]["phase"] = env.fixed_phase
    if grid is not None:
        best = grid_maximum(objective, low, high, tuple(grid)[: len(names)])
        result["grid_optimum"] = {
            "stroke": dict(zip(names, best["x"].tolist(), strict=True)),
            **{k: best[k] for k in ("evaluations", "grid", "seconds")},
            "reward": best["value"],
        }
        reference = best["value"]
        result["ratio"] = result["reward"] / reference if reference > 0 else None
    return result


def optimum_text(r: dict[str, Any], heading: str) -> str:
    """`episode_optimum`'s result as the lines `frogswim optimize` prints."""

    def stroke(s):
        parts = [f"trans {s['trans']:.5f} m/s", f"rot {s['rot']:.4f} rad/s"]
        parts.append(f"phase {s['phase']:+.4f}" if "phase" in s else "")
        parts += [f"glide {s['glide']:.4f} s"] if "glide" in s else []
        return "  ".join(p for p in parts if p)

    lines = [
        heading,
        f"gradient optimum  {stroke(r['stroke'])}  reward {r['reward']:.6g}"
        f"  ({r['evaluations']} strokes, {r['starts']} starts, {r['iterations']} iterations, "
        f"{r['seconds']:.2f} s)",
    ]
    if "grid_optimum" in r:
        g = r["grid_optimum"]
        grid = "x".join(map(str, g["grid"]))
        lines.append(
            f"grid optimum      {stroke(g['stroke'])}  reward {g['reward']:.6g}"
            f"  ({grid} = {g['evaluations']} strokes, {g['seconds']:.2f} s)"
        )
        lines.append(
            f"ratio gradient / grid: {r['ratio']:.6f}"
            if r["ratio"] is not None
            else f"gradient - grid: {r['reward'] - g['reward']:+.6g} (the grid's best is <= 0)"
        )
    return "\n".join(lines)
