"""Inverse optimal control of one power stroke (docs/biology.md, part 1): the weights of a
composite objective under which the frogs' strokes are optimal.

The objective is `weights @ features(stroke)`, the features oriented so that more is better
(costs enter negated) and scaled to [0, 1] over the stroke box, the weights on the simplex.
- Inner problem: the optimal stroke for given weights, the best stroke of the exhaustive
  grid (one matrix product for any number of weight vectors), polished by Nelder-Mead.
- Outer problem: the weights minimising a loss of the optimal stroke (the frogs' mean
  Mahalanobis distance), by scipy's differential evolution. The loss depends on the weights
  only through which grid stroke wins, so it is piecewise constant: a derivative-free,
  global method is what it needs.
- The weights that make a grid stroke optimal form a convex polytope (`weight_region`, by
  linear programming): its extent is what the data cannot tell apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import FrogModel
from .biology_grid import (
    GRID,
    check_grid,
    grid_steps,
    polish,
    stroke_fields,
    stroke_grid,
)

# name: (orientation, unit, meaning). Costs (-1) are minimised, benefits (+1) maximised.
FEATURES = {
    "peak_velocity": (+1, "m/s", "peak body velocity"),
    "glide_velocity": (+1, "m/s", "body velocity entering the glide"),
    "distance": (+1, "m", "distance over the stroke"),
    "efficiency": (+1, "1", "COM work / joint work"),
    "joint_work": (-1, "J", "muscle work, positive and negative"),
    "peak_joint_power": (-1, "W", "peak joint power"),
    "peak_thrust": (-1, "N", "peak thrust of the feet (muscle force)"),
    # Speed lost after the peak (surging), in m/s: the model's deceleration_pct divides by a
    # peak velocity that vanishes with the stroke, so it grows without bound there.
    "speed_loss": (-1, "m/s", "peak velocity - glide velocity (surging)"),
}
NAMES = tuple(FEATURES)
ORIENTATION = np.array([FEATURES[n][0] for n in NAMES], dtype=float)
PROBES = 20_000  # random weight vectors whose optima seed the reachable strokes
DE_OPTIONS = {"popsize": 10, "maxiter": 60, "mutation": (0.5, 1.0), "recombination": 0.7}
FINALISTS = 16  # members of DE's last population polished on the model
ROUNDS = 5  # DE reruns at most this often when the full grid finds a stroke the candidates miss
LP_TOLERANCE = 1e-12


def raw_feature(fields: dict, name: str) -> np.ndarray:
    """Feature `name` of `stroke_fields`, in its unit, before orientation and scaling."""
    if name == "speed_loss":
        return np.asarray(fields["peak_velocity"], float) - np.asarray(fields["glide_velocity"])
    return np.asarray(fields[name], dtype=float)


@dataclass(frozen=True)
class Normalisation:
    """The oriented features' range over a grid: feature k of a stroke is
    (orientation_k * raw_k - low_k) / span_k, in [0, 1] over that grid."""

    low: np.ndarray
    span: np.ndarray

    @classmethod
    def of(cls, fields: dict) -> Normalisation:
        oriented = ORIENTATION * np.stack([np.ravel(raw_feature(fields, n)) for n in NAMES], -1)
        low, high = oriented.min(axis=0), oriented.max(axis=0)
        if not np.all(high > low):
            flat = [n for n, lo, hi in zip(NAMES, low, high, strict=True) if not hi > lo]
            raise ValueError(f"features {', '.join(flat)} do not vary over the grid")
        return cls(low, high - low)

    def __call__(self, fields: dict) -> np.ndarray:
        """(..., K) normalised features of `stroke_fields` (broadcast shape ...)."""
        raw = np.stack([raw_feature(fields, n) for n in NAMES], axis=-1)
        return (ORIENTATION * raw - self.low) / self.span

    def record(self) -> dict:
        return {
            n: {"low": float(lo), "span": float(sp)}
            for n, lo, sp in zip(NAMES, self.low, self.span, strict=True)
        }


@dataclass
class FeatureGrid:
    """The grid's strokes (N, 3), their features (N, K) and where they came from. Rows are
    ordered by |phase| (stably), so that `np.argmax` picks, among strokes that tie because
    the phase does not matter (no rotation), the phase nearest 0."""

    model: FrogModel
    v0: float
    shape: tuple
    strokes: np.ndarray
    features: np.ndarray
    norm: Normalisation
    steps: np.ndarray
    candidates: set = field(default_factory=set)  # rows some weight vector makes optimal

    def optimal_rows(self, weights, rows=None, chunk: int = 2**22) -> np.ndarray:
        """Row of the best grid stroke for each weight vector (B, K), among `rows` (default:
        the whole grid): one matrix product per chunk."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        rows = np.arange(len(self.strokes)) if rows is None else np.asarray(rows)
        table = np.ascontiguousarray(self.features[rows].T)
        out = np.empty(len(weights), dtype=int)
        step = max(1, chunk // len(rows))
        for b in range(0, len(weights), step):
            out[b : b + step] = rows[np.argmax(_product(weights[b : b + step], table), axis=1)]
        return out

    def polish(self, weights) -> tuple[np.ndarray, np.ndarray]:
        """The optimal strokes on the model itself for weight vectors (P, K): each one's grid
        optimum polished by compass search within the box (`biology_grid.polish`, all at
        once); (strokes (P, 3), objective values (P,))."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))

        def values(fields):
            return np.einsum("pnk,pk->pn", self.norm(fields), weights)

        starts = self.strokes[self.optimal_rows(weights)]
        return polish(self.model, values, starts, self.steps, self.v0)


def _product(weights: np.ndarray, table: np.ndarray) -> np.ndarray:
    """weights @ table. Small products by einsum: BLAS threads contend on a few loaded cores
    and made DE's generations 10x slower there."""
    if weights.size * table.shape[1] < 2**24:
        return np.einsum("bk,kn->bn", weights, table)
    return weights @ table


def feature_grid(
    model: FrogModel, grid=GRID, v0: float = 0.0, norm: Normalisation | None = None
) -> FeatureGrid:
    """Every grid stroke from start speed v0, simulated once; features normalised over this
    grid, or by `norm` (another grid's, to keep an objective fixed while the body changes).
    """
    grid = check_grid(grid)
    trans, rot, phase = stroke_grid(model, grid)
    fields = stroke_fields(model, trans, rot, phase, v0)
    order = np.argsort(np.abs(phase.ravel()), kind="stable")
    strokes = np.stack([trans.ravel(), rot.ravel(), phase.ravel()], axis=1)[order]
    flat = {n: np.ravel(f)[order] for n, f in fields.items()}
    norm = Normalisation.of(flat) if norm is None else norm
    return FeatureGrid(model, float(v0), grid, strokes, norm(flat), norm, grid_steps(model, grid))


def probe_weights(count: int, seed: int) -> np.ndarray:
    """The simplex's vertices and edge midpoints, then Dirichlet(0.3) draws (seeded), which
    favour sparse weight vectors, where optima change most."""
    k = len(NAMES)
    eye = np.eye(k)
    edges = [(eye[i] + eye[j]) / 2 for i in range(k) for j in range(i + 1, k)]
    rng = np.random.default_rng(seed)
    return np.vstack([eye, *edges, rng.dirichlet(np.full(k, 0.3), max(0, count))])


def seed_candidates(
    grid: FeatureGrid, probes: int = PROBES, seed: int = 0
) -> dict[int, np.ndarray]:
    """The optimal rows of the probe weight vectors, each with the first probe that chose
    it; they become `grid.candidates`."""
    weights = probe_weights(probes, seed)
    rows = grid.optimal_rows(weights)
    unique, first = np.unique(rows, return_index=True)
    grid.candidates.update(int(r) for r in unique)
    return {int(r): weights[i] for r, i in zip(unique, first, strict=True)}


@dataclass(frozen=True)
class Fit:
    weights: np.ndarray  # (K,) on the simplex
    row: int  # the best grid stroke under them
    grid_loss: float  # its loss
    grid_best: float  # the least loss of a grid stroke that some weights make optimal
    stroke: np.ndarray  # (3,) the optimal stroke under `weights`, polished on the model
    loss: float  # the polished stroke's loss: the fit's value
    evaluations: int
    rounds: int


def fit_weights(grid: FeatureGrid, loss, seeds: dict, seed: int = 0, options=None) -> Fit:
    """`fit_many` of one loss."""
    return fit_many(grid, [loss], seeds, seed, options)[0]


def fit_many(grid: FeatureGrid, losses, seeds: dict, seed: int = 0, options=None) -> list[Fit]:
    """The outer problem for each of `losses`: the weights whose optimal stroke has the
    least `loss(strokes)` ((B, 3) -> (B,)), by `scipy.optimize.differential_evolution` over
    x in [0, 1]^K, weights = x / sum(x), one vectorised call per generation, on the grid's
    inner problem (`search_weights`). Then the inner problem is solved on the model itself
    (`FeatureGrid.polish`, every loss's finalists in one batch): the finalists are the
    `FINALISTS` best members of DE's last population and the centre of the weight region of
    its best grid stroke (`weight_region`); the fit is the finalist whose polished optimum
    has the least loss."""
    searches = [search_weights(grid, loss, seeds, seed, options) for loss in losses]
    strokes, _ = grid.polish(np.vstack([s[0] for s in searches]))
    fits, start = [], 0
    for loss, (finalists, on_grid, best_row, evaluations, rounds) in zip(
        losses, searches, strict=True
    ):
        mine = strokes[start : start + len(finalists)]
        start += len(finalists)
        values = np.asarray(loss(mine), dtype=float)
        j = int(np.argmin(values))
        row = int(grid.optimal_rows(finalists[j])[0])
        fits.append(
            Fit(
                finalists[j],
                row,
                float(on_grid[row]),
                float(on_grid[best_row]),
                mine[j],
                float(values[j]),
                evaluations,
                rounds,
            )
        )
    return fits


def search_weights(grid: FeatureGrid, loss, seeds: dict, seed: int = 0, options=None):
    """DE on the grid's inner problem: the best grid stroke among `grid.candidates` (strokes
    some weight vector makes optimal: a few thousand rows of the grid's tens of thousands).
    The last population is checked against the whole grid, and DE reruns, with the strokes
    the candidates missed, where one of them beats its best (at most `ROUNDS` times).
    `seeds` maps candidate rows to weights that make them optimal; those of the 10 best rows
    join the initial population, so that DE starts from the best candidate. Returns
    (finalists (F, K), the loss of every grid stroke, the best row, evaluations, rounds)."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    options = {**DE_OPTIONS, **(options or {})}
    k = len(NAMES)
    on_grid = np.asarray(loss(grid.strokes), dtype=float)
    evaluations = rounds = 0
    while True:
        rounds += 1
        rows = np.array(sorted(grid.candidates))

        def objective(x, rows=rows):
            total = x.sum(axis=0)
            chosen = grid.optimal_rows((x / np.where(total > 0, total, 1.0)).T, rows)
            return np.where(total > 0, on_grid[chosen], np.inf)

        ranked = rows[np.argsort(on_grid[rows], kind="stable")]
        best = [int(r) for r in ranked if int(r) in seeds][:10]
        init = qmc.LatinHypercube(d=k, seed=seed).random(options["popsize"] * k)
        init[: len(best)] = [seeds[r] / seeds[r].max() for r in best]
        res = differential_evolution(
            objective,
            [(0.0, 1.0)] * k,
            init=init,
            seed=seed,
            vectorized=True,
            updating="deferred",
            polish=False,
            **options_without_popsize(options),
        )
        evaluations += res.nfev
        population = np.vstack([res.x, res.population])
        population = population / population.sum(axis=1, keepdims=True)
        full = grid.optimal_rows(population)
        missed = set(int(r) for r in full) - grid.candidates
        for r in missed:
            seeds.setdefault(r, population[np.flatnonzero(full == r)[0]])
        grid.candidates.update(missed)
        # Rerun only where a stroke the candidates missed beats DE's best.
        if all(on_grid[r] >= res.fun for r in missed) or rounds == ROUNDS:
            break
    best_row = int(min(full, key=lambda r: (on_grid[r], r)))
    members = population[np.argsort(on_grid[full], kind="stable")[:FINALISTS]]
    finalists = np.vstack([weight_region(grid, best_row, ranges=False).centre, members])
    return finalists, on_grid, best_row, int(evaluations), rounds


def options_without_popsize(options: dict) -> dict:
    return {key: value for key, value in options.items() if key != "popsize"}


@dataclass(frozen=True)
class Region:
    """The weights under which grid row `row` is optimal: a polytope in the simplex. `centre`
    is its Chebyshev centre (the centre of the largest ball within it, in the simplex's
    plane; `radius` that ball's), a canonical choice among equivalent weights; `ranges`
    (K, 2) the least and largest value of each weight over it."""

    row: int
    centre: np.ndarray
    radius: float
    ranges: np.ndarray


def _plane_norms(a: np.ndarray) -> np.ndarray:
    """Norms of the rows of `a` projected onto the simplex's plane (sum of weights 0)."""
    return np.linalg.norm(a - a.mean(axis=1, keepdims=True), axis=1)


def weight_region(
    grid: FeatureGrid, row: int, ranges: bool = True, neighbours: int = 300
) -> Region:
    """`Region` of `row`, by `scipy.optimize.linprog` (HiGHS): the constraints
    (f_j - f_row) @ w <= 0 start from the `neighbours` candidate strokes nearest in feature
    space and grow with every grid stroke the solution violates, until none does. Without
    `ranges` only the centre (its ranges NaN)."""
    from scipy.optimize import linprog

    f, k = grid.features, len(NAMES)
    diff = f - f[row]
    rows = np.array(sorted(grid.candidates - {row}))
    near = rows[np.argsort(np.linalg.norm(diff[rows], axis=1))[:neighbours]]
    active = set(int(j) for j in near)
    facet = np.sqrt(1.0 - 1.0 / k)

    def solve(c, chebyshev: bool):
        while True:
            idx = np.array(sorted(active))
            a = diff[idx]
            if chebyshev:  # variables (w, r): a w + r |a| <= 0, w_k >= r facet, maximise r
                a_ub = np.vstack(
                    [
                        np.hstack([a, _plane_norms(a)[:, None]]),
                        np.hstack([-np.eye(k), np.full((k, 1), facet)]),
                    ]
                )
                b_ub = np.zeros(len(a_ub))
                eq = np.hstack([np.ones(k), 0.0])[None]
                bounds = [(0, None)] * k + [(None, None)]
            else:
                a_ub, b_ub, eq, bounds = a, np.zeros(len(a)), np.ones((1, k)), [(0, None)] * k
            sol = linprog(
                c, A_ub=a_ub, b_ub=b_ub, A_eq=eq, b_eq=[1.0], bounds=bounds, method="highs"
            )
            if sol.status != 0:
                raise ValueError(f"grid stroke {row} is optimal under no weights ({sol.message})")
            w = sol.x[:k]
            slack = diff @ w + (sol.x[k] * _plane_norms(diff) if chebyshev else 0.0)
            violated = np.flatnonzero(slack > LP_TOLERANCE)
            fresh = [
                int(j) for j in violated[np.argsort(-slack[violated])][:200] if j not in active
            ]
            if not fresh:
                return sol
            active.update(fresh)

    centre = solve(np.hstack([np.zeros(k), -1.0]), chebyshev=True)
    extent = np.full((k, 2), np.nan)
    for j in range(k if ranges else 0):
        unit = np.eye(k)[j]
        extent[j] = solve(unit, False).x[j], solve(-unit, False).x[j]
    return Region(row, centre.x[:k], float(centre.x[k]), extent)


def features_of(grid: FeatureGrid, strokes) -> np.ndarray:
    """Normalised features (n, K) of arbitrary strokes (n, 3) at the grid's start speed."""
    s = np.atleast_2d(np.asarray(strokes, dtype=float))
    return grid.norm(stroke_fields(grid.model, s[:, 0], s[:, 1], s[:, 2], grid.v0))
