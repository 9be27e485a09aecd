"""Optimal strokes by gradient ascent on the torch twin, against the exhaustive grid.

The stroke box of FrogSwim-v0 (trans in [0, V_t,max], rot in [0, W_r,max], phase in
[-0.5, 0.5], or a fixed phase) is reached through a sigmoid map from unbounded variables z,
x = low + (high - low) sigmoid(z). From N starts spread over the box (a Sobol sequence),
batched in one tensor, Adam climbs the reward of one stroke from rest; L-BFGS then polishes
the best start, and coordinates that end within a hair of a bound are set on it when that
does not lower the reward. The grid optimum is the best of a 33 x 33 x 21 grid of the same
box simulated by the compiled model (frog_env.load_model), as `frogswim evaluate` does.

    result = gradient_optimum("efficiency")
    result["stroke"], result["reward_value"], result["ratio"]
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch

from frog_env.config import Config, load_config

from ..torch_model.model import load_torch_model

REWARDS = ("peak_velocity", "glide_velocity", "efficiency", "distance")
PHASE_RANGE = 0.5  # FrogSwim-v0's action box: phase in [-0.5, 0.5] of the stroke
ADAM_STEPS, ADAM_RATE = 30, 0.25
LBFGS_STEPS = 30
SNAP = 1e-3  # a coordinate this close to a bound (fraction of its range) is tried on it


def stroke_box(config: Config, fixed_phase: float | None) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of (trans m/s, rot rad/s[, phase]): the phase drops out when fixed."""
    s = config.stroke
    low, high = [0.0, 0.0], [s.max_translational_velocity, s.max_rotational_velocity]
    if fixed_phase is None:
        low.append(-PHASE_RANGE)
        high.append(PHASE_RANGE)
    return np.array(low), np.array(high)


def _check(reward: str, fixed_phase: float | None, starts: int) -> None:
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {', '.join(REWARDS)} (got {reward!r})")
    if fixed_phase is not None and not abs(fixed_phase) <= PHASE_RANGE:
        raise ValueError(
            f"fixed phase must lie in [-{PHASE_RANGE}, {PHASE_RANGE}] (got {fixed_phase})"
        )
    if starts < 1:
        raise ValueError(f"starts must be >= 1 (got {starts})")


def grid_optimum(
    reward: str,
    config: str | Path | Mapping | Config | None = None,
    fixed_phase: float | None = None,
    grid=(33, 33, 21),
) -> dict[str, Any]:
    """The best stroke of an even grid over the box, by the compiled model."""
    import frog_env

    _check(reward, fixed_phase, 1)
    config = load_config(config)
    model = frog_env.load_model(config)
    low, high = stroke_box(config, fixed_phase)
    axes = [np.linspace(lo, hi, n) for lo, hi, n in zip(low, high, grid, strict=False)]
    if fixed_phase is not None:
        axes.append(np.array([float(fixed_phase)]))
    trans, rot, phase = (a.ravel() for a in np.meshgrid(*axes, indexing="ij"))
    start = time.perf_counter()
    values = model.simulate(trans, rot, phase, series=False, work=reward == "efficiency")[reward]
    best = int(np.argmax(values))
    return {
        "stroke": {
            "trans": float(trans[best]),
            "rot": float(rot[best]),
            "phase": float(phase[best]),
        },
        "reward_value": float(values[best]),
        "evaluations": int(values.size),
        "grid": [len(a) for a in axes],
        "seconds": time.perf_counter() - start,
    }


