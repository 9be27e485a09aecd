"""What the integrator writes of each stroke, by name: the time series and the summaries from
its samples (docs/numerics.md §1-3), and the check that they are finite.

The integrator keeps, per chunk of strokes, the samples (`SAMPLE` rows of a (5, steps + 1,
strokes) array) and the impulses (`IMPULSE` rows); the outputs go to the columns and
channels of `frog_env.kernel.fields`, by name.
"""

from typing import NamedTuple

import numpy as np

from ..compile.jit import njit
from .builds import hydrodynamics, kinematics, leg
from .dynamics import (
    foot_state,
    forces,
    step_length,
    stroke_leg_parameters,
    stroke_parameters,
)
from .fields import CHANNEL, CHANNELS, SUMMARIES, SUMMARY, WORK_CHANNELS, WORK_SUMMARIES
from .peaks import EXTREMUM
from .vecmath import cos


# What the integrator keeps of each stroke at every sample (m/s, m/s^2, N: thrusts of both
# feet), and where: samples[SAMPLE.thrust, k, j].
class Sample(NamedTuple):
    velocity: float
    acceleration: float
    thrust: float
    drag: float
    added_mass: float


SampleIndex = NamedTuple("SampleIndex", [(name, int) for name in Sample._fields])
SAMPLE = SampleIndex(*range(len(Sample._fields)))
# Impulses integrated alongside v: impulses[IMPULSE.body_drag, j].
ImpulseIndex = NamedTuple(
    "ImpulseIndex",
    [
        (name, int)
        for name in (
            "drag_translational",
            "drag_rotational",
            "added_mass_translational",
            "added_mass_rotational",
            "body_drag",
        )
    ],
)
IMPULSE = ImpulseIndex(*range(5))
WORK_COLUMNS = tuple(SUMMARIES.index(name) for name in WORK_SUMMARIES)
WORK_CHANNEL_ROWS = tuple(CHANNELS.index(name) for name in WORK_CHANNELS)
ALL_COLUMNS = np.arange(len(SUMMARIES))
COLUMNS_WITHOUT_WORK = np.array([c for c in range(len(SUMMARIES)) if c not in WORK_COLUMNS])
ALL_CHANNEL_ROWS = np.arange(len(CHANNELS))
CHANNEL_ROWS_WITHOUT_WORK = np.array(
    [r for r in range(len(CHANNELS)) if r not in WORK_CHANNEL_ROWS]
)


@njit(inline="always")
def deceleration_pct(peak, glide):
    """Percentage deceleration from the peak to the glide velocity, 0 without a peak (§4.3)."""
    return 100.0 * (peak - glide) / peak if peak > 0.0 else 0.0


@njit
def write_series(series, lo, steps, trans, rot, tanh_phi, tanh_u, velocity, p, table):
    """The time series of strokes lo.. from their sampled velocities: the forces and the
    foot's state at each sample, and the displacement by the trapezoid-corrected (cubic
    Hermite) rule on (v, dv/dt). Stroke j's parameters: `stroke_parameters(p, table, j)`."""
    for j in range(trans.shape[0]):
        i, x = lo + j, 0.0
        p_j = stroke_parameters(p, table, j)
        h = step_length(p_j, steps)
        for k in range(steps + 1):
            s = foot_state(tanh_u[2 * k], tanh_phi[j], trans[j], rot[j], p_j)
            f = forces(velocity[k, j], s, p_j)
            if k > 0:
                x += 0.5 * h * (velocity[k - 1, j] + velocity[k, j]) + h * h / 12.0 * (
                    series[CHANNEL.acceleration, k - 1, i] - f.acceleration
                )
            series[CHANNEL.velocity, k, i] = velocity[k, j]
            series[CHANNEL.acceleration, k, i] = f.acceleration
            series[CHANNEL.displacement, k, i] = x
            series[CHANNEL.thrust_drag_translational, k, i] = f.drag_translational
            series[CHANNEL.thrust_drag_rotational, k, i] = f.drag_rotational
            series[CHANNEL.thrust_added_mass_translational, k, i] = f.added_mass_translational
            series[CHANNEL.thrust_added_mass_rotational, k, i] = f.added_mass_rotational
            series[CHANNEL.body_drag, k, i] = f.body_drag
            series[CHANNEL.foot_translational_velocity, k, i] = s.aft_velocity
            series[CHANNEL.foot_rotational_velocity, k, i] = s.angular_velocity
            series[CHANNEL.foot_angle, k, i] = s.angle


@njit
def body_point_samples(
    tanh_u, trans, tanh_phi, rot, velocity, acceleration, p, table, lp, leg_table, out_v, out_a
):
    """Velocity and acceleration of a point on the body at the samples (steps + 1, m) of a
    chunk's m strokes, into `out_v`, `out_a`: the COM's less the legs' share,
    v - P_legs / m (docs/model.md §4.5). The loop over strokes is inside, and the legs'
    momentum takes no trigonometric call, so that it vectorizes as `_advance` does."""
    for k in range(velocity.shape[0]):
        for j in range(velocity.shape[1]):
            p_j = stroke_parameters(p, table, j)
            _, _, theta, omega, domega = kinematics.foot_kinematics_tanh(
                tanh_u[2 * k], tanh_phi[j], p_j.duration, trans[j], rot[j]
            )
            momentum, rate = leg.legs_forward_momentum(
                tanh_u[2 * k],
                p_j.duration,
                trans[j],
                p_j.lateral_ratio,
                (cos(theta), cos(0.5 * np.pi - theta), omega, domega),
                stroke_leg_parameters(lp, leg_table, j),
            )
            per_mass = 1.0 / p_j.body_mass  # loop-invariant where the strokes share it
            out_v[k, j] = velocity[k, j] - momentum * per_mass
            out_a[k, j] = acceleration[k, j] - rate * per_mass


