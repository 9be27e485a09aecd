"""Speed within a power budget (docs/biology.md, part 2): each frog's fastest stroke within
its own peak joint power, and the best constant stroke-and-glide rhythm under a budget on
the mean joint power (the env's glide_action option)."""

from __future__ import annotations

import numpy as np

from .. import objectives
from ..model import FrogModel
from .biology_grid import PHASE_RANGE, best_index, refine
from .frogs import STROKE_AXES

# Constant stroke-and-glide rhythms of the env's glide_action option, under a budget on the
# mean joint power W / T (fractions of the reference stroke's work over its duration),
# scanned like the power cap.
RHYTHM = {"strokes": 5, "max_glide": 0.5}
RHYTHM_GRID = (17, 17, 11, 11)  # trans, rot, phase, glide
POWER_BUDGETS = tuple(float(f"{x:.3g}") for x in np.geomspace(0.01, 1.0, 15))


def rhythm_scan(model: FrogModel, frogs, reference_work: float, grid=RHYTHM_GRID) -> dict:
    """The best constant stroke-and-glide rhythm (`RHYTHM`, the env's own episode returns)
    for distance per time, unconstrained and under each mean-power budget of `POWER_BUDGETS`:
    its stroke, glide, D / T and W / T, and the frogs' distances from its stroke."""
    import gymnasium as gym

    s = model.config.stroke
    axes = [
        np.linspace(0, s.max_translational_velocity, grid[0]),
        np.linspace(0, s.max_rotational_velocity, grid[1]),
        np.linspace(-PHASE_RANGE, PHASE_RANGE, grid[2]),
        np.linspace(0, RHYTHM["max_glide"], grid[3]),
    ]
    points = np.meshgrid(*axes, indexing="ij")
    returns = {
        reward: gym.make("FrogSwim-v0", reward=reward, glide_action=True, config=model, **RHYTHM)
        .unwrapped.episode_returns(*points)
        .ravel()
        for reward in ("distance_per_time", "distance_per_work")
    }
    speed, economy = returns["distance_per_time"], returns["distance_per_work"]
    power = np.where(economy > 0, speed / np.where(economy > 0, economy, 1.0), 0.0)  # W / T
    unit = reference_work / s.duration
    flat = np.stack([p.ravel() for p in points], axis=1)
    rows = []
    for budget in (None, *POWER_BUDGETS):
        allowed = np.ones(len(speed), bool) if budget is None else power <= budget * unit
        if not allowed.any():
            continue
        i = int(np.flatnonzero(allowed)[np.argmax(speed[allowed])])
        stroke = flat[i, :3]
        rows.append(
            {
                "power_budget": budget,
                "trans": float(stroke[0]),
                "rot": float(stroke[1]),
                "phase": float(stroke[2]),
                "glide": float(flat[i, 3]),
                "distance_per_time": float(speed[i]),
                "mean_power_W": float(power[i]),
                "frog_distances": [float(f.distances(stroke)) for f in frogs],
            }
        )
    return {
        **RHYTHM,
        "grid": list(grid),
        "power_unit_W": unit,
        "budgets": list(POWER_BUDGETS),
        "rows": rows,
    }


def own_power_caps(model, frogs, fields, points, phase, at_frogs, steps) -> list[dict]:
    """For each frog, speed under a cap equal to its own mean stroke's peak joint power: the
    optimum, the frog's distance from it and its speed as a fraction of the optimum's (its
    own stroke is within that cap, so its value is its peak velocity)."""
    rows = []
    for k, frog in enumerate(frogs):
        cap = float(at_frogs["peak_joint_power"][k])

        def value(f, cap=cap):
            return objectives.objective_value("power_limited_peak_velocity", f, cap)

        v = value(fields)
        i = best_index(v, phase)
        best, top = refine(model, value, points[i], float(v.ravel()[i]), steps)
        rows.append(
            {
                "frog": frog.frog,
                "power_cap_W": cap,
                "optimum": {**dict(zip(STROKE_AXES, best.tolist(), strict=True)), "value": top},
                "distance": float(frog.distances(best)),
                "z": dict(zip(STROKE_AXES, frog.z_scores(best).tolist(), strict=True)),
                "fraction_of_optimum": float(at_frogs["peak_velocity"][k]) / top,
            }
        )
    return rows
