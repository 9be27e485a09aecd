"""Forward dynamics of the body over one power stroke (MODEL.md §4).

`integrate_strokes` advances a batch of strokes with fixed-step classical RK4, compiled by
numba: the time steps in the outer loop and the strokes in the inner one, over arrays of
strokes, so that the compiler vectorizes across strokes (a single stroke takes a scalar
loop); large batches are split over threads. A whole stroke costs microseconds, so the env
and the sweeps need no caching. Distance and the impulse of every thrust component are
integrated as extra quadrature states of the same RK4 stages. The peak velocity is located
between samples: where dv/dt changes sign, on the cubic Hermite interpolant of (v, dv/dt),
then refined on the quintic through three samples, so that the peak is as accurate as the
trajectory (on the cubic alone, its error was 15x the glide velocity's at 48 steps).

`reference_stroke` solves the same equations with `scipy.integrate.solve_ivp` (DOP853) for
one stroke; it is the accuracy reference of the tests and the benchmark's baseline.

Shapes: the kernel takes 1-D arrays of strokes (n,) and returns summaries (n, N_SUMMARY) and
time series (N_CHANNELS, steps + 1, n); `frog_env.model` reshapes to the caller's batch.
"""
import types
from typing import NamedTuple

import numba
import numpy as np
from scipy.integrate import solve_ivp

from . import hydrodynamics, kinematics, leg
from .jit import njit

def _compiled(module) -> dict:
    """numba builds of every function defined in `module`, calling one another compiled.

    Each function is cloned over a shared namespace in which its module-level neighbours are
    replaced by their compiled builds (numba resolves globals when it compiles, lazily).
    """
    namespace = dict(vars(module))
    for name, func in vars(module).items():
        if isinstance(func, types.FunctionType) and func.__module__ == module.__name__:
            clone = types.FunctionType(func.__code__, namespace, name, func.__defaults__)
            namespace[name] = njit(clone)
    return namespace


_kinematics, _hydrodynamics, _leg = (_compiled(m) for m in (kinematics, hydrodynamics, leg))
foot_kinematics_tanh = _kinematics["foot_kinematics_tanh"]
blade_element_drag = _hydrodynamics["blade_element_drag"]
added_mass_coefficients = _hydrodynamics["added_mass_coefficients"]
added_mass_thrust = _hydrodynamics["added_mass_thrust"]
body_drag = _hydrodynamics["body_drag"]
foot_normal_load = _hydrodynamics["foot_normal_load"]
cylinder_normal_load = _hydrodynamics["cylinder_normal_load"]
ankle_path = _leg["ankle_path"]
two_link_inverse_kinematics = _leg["two_link_inverse_kinematics"]
joint_moments = _leg["joint_moments"]


class Parameters(NamedTuple):
    """The model's physical constants, flat, as the compiled kernel takes them (SI units)."""

    density: float
    body_mass: float
    frontal_area: float
    body_drag_coefficient: float
    body_added_mass_coefficient: float
    base_half_width: float
    tip_half_width: float
    foot_length: float
    foot_drag_coefficient: float
    duration: float
    lateral_ratio: float
    drag_feet: float  # feet counted by Eq. 1's factor: 2 (per foot, MODEL.md) or 1
    body_reference: bool  # report the velocity of a point on the body, not of the COM


class LegParameters(NamedTuple):
    """One leg, as the compiled kernel takes it (SI units; inertias about each centre)."""

    thigh_mass: float
    shank_mass: float
    foot_mass: float
    thigh_inertia: float
    shank_inertia: float
    foot_inertia: float
    thigh_length: float
    shank_length: float
    foot_com: float  # distance of the foot's centre of mass from the ankle
    thigh_radius: float
    shank_radius: float
    segment_drag_coefficient: float
    ankle_start_forward: float
    ankle_start_lateral: float


# Time-series channels of the kernel's output, in order.
CHANNELS = (
    "velocity", "acceleration", "displacement",
    "thrust_drag_translational", "thrust_drag_rotational",
    "thrust_added_mass_translational", "thrust_added_mass_rotational",
    "body_drag", "foot_translational_velocity", "foot_rotational_velocity", "foot_angle",
    "joint_power_hip", "joint_power_knee", "joint_power_ankle",  # both legs; NaN without work
)
# Per-stroke summaries of the kernel's output, in order (units and meaning: frog_env.model).
SUMMARIES = (
    "peak_velocity", "peak_velocity_time", "glide_velocity", "deceleration_pct", "distance",
    "peak_thrust", "peak_thrust_time", "peak_thrust_time_frac",
    "peak_negative_thrust", "peak_negative_thrust_time", "peak_negative_thrust_time_frac",
    "peak_drag_thrust", "peak_added_mass_thrust",
    "impulse_total", "impulse_translational", "impulse_rotational", "impulse_drag",
    "impulse_added_mass", "impulse_drag_translational", "impulse_drag_rotational",
    "impulse_added_mass_translational", "impulse_added_mass_rotational", "impulse_body_drag",
    "impulse_first_half", "impulse_second_half",
    # Work (MODEL.md §5), both legs; NaN when simulated without work.
    "com_work", "joint_work", "efficiency", "joint_work_hip", "joint_work_knee",
    "joint_work_ankle", "joint_work_internal", "joint_work_external",
    "joint_work_hydrodynamic", "leg_extension_max",
)
WORK_SUMMARIES = SUMMARIES[SUMMARIES.index("com_work"):]
N_CHANNELS, N_SUMMARY = len(CHANNELS), len(SUMMARIES)