def gradient_optimum(
    reward: str,
    config: str | Path | Mapping | Config | None = None,
    fixed_phase: float | None = None,
    starts: int = 8,
    seed: int = 0,
) -> dict[str, Any]:
    """The stroke maximising `reward` (a summary of one stroke from rest) by gradient ascent
    from `starts` batched starts; its value checked by the compiled model. `trace` lists
    (seconds, strokes simulated, best reward so far) after each simulation."""
    import frog_env

    _check(reward, fixed_phase, starts)
    config = load_config(config)
    start_time = time.perf_counter()
    model = load_torch_model(config)
    low_np, high_np = stroke_box(config, fixed_phase)
    low, high = torch.tensor(low_np), torch.tensor(high_np)
    evaluations = 0

    def strokes(z):
        x = low + (high - low) * torch.sigmoid(z)
        phase = x[:, 2] if fixed_phase is None else torch.full_like(x[:, 0], float(fixed_phase))
        return x, phase

    trace = []  # (seconds, strokes simulated, best reward so far) after each simulation

    def rewards(x, phase):
        nonlocal evaluations
        evaluations += x.shape[0]
        values = model.simulate(x[:, 0], x[:, 1], phase)[reward]
        best_so_far = max(float(values.detach().max()), trace[-1][2] if trace else -math.inf)
        trace.append((time.perf_counter() - start_time, evaluations, best_so_far))
        return values

    # Starts: a scrambled Sobol sequence over the box, kept off its edges.
    unit = (
        torch.quasirandom.SobolEngine(len(low_np), scramble=True, seed=seed).draw(starts).double()
    )
    unit = 0.05 + 0.9 * unit
    z = torch.logit(unit).requires_grad_()
    adam = torch.optim.Adam([z], lr=ADAM_RATE)
    for _ in range(ADAM_STEPS):
        adam.zero_grad()
        (-rewards(*strokes(z)).sum()).backward()
        adam.step()
    with torch.no_grad():
        best = int(torch.argmax(rewards(*strokes(z))))
    z_best = z.detach()[best : best + 1].clone().requires_grad_()
    lbfgs = torch.optim.LBFGS(
        [z_best],
        max_iter=LBFGS_STEPS,
        line_search_fn="strong_wolfe",
        tolerance_grad=1e-12,
        tolerance_change=1e-15,
    )

    def closure():
        lbfgs.zero_grad()
        loss = -rewards(*strokes(z_best)).sum()
        loss.backward()
        return loss

    lbfgs.step(closure)
    with torch.no_grad():
        x, phase = strokes(z_best)
        value = float(rewards(x, phase))
        # Coordinates at a bound in all but the sigmoid's tail: try them on the bound.
        for i in range(len(low_np)):
            frac = float((x[0, i] - low[i]) / (high[i] - low[i]))
            for edge, near in ((low[i], frac < SNAP), (high[i], frac > 1 - SNAP)):
                if near:
                    trial = x.clone()
                    trial[0, i] = edge
                    trial_phase = trial[:, 2] if fixed_phase is None else phase
                    trial_value = float(rewards(trial, trial_phase))
                    if trial_value >= value:
                        x, phase, value = trial, trial_phase, trial_value
    seconds = time.perf_counter() - start_time
    stroke = {"trans": float(x[0, 0]), "rot": float(x[0, 1]), "phase": float(phase[0])}
    compiled = frog_env.load_model(config).simulate(
        stroke["trans"], stroke["rot"], stroke["phase"], series=False, work=True
    )
    return {
        "reward": reward,
        "stroke": stroke,
        "reward_value": value,
        "compiled_reward_value": float(compiled[reward]),
        "evaluations": evaluations,
        "starts": starts,
        "seconds": seconds,
        "fixed_phase": fixed_phase,
        "trace": trace,
    }


def optimize(
    reward: str,
    config: str | Path | Mapping | Config | None = None,
    fixed_phase: float | None = None,
    starts: int = 8,
    seed: int = 0,
) -> dict[str, Any]:
    """`gradient_optimum` beside `grid_optimum`, with their ratio (JSON-ready)."""
    result = gradient_optimum(reward, config, fixed_phase, starts, seed)
    grid = grid_optimum(reward, config, fixed_phase)
    result["grid_optimum"] = grid
    result["ratio"] = (
        result["compiled_reward_value"] / grid["reward_value"] if grid["reward_value"] else None
    )
    return result


def optimize_text(r: dict[str, Any]) -> str:
    g = r["grid_optimum"]
    phase = "free" if r["fixed_phase"] is None else f"fixed at {r['fixed_phase']:g}"

    def stroke(s):
        return f"trans {s['trans']:.5f} m/s  rot {s['rot']:.4f} rad/s  phase {s['phase']:+.4f}"

    grid = "x".join(map(str, g["grid"]))
    return "\n".join(
        [
            f"reward {r['reward']} (one stroke from rest; phase {phase})",
            f"gradient optimum  {stroke(r['stroke'])}  reward {r['compiled_reward_value']:.6g}"
            f"  ({r['evaluations']} strokes, {r['starts']} starts, {r['seconds']:.2f} s)",
            f"grid optimum      {stroke(g['stroke'])}  reward {g['reward_value']:.6g}"
            f"  ({grid} = {g['evaluations']} strokes, {g['seconds']:.2f} s)",
            f"ratio gradient / grid: {r['ratio']:.6f}",
        ]
    )
