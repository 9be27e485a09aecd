"""Extrema located between samples (docs/numerics.md §2).

The integrator samples each stroke at its RK4 steps; the peak velocity and the force peaks
lie between samples in general. The velocity's maximum is bracketed on the cubic Hermite
interpolant of (v, dv/dt) and refined on the quintic Hermite through three samples (error
O(h^6), as accurate as the trajectory); the force extrema, whose derivatives are not
sampled, on the quartic through five samples. The functions here work on the columns of
(samples, strokes) arrays, one column a stroke.
"""

from typing import NamedTuple

import numpy as np

from ..compile.jit import njit


@njit
def hermite_peak(v0, a0, v1, a1, h):
    """Largest value (and its offset) of the cubic Hermite interpolant of (v, dv/dt) on one
    step, where dv/dt falls through zero inside it; (-inf, 0) where it does not."""
    if not (a0 > 0.0 and a1 <= 0.0):
        return -np.inf, 0.0
    s = a0 / (a0 - a1)
    value = (
        v0 * (1 + 2 * s) * (1 - s) ** 2
        + h * a0 * s * (1 - s) ** 2
        + v1 * s * s * (3 - 2 * s)
        - h * a1 * s * s * (1 - s)
    )
    return value, s * h


@njit
def sampled_peaks(velocity, acceleration, h, peak_v, peak_t, peak_k):
    """Largest velocity of each stroke (columns of `velocity`, `acceleration`; `h` the
    strokes' steps) and its time: the best sample, or a maximum between samples k-1 and k
    located on the cubic Hermite interpolant where dv/dt falls through zero (then peak_k =
    k, for `quintic_peak`; else 0). Strokes in the inner loop, vectorized: every store is
    unconditional (a select)."""
    peak_v[:], peak_t[:] = velocity[0], 0.0
    for k in range(1, velocity.shape[0]):
        v0, a0, v1, a1 = velocity[k - 1], acceleration[k - 1], velocity[k], acceleration[k]
        for j in range(peak_v.shape[0]):
            above = v1[j] > peak_v[j]
            best_v = v1[j] if above else peak_v[j]
            best_t = k * h[j] if above else peak_t[j]
            best_k = 0 if above else peak_k[j]
            between, offset = hermite_peak(v0[j], a0[j], v1[j], a1[j], h[j])
            above = between > best_v
            peak_v[j] = between if above else best_v
            peak_t[j] = (k - 1) * h[j] + offset if above else best_t
            peak_k[j] = k if above else best_k


@njit
def quintic_peak(velocity, acceleration, j, k, t_estimate, h):
    """(value, time) of stroke j's maximum (column j of (samples, strokes) arrays, indexed:
    a view of the column would count a reference) between samples k-1 and k on the quintic
    Hermite interpolant of (v, dv/dt) through samples k-1, k, k+1 (k-2, k-1, k at the
    stroke's end), starting from the cubic's `t_estimate`: error O(h^6) where the cubic's
    is O(h^4), which would otherwise set the step count needed for the 1e-5 accuracy target.

    P(s) = sum c_i s^i on s = t/h - centre matches v and h dv/dt at s = -1, 0, 1. Its slope
    is h dv/dt at the samples, so it falls through zero between k-1 and k; Newton steps on
    P'(s) = 0, kept inside that bracket by bisection, find it. The samples depend on the
    bracket alone, so the peak stays a smooth function of the stroke and the morphology
    (the calibration differentiates it) as the maximum crosses a sample."""
    centre = min(k, velocity.shape[0] - 2)
    v_before, v_mid, v_after = (
        velocity[centre - 1, j],
        velocity[centre, j],
        velocity[centre + 1, j],
    )
    d_before, d_mid, d_after = (
        h * acceleration[centre - 1, j],
        h * acceleration[centre, j],
        h * acceleration[centre + 1, j],
    )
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
def _largest_samples(y, sign, k_largest):
    """Sample index of the largest sign * y of each stroke (column), the first of equals as
    np.argmax, into `k_largest`; strokes in the inner loop, vectorized (selects only)."""
    largest = sign * y[0]
    k_largest[:] = 0
    for k in range(1, y.shape[0]):
        for j in range(y.shape[1]):
            value = sign * y[k, j]
            above = value > largest[j]
            largest[j] = value if above else largest[j]
            k_largest[j] = k if above else k_largest[j]


# The rows of `force_extremes`' results: extremes[EXTREMUM.drag_min, j].
ExtremumIndex = NamedTuple(
    "ExtremumIndex",
    [
        (name, int)
        for name in (
            "thrust_max",
            "thrust_min",
            "drag_max",
            "added_mass_max",
            "drag_min",
            "added_mass_min",
        )
    ],
)
EXTREMUM = ExtremumIndex(*range(6))