@njit
def write_summary(
    summary,
    i,
    duration,
    h,
    peak_v,
    peak_t,
    glide_v,
    end_v,
    distance,
    extremes,
    j,
    impulses,
    impulse_first_half,
):
    """Fill stroke i's row of `summary` (all but work): the stroke is column j of
    `extremes`, `force_extremes`' results, and of `impulses`, the IMPULSE rows.
    Indexed, not through views of a row or column: a view counts a reference to its array
    (and `summary` is written by every thread)."""
    k_extremes, offsets, values = extremes
    k_max, k_min = k_extremes[EXTREMUM.thrust_max, j], k_extremes[EXTREMUM.thrust_min, j]
    dt_max, thrust_max = offsets[EXTREMUM.thrust_max, j], values[EXTREMUM.thrust_max, j]
    dt_min, minus_thrust_min = offsets[EXTREMUM.thrust_min, j], values[EXTREMUM.thrust_min, j]
    summary[i, SUMMARY.peak_velocity], summary[i, SUMMARY.peak_velocity_time] = peak_v, peak_t
    summary[i, SUMMARY.glide_velocity] = glide_v
    summary[i, SUMMARY.end_velocity] = end_v
    summary[i, SUMMARY.deceleration_pct] = deceleration_pct(peak_v, glide_v)
    summary[i, SUMMARY.distance] = distance
    summary[i, SUMMARY.peak_thrust] = thrust_max
    summary[i, SUMMARY.peak_thrust_time] = k_max * h + dt_max
    summary[i, SUMMARY.peak_thrust_time_frac] = summary[i, SUMMARY.peak_thrust_time] / duration
    summary[i, SUMMARY.peak_negative_thrust] = max(minus_thrust_min, 0.0)
    summary[i, SUMMARY.peak_negative_thrust_time] = k_min * h + dt_min
    summary[i, SUMMARY.peak_negative_thrust_time_frac] = (
        summary[i, SUMMARY.peak_negative_thrust_time] / duration
    )
    summary[i, SUMMARY.peak_drag_thrust] = values[EXTREMUM.drag_max, j]
    summary[i, SUMMARY.peak_added_mass_thrust] = values[EXTREMUM.added_mass_max, j]
    summary[i, SUMMARY.peak_negative_drag_thrust] = max(values[EXTREMUM.drag_min, j], 0.0)
    summary[i, SUMMARY.peak_negative_added_mass_thrust] = max(
        values[EXTREMUM.added_mass_min, j], 0.0
    )
    drag_t = impulses[IMPULSE.drag_translational, j]
    drag_r = impulses[IMPULSE.drag_rotational, j]
    amass_t = impulses[IMPULSE.added_mass_translational, j]
    amass_r = impulses[IMPULSE.added_mass_rotational, j]
    total, drag_sum, amass_sum, translational, rotational = hydrodynamics.thrust_parts(
        drag_t, drag_r, amass_t, amass_r
    )
    summary[i, SUMMARY.impulse_total] = total
    summary[i, SUMMARY.impulse_translational] = translational
    summary[i, SUMMARY.impulse_rotational] = rotational
    summary[i, SUMMARY.impulse_drag], summary[i, SUMMARY.impulse_added_mass] = drag_sum, amass_sum
    summary[i, SUMMARY.impulse_drag_translational] = drag_t
    summary[i, SUMMARY.impulse_drag_rotational] = drag_r
    summary[i, SUMMARY.impulse_added_mass_translational] = amass_t
    summary[i, SUMMARY.impulse_added_mass_rotational] = amass_r
    summary[i, SUMMARY.impulse_body_drag] = impulses[IMPULSE.body_drag, j]
    summary[i, SUMMARY.impulse_first_half] = impulse_first_half
    summary[i, SUMMARY.impulse_second_half] = total - impulse_first_half


@njit
def first_non_finite(summary, series, lo, hi, with_work):
    """The first of strokes lo..hi-1 with a non-finite summary or series value (the work
    columns and channels, NaN without work, skipped then), or -1."""
    columns = ALL_COLUMNS if with_work else COLUMNS_WITHOUT_WORK
    rows = ALL_CHANNEL_ROWS if with_work else CHANNEL_ROWS_WITHOUT_WORK
    first = hi
    for i in range(lo, hi):
        finite = True
        for c in columns:
            finite &= np.isfinite(summary[i, c])
        if not finite:
            first = i
            break
    for row in rows:  # the strokes before the first found so far (none without series)
        for k in range(series.shape[1]):
            for i in range(lo, min(first, series.shape[2])):
                if not np.isfinite(series[row, k, i]):
                    first = i
                    break
    return first if first < hi else -1