@njit(inline="always")
def _cos(x):
    """cos(x) to a few ulp by Cody-Waite reduction and Cephes' minimax polynomials. numba has
    no vector libm here (no SVML), so np.cos would keep the kernel's loop over strokes from
    being vectorized; this arithmetic-only version lets it."""
    quadrant = np.rint(x * (2.0 / np.pi))
    y = x - quadrant * 1.5707963267341256 - quadrant * 6.077100506506192e-11 \
        - quadrant * 2.0222662487959506e-21
    z = y * y
    cos_y = 1.0 - 0.5 * z + z * z * (4.16666666666665929218e-2 + z * (
        -1.38888888888730564116e-3 + z * (2.48015872987670414957e-5 + z * (
            -2.75573172723441909470e-7 + z * (2.08761463822329611076e-9
                                              + z * -1.13826398067944859590e-11)))))
    sin_y = y + y * z * (-1.66666666666666307295e-1 + z * (8.33333333332211858878e-3 + z * (
        -1.98412698295895385996e-4 + z * (2.75573136213857245213e-6 + z * (
            -2.50507477628578072866e-8 + z * 1.58962301576546568060e-10)))))
    q = quadrant - 4.0 * np.floor(quadrant * 0.25)  # quadrant mod 4, as a float
    value = sin_y if q == 1.0 or q == 3.0 else cos_y
    return -value if q == 1.0 or q == 2.0 else value


@njit
def foot_state(t, trans, rot, phi, p):
    """`foot_state_tanh` at time t (see there)."""
    u = np.pi * (t - 0.5 * p.duration) / p.duration
    return foot_state_tanh(np.tanh(u), np.tanh(phi), trans, rot, p)


@njit(inline="always")  # inlined into the kernel's loop over strokes, so that it vectorizes
def foot_state_tanh(tanh_u, tanh_phi, trans, rot, p):
    """The parts of the forces that depend on time only, not on the body's velocity.

    Returns (v_t, dv_t/dt, theta_f, omega, sin(theta_f), m11, amass_rot, domega/dt) of
    MODEL.md §2-3, amass_rot being the rotational added-mass thrust of both feet (Eq. 2's
    omega terms).
    """
    v_t, dv_t, theta, omega, domega = foot_kinematics_tanh(tanh_u, tanh_phi, p.duration, trans, rot)
    sin_theta = _cos(0.5 * np.pi - theta)
    m11, m22, m61 = added_mass_coefficients(
        sin_theta, p.base_half_width, p.tip_half_width, p.foot_length, p.density)
    v_l = p.lateral_ratio * v_t  # §2 decision: v_l = lambda v_t
    _, amass_rot = added_mass_thrust(0.0, v_l, omega, domega, m11, m22, m61)
    return v_t, dv_t, theta, omega, sin_theta, m11, amass_rot, domega


@njit(inline="always")
def forces(v, v_t, dv_t, omega, sin_theta, m11, amass_rot, p):
    """Every force on the frog at body velocity v, given the foot's `foot_state` (§3-4).

    Returns (dv/dt, drag_trans, drag_rot, amass_trans, amass_rot, body_drag), thrusts of
    both feet. The feet's added mass depends on dv/dt through dv_n/dt = dv_t/dt - dv/dt;
    the equation of motion is linear in dv/dt and is solved for it exactly (MODEL.md §3),
    not lagged: (m (1 + C_amass) + 2 m11) dv/dt = T_drag + 2 m11 dv_t/dt + T_amass,rot + D.
    """
    drag_t, drag_r = blade_element_drag(
        v_t - v, omega, sin_theta, p.base_half_width, p.tip_half_width, p.foot_length,
        p.density, p.foot_drag_coefficient)
    drag_body = body_drag(v, p.density, p.frontal_area, p.body_drag_coefficient)
    body_inertia = p.body_mass * (1.0 + p.body_added_mass_coefficient)
    # §4 with Eq. 1 per foot (times drag_feet = 2) and Eq. 2's dv_n/dt term moved left.
    drag_t, drag_r = p.drag_feet * drag_t, p.drag_feet * drag_r
    # A reciprocal of the foot's state alone: RK4's two mid-step stages share it.
    dv = (drag_t + drag_r + 2.0 * m11 * dv_t + amass_rot + drag_body) * (1.0 / (body_inertia + 2.0 * m11))
    amass_trans = 2.0 * m11 * (dv_t - dv)  # Eq. 2, dv_n/dt term
    return dv, drag_t, drag_r, amass_trans, amass_rot, drag_body


