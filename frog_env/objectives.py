"""Objectives of one power stroke (docs/biology.md): what a swimming frog might maximise.

Each rule is pure, elementwise and plain arithmetic, so that one definition serves numpy
arrays of any broadcasting shape and, compiled by `frog_env.compile.jit.njit`, the env's scalar and
vector bookkeeping. Parameters (`cost_weight`, `reference_work`, `power_cap`) are checked by
`check_parameter` where they enter (env arguments, report grids), not inside the rules.

    economy(res.distance, res.joint_work)
    cost_weighted_speed(res.peak_velocity, res.joint_work, 0.5, reference_work(model))
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Objective(NamedTuple):
    """What an objective measures, and the unit of its value (for figures and tables)."""

    meaning: str
    unit: str


OBJECTIVES = {
    "peak_velocity": Objective("largest body velocity of the stroke", "m/s"),
    "glide_velocity": Objective(
        "body velocity at the end of the stroke, entering the glide", "m/s"
    ),
    "distance": Objective("body displacement over the stroke", "m"),
    "efficiency": Objective("COM work over joint work (docs/model.md §5)", "COM work / joint work"),
    "cost_peak_velocity": Objective(
        "peak velocity - cost_weight * joint work / reference work", "m/s"
    ),
    "cost_glide_velocity": Objective(
        "glide velocity - cost_weight * joint work / reference work", "m/s"
    ),
    "economy": Objective("distance per joint work; 0 for a stroke without joint work", "m/J"),
    "power_limited_peak_velocity": Objective(
        "peak velocity, scaled down by (cap / peak joint power)^8 above the cap", "m/s"
    ),
}


def quantity_label(name: str, unit: str) -> str:
    """A code name in words with its unit, for a figure: 'peak velocity (m/s)'."""
    return f"{name.replace('_', ' ')} ({unit})"


def objective_label(name: str) -> str:
    """The objective `name` in words with its unit: 'economy (m/J)'."""
    return quantity_label(name, OBJECTIVES[name].unit)


# Exponent of the power-cap penalty. The best speed within a cap grows as about cap^0.25-0.5
# (docs/biology.md), so any exponent above 1 leaves no optimum above the cap in the continuum;
# 8 also beats a grid's coarseness (at 4, a stroke 0.5 % over the cap wins on 17 x 17 x 7;
# tests/test_objectives.py checks the penalised grid optimum against the hard-constrained one)
# and still leaves PPO a finite slope back under the cap.
POWER_EXCESS_EXPONENT = 8.0


def cost_weighted_speed(speed, joint_work, cost_weight, reference_work):
    """Speed less the joint work it costs, in units of the reference stroke's work."""
    return speed - cost_weight * joint_work / reference_work


def economy(distance, joint_work):
    """Distance per joint work (m/J); 0 where joint_work <= 0 (no muscle work, no ratio)."""
    worked = joint_work > 0.0
    return np.where(worked, distance, 0.0) / np.where(worked, joint_work, 1.0)


def power_limited_speed(speed, peak_joint_power, power_cap):
    """Speed under a muscle power budget: `speed` where peak_joint_power <= power_cap; above
    it, speed - |speed| (1 - (cap / power)^8), i.e. speed (cap / power)^8 for forward strokes.

    A smooth exact penalty rather than 0 above the cap: the value falls continuously with the
    excess, so a policy above the cap still sees the way back (a flat 0 gives no gradient),
    while the steep exponent keeps the best stroke within the cap (see
    `POWER_EXCESS_EXPONENT`). Backward strokes only get worse above the cap."""
    within = power_cap / np.maximum(peak_joint_power, power_cap)  # 1 at or below the cap
    return speed - abs(speed) * (1.0 - within**POWER_EXCESS_EXPONENT)


def reference_stroke(model):
    """`model.simulate` of the reference stroke: the paper's maximal stroke (V_t,max, W_r,max,
    phase 0, from rest; docs/model.md §2.6), with work. Its joint work is the cost's unit, its
    peak joint power the power cap's."""
    s = model.config.stroke
    return model.simulate(
        s.max_translational_velocity, s.max_rotational_velocity, 0.0, 0.0, series=False, work=True
    )


def reference_work(model, reference=None) -> float:
    """Joint work (J) of the reference stroke under the model's readings, the unit of the
    cost; `reference` is `reference_stroke(model)` when already simulated."""
    if reference is None:
        reference = reference_stroke(model)
    work = float(reference.joint_work)
    if not (math.isfinite(work) and work > 0.0):
        raise ValueError(
            f"the reference stroke's joint work must be positive and finite (got {work})"
        )
    return work


def check_parameter(name: str, value, positive: bool = False) -> float:
    """`value` as a float, refused with a one-line error naming it if not finite (or, with
    `positive`, not > 0); cost_weight may be any finite number, the cap and the reference
    work must be positive."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number (got {value!r})") from None
    if not math.isfinite(number) or (positive and number <= 0.0):
        raise ValueError(
            f"{name} must be {'positive and ' if positive else ''}finite (got {value!r})"
        )
    return number


# The parameter each parametric objective takes (the others take none).
PARAMETERS = {
    "cost_peak_velocity": "cost_weight",
    "cost_glide_velocity": "cost_weight",
    "power_limited_peak_velocity": "power_cap",
}


def objective_value(
    name: str, stroke, parameter: float | None = None, reference_work: float | None = None
):
    """The objective `name` of strokes: `stroke` is a `StrokeResult` or a mapping of its
    summary fields (peak_velocity, glide_velocity, distance, efficiency, joint_work,
    peak_joint_power); `parameter` the cost weight or the power cap (W) where `PARAMETERS`
    names one; `reference_work` (J) the cost's unit."""
    if name not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)} (got {name!r})")
    if name in PARAMETERS:
        parameter = check_parameter(
            PARAMETERS[name], parameter, positive=PARAMETERS[name] == "power_cap"
        )
    if name.startswith("cost_"):
        speed = stroke[name.removeprefix("cost_")]
        return cost_weighted_speed(
            speed,
            stroke["joint_work"],
            parameter,
            check_parameter("reference_work", reference_work, positive=True),
        )
    if name == "economy":
        return economy(stroke["distance"], stroke["joint_work"])
    if name == "power_limited_peak_velocity":
        return power_limited_speed(stroke["peak_velocity"], stroke["peak_joint_power"], parameter)
    return stroke[name]