@njit
def force_extremes(thrust, drag, amass, h):
    """Each stroke's largest and smallest thrust, drag thrust and added-mass thrust
    (columns of the (samples, strokes) arrays; `h` the strokes' steps): their samples (6,
    strokes; rows as `EXTREMUM`), the first of equals as np.argmax, and, located between
    samples by `sampled_extrema`, their offsets in time from those samples and their values
    (6, strokes; the minima negated). One pass per extremum: a loop that tracked all six
    would write too many arrays for LLVM to vectorize it."""
    m = thrust.shape[1]
    k_extremes = np.empty((6, m), dtype=np.int64)
    offsets, values = np.empty((6, m)), np.empty((6, m))
    scratch, state = np.zeros((9, m)), np.empty(m, dtype=np.int8)
    _largest_samples(thrust, 1.0, k_extremes[EXTREMUM.thrust_max])
    _largest_samples(thrust, -1.0, k_extremes[EXTREMUM.thrust_min])
    _largest_samples(drag, 1.0, k_extremes[EXTREMUM.drag_max])
    _largest_samples(amass, 1.0, k_extremes[EXTREMUM.added_mass_max])
    _largest_samples(drag, -1.0, k_extremes[EXTREMUM.drag_min])
    _largest_samples(amass, -1.0, k_extremes[EXTREMUM.added_mass_min])
    for row, y, sign in (
        (EXTREMUM.thrust_max, thrust, 1.0),
        (EXTREMUM.thrust_min, thrust, -1.0),
        (EXTREMUM.drag_max, drag, 1.0),
        (EXTREMUM.added_mass_max, amass, 1.0),
        (EXTREMUM.drag_min, drag, -1.0),
        (EXTREMUM.added_mass_min, amass, -1.0),
    ):
        sampled_extrema(y, k_extremes[row], sign, h, offsets[row], values[row], scratch, state)
    return k_extremes, offsets, values


@njit
def sampled_extrema(y, k_largest, sign, h, offset, value, scratch, state):
    """(offset in time from sample k, value) of the maximum of sign * y near its largest
    sample k = `k_largest[j]`, for each stroke j (column j of y, step h[j]), into `offset`
    and `value`: on the quartic through the five samples around k (k's neighbours at the
    ends of the stroke), error O(h^4) in time and O(h^5) in value where a parabola's are
    O(h^2) and O(h^3); sign * y[k] itself at an end. Newton steps from the parabola's
    vertex, within a sample of k (where the samples put the maximum); the vertex where they
    fail.

    The quartics are set up stroke by stroke; then the Newton steps of all strokes advance
    together, strokes in the inner loop (vectorized: selects only), where each stroke's own
    loop would be a chain of dependent divisions. Each stroke stops where its own loop
    would, so that it gives the same bits in any batch. `scratch` (9, strokes; zeros at
    first, so that no stroke's discarded steps run on denormal garbage) and `state`
    (strokes,) int8 are work space, allocated by the caller once for several calls (a
    single stroke, an env step, pays for every allocation)."""
    last, m = y.shape[0] - 1, y.shape[1]
    # Each stroke's quartic, Newton iterate and fallback: rows of w, indexed, since a view
    # of each row would count a reference per row and call.
    a1, a2, a3, a4, s, at_centre, centre_offset, vertex_offset, vertex_value = range(9)
    w = scratch
    state[:] = 0  # found in the set-up, or one of:
    stepping, converged, at_vertex = 1, 2, 3  # Newton steps to take, taken, failed
    left = 0  # strokes stepping
    for j in range(m):
        k = k_largest[j]
        if k == 0 or k == last:
            offset[j], value[j] = 0.0, sign * y[k, j]
            continue
        before, at, after = sign * y[k - 1, j], sign * y[k, j], sign * y[k + 1, j]
        curvature = before - 2.0 * at + after
        if curvature >= 0.0:
            offset[j], value[j] = 0.0, at
            continue
        vertex = 0.5 * (before - after) / curvature  # parabola through k-1, k, k+1
        w[vertex_offset, j], w[vertex_value, j] = (
            vertex * h[j],
            at - 0.25 * (before - after) * vertex,
        )
        c = min(max(k, 2), last - 2)  # quartic P(s) = sum a_i s^i through samples c-2..c+2
        f_mm, f_m, f_0, f_p, f_pp = (
            sign * y[c - 2, j],
            sign * y[c - 1, j],
            sign * y[c, j],
            sign * y[c + 1, j],
            sign * y[c + 2, j],
        )
        w[a1, j] = (f_mm - 8.0 * f_m + 8.0 * f_p - f_pp) * (1.0 / 12.0)
        w[a2, j] = (-f_mm + 16.0 * f_m - 30.0 * f_0 + 16.0 * f_p - f_pp) * (1.0 / 24.0)
        w[a3, j] = (-f_mm + 2.0 * f_m - 2.0 * f_p + f_pp) * (1.0 / 12.0)
        w[a4, j] = (f_mm - 4.0 * f_m + 6.0 * f_0 - 4.0 * f_p + f_pp) * (1.0 / 24.0)
        w[at_centre, j], w[centre_offset, j], w[s, j] = f_0, k - c, k - c + vertex
        state[j], left = stepping, left + 1
    for _ in range(8):  # quadratic convergence from the vertex: about 3 steps
        if left == 0:
            break
        left = 0
        for j in range(m):
            slope = w[a1, j] + w[s, j] * (
                2.0 * w[a2, j] + w[s, j] * (3.0 * w[a3, j] + w[s, j] * 4.0 * w[a4, j])
            )
            bend = 2.0 * w[a2, j] + w[s, j] * (6.0 * w[a3, j] + w[s, j] * 12.0 * w[a4, j])
            step = slope / bend
            moves = state[j] == stepping and bend < 0.0
            w[s, j] = w[s, j] - step if moves else w[s, j]
            fails = state[j] == stepping and not bend < 0.0
            done = moves and abs(step) < 1e-13
            state[j] = at_vertex if fails else (converged if done else state[j])
            left += 1 if state[j] == stepping else 0
    for j in range(m):
        if state[j] == 0:
            continue
        shift = w[s, j] - w[centre_offset, j]
        if state[j] == at_vertex or not abs(shift) <= 1.0:
            offset[j], value[j] = w[vertex_offset, j], w[vertex_value, j]
        else:
            offset[j] = shift * h[j]
            value[j] = w[at_centre, j] + w[s, j] * (
                w[a1, j] + w[s, j] * (w[a2, j] + w[s, j] * (w[a3, j] + w[s, j] * w[a4, j]))
            )