@njit
def _sampled_extremum(y, k, sign, h):
    """(offset in s from sample k, value) of the maximum of sign * y near its largest sample
    k: on the quartic through the five samples around k (k's neighbours at the ends of the
    stroke), error O(h^4) in time and O(h^5) in value where a parabola's are O(h^2) and
    O(h^3); sign * y[k] itself at an end. Newton steps from the parabola's vertex, within a
    sample of k (where the samples put the maximum); the vertex where they fail."""
    last = y.shape[0] - 1
    if k == 0 or k == last:
        return 0.0, sign * y[k]
    before, at, after = sign * y[k - 1], sign * y[k], sign * y[k + 1]
    curvature = before - 2.0 * at + after
    if curvature >= 0.0:
        return 0.0, at
    vertex = 0.5 * (before - after) / curvature  # parabola through k-1, k, k+1
    vertex_value = at - 0.25 * (before - after) * vertex
    c = min(max(k, 2), last - 2)  # quartic P(s) = sum a_i s^i through samples c-2..c+2
    f_mm, f_m, f_0, f_p, f_pp = (sign * y[c - 2], sign * y[c - 1], sign * y[c], sign * y[c + 1],
                                 sign * y[c + 2])
    a1 = (f_mm - 8.0 * f_m + 8.0 * f_p - f_pp) * (1.0 / 12.0)
    a2 = (-f_mm + 16.0 * f_m - 30.0 * f_0 + 16.0 * f_p - f_pp) * (1.0 / 24.0)
    a3 = (-f_mm + 2.0 * f_m - 2.0 * f_p + f_pp) * (1.0 / 12.0)
    a4 = (f_mm - 4.0 * f_m + 6.0 * f_0 - 4.0 * f_p + f_pp) * (1.0 / 24.0)
    s = k - c + vertex
    for _ in range(8):  # quadratic convergence from the vertex: about 3 steps
        slope = a1 + s * (2.0 * a2 + s * (3.0 * a3 + s * 4.0 * a4))
        bend = 2.0 * a2 + s * (6.0 * a3 + s * 12.0 * a4)
        if not bend < 0.0:
            return vertex * h, vertex_value
        step = slope / bend
        s -= step
        if abs(step) < 1e-13:
            break
    if not abs(s - (k - c)) <= 1.0:
        return vertex * h, vertex_value
    return (s - (k - c)) * h, f_0 + s * (a1 + s * (a2 + s * (a3 + s * a4)))


def _integrate_chunk(lo, hi, trans_all, rot_all, phi_all, v0_all, p, lp, steps, keep_series,
                     with_work, tanh_u, series, summary):
    """RK4 over `steps` equal steps for strokes lo..hi-1 (see the module doc).

    Structure of arrays: the loop over time steps is outside, the loop over strokes inside,
    on arrays local to the chunk, so that the compiler vectorizes it across strokes.
    `series` (N_CHANNELS, steps + 1, n or 0) receives the time series when kept.
    """
    h = p.duration / steps
    m = hi - lo
    trans, rot = trans_all[lo:hi].copy(), rot_all[lo:hi].copy()
    tanh_phi = np.tanh(phi_all[lo:hi])
    v = v0_all[lo:hi].copy()
    velocity, acceleration = np.empty((steps + 1, m)), np.empty((steps + 1, m))
    thrust, drag, amass = np.empty((steps + 1, m)), np.empty((steps + 1, m)), np.empty((steps + 1, m))
    x, imp_half = np.zeros(m), np.zeros(m)
    imp_dt, imp_dr, imp_at, imp_ar, imp_bd = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
    if m == 1:
        _advance_one(m, steps, h, tanh_u, tanh_phi, trans, rot, v, p, velocity, acceleration, thrust,
                     drag, amass, x, imp_half, imp_dt, imp_dr, imp_at, imp_ar, imp_bd)
    else:
        _advance_many(m, steps, h, tanh_u, tanh_phi, trans, rot, v, p, velocity, acceleration, thrust,
                      drag, amass, x, imp_half, imp_dt, imp_dr, imp_at, imp_ar, imp_bd)
    for j in range(m):  # the last sample, at the end of the stroke
        s0 = foot_state_tanh(tanh_u[2 * steps], tanh_phi[j], trans[j], rot[j], p)
        f1 = forces(v[j], s0[0], s0[1], s0[3], s0[4], s0[5], s0[6], p)
        velocity[steps, j], acceleration[steps, j] = v[j], f1[0]
        drag[steps, j], amass[steps, j] = f1[1] + f1[2], f1[3] + f1[4]
        thrust[steps, j] = f1[1] + f1[2] + f1[3] + f1[4]
    if keep_series:  # from the samples, recomputing the foot's state at each
        _write_series(series, lo, m, steps, h, trans, rot, tanh_phi, tanh_u, velocity, p)
    reported_v, reported_a = velocity, acceleration
    if p.body_reference:  # the velocity of a point on the body, not the COM's
        reported_v, reported_a = np.empty((steps + 1, m)), np.empty((steps + 1, m))
        for j in range(m):
            _body_point_samples(h, trans[j], tanh_phi[j], rot[j], tanh_u, velocity[:, j],
                                acceleration[:, j], p, lp, reported_v[:, j], reported_a[:, j])
    peak_v, peak_t, peak_k = np.empty(m), np.empty(m), np.zeros(m, dtype=np.int64)
    _sampled_peaks(reported_v, reported_a, h, peak_v, peak_t, peak_k)
    k_extremes = _force_extremes(thrust, drag, amass)
    for j in range(m):  # per-stroke summaries from the samples
        i = lo + j
        if peak_k[j] > 0:
            peak_v[j], peak_t[j] = _quintic_peak(reported_v[:, j], reported_a[:, j], peak_k[j],
                                                 peak_t[j], h)
        _write_summary(summary[i], p.duration, h, (peak_v[j], peak_t[j], reported_v[steps, j]), x[j],
                       thrust[:, j], drag[:, j], amass[:, j], k_extremes[:, j],
                       (imp_dt[j], imp_dr[j], imp_at[j], imp_ar[j], imp_bd[j]), imp_half[j])
        if with_work:
            joint_power = series[11:14, :, i] if keep_series else np.empty((3, 0))
            _write_work(summary[i], joint_power, h, trans[j], rot[j], tanh_phi[j], tanh_u,
                        velocity[:, j], acceleration[:, j], p, lp)
        else:
            summary[i, N_SUMMARY - len(WORK_SUMMARIES):] = np.nan
            if keep_series:
                series[11:14, :, i] = np.nan


