"""The calibration's two objectives on the unit box, driven by a batched residual function
r(X) -> (N, m): least squares (`scipy.optimize.least_squares`) and minimax (Sobol points,
then SLSQP on the epigraph form). Every model evaluation is a batch: the Sobol stage is a
few large calls, and each finite-difference Jacobian one call of its n shifted points,
computed as scipy's own forward differences would be (docs/calibration.md)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

SOBOL_BATCH = 512  # points a call in the Sobol stage
MINIMAX_STEP = 1e-7  # the absolute forward-difference step of minimax's Jacobian
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")  # scipy's; "linear" is r^2


class Residuals:
    """A batched residual function on the unit box that counts the points it evaluates and
    remembers each (SLSQP asks for a point's residuals, then its Jacobian)."""

    def __init__(self, batch: Callable[[np.ndarray], np.ndarray]):
        self.batch = batch
        self.evaluations = 0
        self._seen: dict[bytes, np.ndarray] = {}

    def many(self, X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        self.evaluations += len(X)
        R = np.asarray(self.batch(X), dtype=float)
        for x, r in zip(X, R, strict=True):
            self._seen[x.tobytes()] = r
        return R

    def one(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        r = self._seen.get(x.tobytes())
        return self.many(x[None])[0] if r is None else r

    def forget(self) -> None:
        self._seen.clear()

    def forward_jacobian(self, x, h) -> np.ndarray:
        """(m, n) forward differences (r(x + h_i e_i) - r(x)) / ((x_i + h_i) - x_i), the
        shifted points in one batch: `scipy.optimize.approx_fprime`'s arithmetic."""
        x = np.asarray(x, dtype=float)
        h = np.broadcast_to(np.asarray(h, dtype=float), x.shape)
        f0 = self.one(x)
        shifted = np.repeat(x[None], len(x), axis=0)
        shifted[np.arange(len(x)), np.arange(len(x))] = x + h
        R = self.many(shifted)
        dx = (x + h) - x
        return np.stack([(R[i] - f0) / dx[i] for i in range(len(x))], axis=1)


def least_squares_unit_box(
    residuals: Residuals, dim: int, starts: int = 4, seed: int = 0, loss: str = "linear"
) -> tuple[np.ndarray, float]:
    """Minimise 0.5 sum r_i^2 over [0, 1]^dim from the box's centre and `starts - 1` random
    points; returns (x, cost), the cost 0.5 sum rho(r_i^2) of `loss`: one of scipy's
    (`LOSSES`; "linear", rho(s) = s, is r^2), at scale 1 (for residuals in tolerance units,
    the edge of agreement). The '2-point' Jacobian's shifted points go to `residuals` in
    one batch (`least_squares`' `workers`: a map over them)."""
    from scipy.optimize import least_squares

    rng = np.random.default_rng(seed)
    starting = [np.full(dim, 0.5)] + [rng.uniform(0.05, 0.95, dim) for _ in range(starts - 1)]
    best = None
    for x0 in starting:
        sol = least_squares(
            residuals.one,
            x0,
            bounds=(0.0, 1.0),
            loss=loss,
            xtol=1e-10,
            ftol=1e-10,
            gtol=1e-10,
            workers=lambda _, points: residuals.many(np.array(list(points))),
        )
        if best is None or sol.cost < best.cost:
            best = sol
    return best.x, float(best.cost)


def sobol_worst(residuals: Residuals, dim: int, samples: int, seed: int, reduce: bool = True):
    """(points, worst |r| at each) of `samples` scrambled Sobol points of [0, 1]^dim, in
    batches of `SOBOL_BATCH` (`reduce=False`: every residual at each, (samples, m))."""
    from scipy.stats import qmc

    points = qmc.Sobol(dim, seed=seed).random(samples)
    R = np.concatenate(
        [residuals.many(points[i : i + SOBOL_BATCH]) for i in range(0, samples, SOBOL_BATCH)]
    )
    return points, (np.max(np.abs(R), axis=1) if reduce else R)


def minimax_unit_box(
    residuals: Residuals | Callable,
    dim: int,
    samples: int = 4096,
    starts: int = 4,
    seed: int = 0,
    sobol: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, float, int]:
    """Minimise max_i |r_i(x)| over the unit box [0, 1]^dim.

    The best `starts` of `samples` Sobol points (or `sobol`, the (points, worst) of an
    earlier `sobol_worst` of the same residuals) seed SLSQP on the epigraph form
    min t s.t. -t <= r_i(x) <= t; returns (x, worst |r|, points evaluated). `residuals`: a
    `Residuals`, or a batched function X (N, dim) -> (N, m)."""
    from scipy.optimize import minimize

    if not isinstance(residuals, Residuals):
        residuals = Residuals(residuals)
    before = residuals.evaluations
    points, worst = sobol if sobol is not None else sobol_worst(residuals, dim, samples, seed)
    residuals.forget()
    best_x, best_worst = points[np.argmin(worst)], float(np.min(worst))
    unit_t = np.zeros(dim + 1)
    unit_t[-1] = 1.0

    def epigraph(z):  # >= 0 where |r_i(x)| <= t
        res = residuals.one(z[:-1])
        return np.concatenate([z[-1] - res, z[-1] + res])

    def epigraph_jacobian(z):
        jac = residuals.forward_jacobian(z[:-1], MINIMAX_STEP)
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
        value = float(np.max(np.abs(residuals.one(x))))
        if value < best_worst:
            best_x, best_worst = x, value
    residuals.forget()
    return best_x, best_worst, residuals.evaluations - before