@njit
def _write_series(series, lo, m, steps, h, trans, rot, tanh_phi, tanh_u, velocity, p):
    """The time series of strokes lo..lo+m-1 from their sampled velocities: the forces and
    the foot's state at each sample, and the displacement by the trapezoid-corrected
    (cubic Hermite) rule on (v, dv/dt)."""
    for j in range(m):
        i, x = lo + j, 0.0
        for k in range(steps + 1):
            s0 = foot_state_tanh(tanh_u[2 * k], tanh_phi[j], trans[j], rot[j], p)
            f = forces(velocity[k, j], s0[0], s0[1], s0[3], s0[4], s0[5], s0[6], p)
            if k > 0:
                x += 0.5 * h * (velocity[k - 1, j] + velocity[k, j]) + h * h / 12.0 * (
                    series[1, k - 1, i] - f[0])
            series[0, k, i], series[1, k, i], series[2, k, i] = velocity[k, j], f[0], x
            series[3, k, i], series[4, k, i], series[5, k, i] = f[1], f[2], f[3]
            series[6, k, i], series[7, k, i] = f[4], f[5]
            series[8, k, i], series[9, k, i], series[10, k, i] = s0[0], s0[3], s0[2]


@njit(inline="always")
def _rk4_step(v, s0, s1, s2, h, p):
    """One classical RK4 step from body velocity v, given the foot's state (`foot_state`) at
    the step's start, middle and end. Returns (next v, forces at the start, distance
    covered, impulses of the five force components), the last two by the same RK4 weights."""
    f1 = forces(v, s0[0], s0[1], s0[3], s0[4], s0[5], s0[6], p)
    v2 = v + 0.5 * h * f1[0]
    f2 = forces(v2, s1[0], s1[1], s1[3], s1[4], s1[5], s1[6], p)
    v3 = v + 0.5 * h * f2[0]
    f3 = forces(v3, s1[0], s1[1], s1[3], s1[4], s1[5], s1[6], p)
    v4 = v + h * f3[0]
    f4 = forces(v4, s2[0], s2[1], s2[3], s2[4], s2[5], s2[6], p)
    w = h / 6.0
    impulses = (w * (f1[1] + 2.0 * f2[1] + 2.0 * f3[1] + f4[1]), w * (f1[2] + 2.0 * f2[2] + 2.0 * f3[2] + f4[2]),
                w * (f1[3] + 2.0 * f2[3] + 2.0 * f3[3] + f4[3]), w * (f1[4] + 2.0 * f2[4] + 2.0 * f3[4] + f4[4]),
                w * (f1[5] + 2.0 * f2[5] + 2.0 * f3[5] + f4[5]))
    return (v + w * (f1[0] + 2.0 * f2[0] + 2.0 * f3[0] + f4[0]), f1,
            w * (v + 2.0 * v2 + 2.0 * v3 + v4), impulses)


@njit(inline="always")
def _store_step(j, v, v_next, f1, dx, d_imp, v_k, a_k, thrust_k, drag_k, amass_k,
                x, imp_dt, imp_dr, imp_at, imp_ar, imp_bd):
    """Record stroke j's sample at the step's start and advance its state."""
    v_k[j], a_k[j] = v[j], f1[0]
    drag_k[j], amass_k[j] = f1[1] + f1[2], f1[3] + f1[4]
    thrust_k[j] = f1[1] + f1[2] + f1[3] + f1[4]
    x[j] += dx
    imp_dt[j] += d_imp[0]
    imp_dr[j] += d_imp[1]
    imp_at[j] += d_imp[2]
    imp_ar[j] += d_imp[3]
    imp_bd[j] += d_imp[4]
    v[j] = v_next


@njit
def _advance_many(m, steps, h, tanh_u, tanh_phi, trans, rot, v, p, velocity, acceleration, thrust,
                  drag, amass, x, imp_half, imp_dt, imp_dr, imp_at, imp_ar, imp_bd):
    """The RK4 steps of m strokes, the strokes in the inner loop (vectorized across them)."""
    for k in range(steps):
        if k == steps // 2:
            imp_half[:] = imp_dt + imp_dr + imp_at + imp_ar
        tu0, tu1, tu2 = tanh_u[2 * k], tanh_u[2 * k + 1], tanh_u[2 * k + 2]
        v_k, a_k, thrust_k, drag_k, amass_k = velocity[k], acceleration[k], thrust[k], drag[k], amass[k]
        for j in range(m):
            tp, V, W = tanh_phi[j], trans[j], rot[j]
            v_next, f1, dx, d_imp = _rk4_step(v[j], foot_state_tanh(tu0, tp, V, W, p),
                                              foot_state_tanh(tu1, tp, V, W, p),
                                              foot_state_tanh(tu2, tp, V, W, p), h, p)
            _store_step(j, v, v_next, f1, dx, d_imp, v_k, a_k, thrust_k, drag_k, amass_k,
                        x, imp_dt, imp_dr, imp_at, imp_ar, imp_bd)


@njit
def _advance_one(m, steps, h, tanh_u, tanh_phi, trans, rot, v, p, velocity, acceleration, thrust,
                 drag, amass, x, imp_half, imp_dt, imp_dr, imp_at, imp_ar, imp_bd):
    """`_advance_many` for one stroke (an env step): a scalar loop that carries the foot's
    state from the end of one step to the start of the next, instead of recomputing it."""
    tp, V, W = tanh_phi[0], trans[0], rot[0]
    s_end = foot_state_tanh(tanh_u[0], tp, V, W, p)
    for k in range(steps):
        if k == steps // 2:
            imp_half[0] = imp_dt[0] + imp_dr[0] + imp_at[0] + imp_ar[0]
        s_start = s_end
        s_mid = foot_state_tanh(tanh_u[2 * k + 1], tp, V, W, p)
        s_end = foot_state_tanh(tanh_u[2 * k + 2], tp, V, W, p)
        v_next, f1, dx, d_imp = _rk4_step(v[0], s_start, s_mid, s_end, h, p)
        _store_step(0, v, v_next, f1, dx, d_imp, velocity[k], acceleration[k], thrust[k], drag[k],
                    amass[k], x, imp_dt, imp_dr, imp_at, imp_ar, imp_bd)


def _integrate_strokes(trans, rot, phi, v0, p_values, lp_values, steps, keep_series, with_work,
                       chunks):
    """Summaries (n, N_SUMMARY) and series (N_CHANNELS, steps + 1, n or 0) of n strokes, in
    `chunks` contiguous blocks (one per thread in the parallel build). The parameters come
    as plain tuples, which numba's dispatcher types several times faster than NamedTuples."""
    p, lp = Parameters(*p_values), LegParameters(*lp_values)
    n = trans.shape[0]
    h = p.duration / steps
    summary = np.empty((n, N_SUMMARY))
    series = np.empty((N_CHANNELS, steps + 1, n if keep_series else 0))
    # tanh(u) on the half-step grid, shared by every stroke (MODEL.md §2: u(t)).
    tanh_u = np.tanh(np.pi * (0.5 * h * np.arange(2 * steps + 1) - 0.5 * p.duration) / p.duration)
    bounds = np.linspace(0, n, chunks + 1).astype(np.int64)
    for c in numba.prange(chunks):
        _integrate_chunk(bounds[c], bounds[c + 1], trans, rot, phi, v0, p, lp, steps, keep_series,
                         with_work, tanh_u, series, summary)
    return summary, series


@njit
def _sampled_peaks(velocity, acceleration, h, peak_v, peak_t, peak_k):
    """Largest velocity of each stroke (columns of `velocity`, `acceleration`) and its time:
    the best sample, or a maximum between samples k-1 and k located on the cubic Hermite
    interpolant where dv/dt falls through zero (then peak_k = k, for `_quintic_peak`; else
    0). Strokes in the inner loop (vectorized)."""
    peak_v[:], peak_t[:] = velocity[0], 0.0
    for k in range(1, velocity.shape[0]):
        v0, a0, v1, a1 = velocity[k - 1], acceleration[k - 1], velocity[k], acceleration[k]
        for j in range(peak_v.shape[0]):
            if v1[j] > peak_v[j]:
                peak_v[j], peak_t[j], peak_k[j] = v1[j], k * h, 0
            between, offset = _hermite_peak(v0[j], a0[j], v1[j], a1[j], h)
            if between > peak_v[j]:
                peak_v[j], peak_t[j], peak_k[j] = between, (k - 1) * h + offset, k


@njit
def _quintic_peak(velocity, acceleration, k, t_estimate, h):
    """(value, time) of the maximum between samples k-1 and k on the quintic Hermite
    interpolant of (v, dv/dt) through samples k-1, k, k+1 (k-2, k-1, k at the stroke's end),
    starting from the cubic's `t_estimate`: error O(h^6) where the cubic's is O(h^4), which
    would otherwise set the step count needed for the 1e-5 accuracy target.

    P(s) = sum c_i s^i on s = t/h - centre matches v and h dv/dt at s = -1, 0, 1. Its slope
    is h dv/dt at the samples, so it falls through zero between k-1 and k; Newton steps on
    P'(s) = 0, kept inside that bracket by bisection, find it. The samples depend on the
    bracket alone, so the peak stays a smooth function of the stroke and the morphology
    (the calibration differentiates it) as the maximum crosses a sample."""
    centre = min(k, velocity.shape[0] - 2)
    v_before, v_mid, v_after = velocity[centre - 1], velocity[centre], velocity[centre + 1]
    d_before, d_mid, d_after = h * acceleration[centre - 1], h * acceleration[centre], h * acceleration[centre + 1]
    even = 0.5 * (v_after + v_before) - v_mid  # c2 + c4
    odd = 0.5 * (v_after - v_before) - d_mid  # c3 + c5
    even_slope = 0.5 * (d_after - d_before)  # 2 c2 + 4 c4
    odd_slope = 0.5 * (d_after + d_before) - d_mid  # 3 c3 + 5 c5
    c1, c4, c5 = d_mid, 0.5 * even_slope - even, 0.5 * (odd_slope - 3.0 * odd)
    c2, c3 = even - c4, odd - c5
    lo, hi = float(k - 1 - centre), float(k - centre)
    s = min(max(t_estimate / h - centre, lo), hi)
    for _ in range(40):  # bisection alone would need about 40 halvings
        slope = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))
        if slope > 0.0:
            lo = s
        else:
            hi = s
        curvature = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))
        newton = s - slope / curvature if curvature < 0.0 else lo - 1.0
        step = (newton if lo <= newton <= hi else 0.5 * (lo + hi)) - s
        s += step
        if abs(step) < 1e-13:
            break
    value = v_mid + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    return value, (centre + s) * h


@njit
def _force_extremes(thrust, drag, amass):
    """Sample indices (4, strokes) of each stroke's largest and smallest thrust and largest
    drag and added-mass thrusts, the first of equals as np.argmax; strokes in the inner loop."""
    m = thrust.shape[1]
    k_extremes = np.zeros((4, m), dtype=np.int64)
    thrust_max, thrust_min, drag_max, amass_max = thrust[0].copy(), thrust[0].copy(), drag[0].copy(), amass[0].copy()
    for k in range(1, thrust.shape[0]):
        for j in range(m):
            if thrust[k, j] > thrust_max[j]:
                thrust_max[j], k_extremes[0, j] = thrust[k, j], k
            if thrust[k, j] < thrust_min[j]:
                thrust_min[j], k_extremes[1, j] = thrust[k, j], k
            if drag[k, j] > drag_max[j]:
                drag_max[j], k_extremes[2, j] = drag[k, j], k
            if amass[k, j] > amass_max[j]:
                amass_max[j], k_extremes[3, j] = amass[k, j], k
    return k_extremes


@njit
def _hermite_peak(v0, a0, v1, a1, h):
    """Largest value (and its offset) of the cubic Hermite interpolant of (v, dv/dt) on one
    step, where dv/dt falls through zero inside it; (-inf, 0) where it does not."""
    if not (a0 > 0.0 and a1 <= 0.0):
        return -np.inf, 0.0
    s = a0 / (a0 - a1)
    value = (v0 * (1 + 2 * s) * (1 - s) ** 2 + h * a0 * s * (1 - s) ** 2
             + v1 * s * s * (3 - 2 * s) - h * a1 * s * s * (1 - s))
    return value, s * h


@njit
def _leg_momentum(t, trans, state, p, lp):
    """Forward momentum of both legs relative to the body and its rate (kg m/s, N), from
    the segments' centres of mass (MODEL.md §7: the legs swing aft as the body surges)."""
    theta, omega, domega = state[2], state[3], state[7]
    px, py, vx, vy, ax, ay = ankle_path(t, p.duration, trans, p.lateral_ratio,
                                        lp.ankle_start_forward, lp.ankle_start_lateral)
    phi1, phi2, w1, w2, alpha1, alpha2, _ = two_link_inverse_kinematics(
        px, py, vx, vy, ax, ay, lp.thigh_length, lp.shank_length)
    s1, c1, s2, c2 = np.sin(phi1), np.cos(phi1), np.sin(phi2), np.cos(phi2)
    l1, l2, r3 = lp.thigh_length, lp.shank_length, lp.foot_com
    knee_v, knee_a = -l1 * s1 * w1, -l1 * (c1 * w1 * w1 + s1 * alpha1)
    v_thigh, a_thigh = 0.5 * knee_v, 0.5 * knee_a
    v_shank = knee_v - 0.5 * l2 * s2 * w2
    a_shank = knee_a - 0.5 * l2 * (c2 * w2 * w2 + s2 * alpha2)
    v_foot = vx - r3 * np.sin(theta) * omega
    a_foot = ax - r3 * (np.cos(theta) * omega * omega + np.sin(theta) * domega)
    momentum = lp.thigh_mass * v_thigh + lp.shank_mass * v_shank + lp.foot_mass * v_foot
    rate = lp.thigh_mass * a_thigh + lp.shank_mass * a_shank + lp.foot_mass * a_foot
    return 2.0 * momentum, 2.0 * rate


@njit
def _body_point_samples(h, trans, tanh_phi, rot, tanh_u, velocity, acceleration, p, lp,
                        out_velocity, out_acceleration):
    """Velocity and acceleration of a point on the body at the samples, into `out_*`: the
    COM's less the legs' share, v - P_legs / m (the COM does not move when the legs swing
    aft alone)."""
    for k in range(velocity.shape[0]):
        momentum, rate = _leg_momentum(k * h, trans, foot_state_tanh(tanh_u[2 * k], tanh_phi, trans, rot, p), p, lp)
        out_velocity[k] = velocity[k] - momentum / p.body_mass
        out_acceleration[k] = acceleration[k] - rate / p.body_mass


@njit
def _write_work(out, joint_power, h, trans, rot, tanh_phi, tanh_u, velocity, acceleration, p, lp):
    """Joint work of both legs by Simpson's rule over the samples, and COM work (§5); the
    joint powers go to `joint_power` (3, steps + 1) unless it is empty (series not kept)."""
    steps = velocity.shape[0] - 1
    leg_params = (lp.thigh_mass, lp.shank_mass, lp.foot_mass, lp.thigh_inertia,
                  lp.shank_inertia, lp.foot_inertia, lp.thigh_length, lp.shank_length, lp.foot_com)
    work_hip = work_knee = work_ankle = work_int = work_ext = work_hyd = 0.0
    extension_max = 0.0
    for k in range(steps + 1):
        weight = h / 3.0 * (1.0 if k == 0 or k == steps else (4.0 if k % 2 == 1 else 2.0))
        v, a = velocity[k], acceleration[k]
        v_t, dv_t, theta, omega, sin_theta, _, _, domega = foot_state_tanh(tanh_u[2 * k], tanh_phi, trans, rot, p)
        px, py, vx, vy, ax, ay = ankle_path(k * h, p.duration, trans, p.lateral_ratio,
                                            lp.ankle_start_forward, lp.ankle_start_lateral)
        phi1, phi2, w1, w2, alpha1, alpha2, extension = two_link_inverse_kinematics(
            px, py, vx, vy, ax, ay, lp.thigh_length, lp.shank_length)
        extension_max = max(extension_max, extension)
        n_foot, q_foot = foot_normal_load(v_t - v, omega, dv_t - a, domega, sin_theta,
                                          p.base_half_width, p.tip_half_width, p.foot_length,
                                          p.density, p.foot_drag_coefficient * p.drag_feet / 2.0)
        # Normal velocity and acceleration of each segment's proximal end (hip, knee),
        # absolute: the body's motion along x plus the leg's own.
        s1, c1, s2, c2 = np.sin(phi1), np.cos(phi1), np.sin(phi2), np.cos(phi2)
        l1 = lp.thigh_length
        knee_vx, knee_vy = v - l1 * w1 * s1, l1 * w1 * c1
        knee_ax = a + l1 * (-alpha1 * s1 - w1 * w1 * c1)
        knee_ay = l1 * (alpha1 * c1 - w1 * w1 * s1)
        n_thigh, q_thigh = cylinder_normal_load(-v * s1, w1, -a * s1, alpha1, lp.thigh_radius,
                                                l1, p.density, lp.segment_drag_coefficient)
        n_shank, q_shank = cylinder_normal_load(
            -knee_vx * s2 + knee_vy * c2, w2, -knee_ax * s2 + knee_ay * c2, alpha2,
            lp.shank_radius, lp.shank_length, p.density, lp.segment_drag_coefficient)
        parts = joint_moments(
            a, (phi1, phi2, theta, w1, w2, omega, alpha1, alpha2, domega, px, py, ax, ay),
            (n_foot, q_foot, n_thigh, q_thigh, n_shank, q_shank), leg_params)
        (int_hip, int_knee, int_ankle), (ext_hip, ext_knee, ext_ankle), (hyd_hip, hyd_knee, hyd_ankle) = parts
        # Power of both legs; a joint's rate is its distal minus its proximal segment's.
        r_hip, r_knee, r_ankle = 2.0 * w1, 2.0 * (w2 - w1), 2.0 * (omega - w2)
        p_int = r_hip * int_hip + r_knee * int_knee + r_ankle * int_ankle
        p_ext = r_hip * ext_hip + r_knee * ext_knee + r_ankle * ext_ankle
        p_hyd = r_hip * hyd_hip + r_knee * hyd_knee + r_ankle * hyd_ankle
        p_hip = r_hip * (int_hip + ext_hip + hyd_hip)
        p_knee = r_knee * (int_knee + ext_knee + hyd_knee)
        p_ankle = r_ankle * (int_ankle + ext_ankle + hyd_ankle)
        work_int, work_ext, work_hyd = work_int + weight * p_int, work_ext + weight * p_ext, work_hyd + weight * p_hyd
        work_hip, work_knee, work_ankle = work_hip + weight * p_hip, work_knee + weight * p_knee, work_ankle + weight * p_ankle
        if joint_power.shape[1] > 0:
            joint_power[0, k], joint_power[1, k], joint_power[2, k] = p_hip, p_knee, p_ankle
    joint_work = work_hip + work_knee + work_ankle
    # COM work: mean net force on the body over the stroke times the distance covered.
    com_work = (out[13] + out[22]) / p.duration * out[4]
    j = N_SUMMARY - len(WORK_SUMMARIES)
    out[j], out[j + 1] = com_work, joint_work
    out[j + 2] = com_work / joint_work if joint_work > 0.0 else 0.0
    out[j + 3], out[j + 4], out[j + 5] = work_hip, work_knee, work_ankle
    out[j + 6], out[j + 7], out[j + 8] = work_int, work_ext, work_hyd
    out[j + 9] = extension_max


@njit
def _write_summary(out, duration, h, peak, distance, thrust, drag, amass, k_extremes, impulse,
                   impulse_first_half):
    """Fill one row of SUMMARIES, in its order; `peak` is (peak velocity, its time, glide
    velocity), `k_extremes` the samples of `_force_extremes`."""
    peak_v, peak_t, glide_v = peak
    k_max, k_min = k_extremes[0], k_extremes[1]
    dt_max, thrust_max = _sampled_extremum(thrust, k_max, 1.0, h)
    dt_min, minus_thrust_min = _sampled_extremum(thrust, k_min, -1.0, h)
    out[0], out[1], out[2] = peak_v, peak_t, glide_v
    out[3] = 100.0 * (peak_v - glide_v) / peak_v if peak_v > 0.0 else 0.0
    out[4] = distance
    out[5], out[6] = thrust_max, k_max * h + dt_max
    out[7] = out[6] / duration
    out[8], out[9] = max(minus_thrust_min, 0.0), k_min * h + dt_min
    out[10] = out[9] / duration
    out[11] = _sampled_extremum(drag, k_extremes[2], 1.0, h)[1]
    out[12] = _sampled_extremum(amass, k_extremes[3], 1.0, h)[1]
    drag_t, drag_r, amass_t, amass_r = impulse[0], impulse[1], impulse[2], impulse[3]
    total = drag_t + drag_r + amass_t + amass_r
    out[13], out[14], out[15] = total, drag_t + amass_t, drag_r + amass_r
    out[16], out[17] = drag_t + drag_r, amass_t + amass_r
    out[18], out[19], out[20], out[21], out[22] = drag_t, drag_r, amass_t, amass_r, impulse[4]
    out[23], out[24] = impulse_first_half, total - impulse_first_half


def _clone(func, name):
    """A copy of `func` under another name: numba's on-disk cache keys on the name, and the
    serial and parallel builds of one kernel must not share a cache entry."""
    clone = types.FunctionType(func.__code__, func.__globals__, name)
    clone.__qualname__ = name
    return clone


_integrate_chunk = njit(_integrate_chunk)
# The same driver compiled twice: threads pay off only for batches of many strokes.
_integrate_serial = njit(_integrate_strokes)
_integrate_parallel = njit(parallel=True)(
    _clone(_integrate_strokes, "_integrate_strokes_parallel"))
PARALLEL_MIN_STROKES = 64


def integrate_strokes(trans, rot, phi, v0, p_values, lp_values, steps, keep_series, with_work):
    """Summaries (n, N_SUMMARY) and series (N_CHANNELS, steps + 1, n or 0) of n strokes;
    `p_values`, `lp_values`: `Parameters` and `LegParameters` as plain tuples."""
    if trans.shape[0] >= PARALLEL_MIN_STROKES:
        return _integrate_parallel(trans, rot, phi, v0, p_values, lp_values, steps, keep_series,
                                   with_work, numba.get_num_threads())
    return _integrate_serial(trans, rot, phi, v0, p_values, lp_values, steps, keep_series, with_work, 1)


def glide(v, duration, p):
    """Passive glide under body drag alone, feet tucked (MODEL.md §4 with T = 0).

    m (1 + C_amass) dv/dt = -k v|v|, k = rho A C_D,body / 2, in closed form:
    v(t) = v / (1 + k |v| t / m_eff), distance m_eff / k * sign(v) ln(1 + k |v| t / m_eff).
    Elementwise. Returns (velocity at the end, distance).
    """
    m_eff = p.body_mass * (1.0 + p.body_added_mass_coefficient)
    k = 0.5 * p.density * p.frontal_area * p.body_drag_coefficient
    growth = k * np.abs(v) * duration / m_eff
    if k == 0.0:
        return v + 0.0 * growth, v * duration
    return v / (1.0 + growth), m_eff / k * np.sign(v) * np.log1p(growth)


def reference_stroke(p, trans, rot, phi, v0, rtol=1e-10, atol=1e-13):
    """One stroke by `solve_ivp` (DOP853): (peak velocity, its time, glide velocity, distance).

    Interior maxima of v are located by an event on dv/dt = 0 (falling); the ends of the
    stroke are candidates too.
    """
    def rhs(t, y):
        v_t, dv_t, _, omega, sin_theta, m11, amass_rot, _ = foot_state(t, trans, rot, phi, p)
        return (forces(y[0], v_t, dv_t, omega, sin_theta, m11, amass_rot, p)[0], y[0])

    def falling_acceleration(t, y):
        return rhs(t, y)[0]

    falling_acceleration.direction = -1.0
    sol = solve_ivp(rhs, (0.0, p.duration), [float(v0), 0.0], method="DOP853",
                    rtol=rtol, atol=atol, events=falling_acceleration)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    times = np.concatenate([[0.0, p.duration], sol.t_events[0]])
    values = np.concatenate([[v0, sol.y[0, -1]], sol.y_events[0].reshape(-1, 2)[:, 0]])
    best = np.argmax(values)
    return values[best], times[best], sol.y[0, -1], sol.y[1, -1]
