"""The batched fixed-step RK4 integrator of the equation of motion (docs/numerics.md §1).

`integrate_strokes` advances a batch of strokes with classical RK4, compiled by numba: the
time steps in the outer loop and the strokes in the inner one, over arrays of strokes
(structure of arrays), so that the compiler vectorizes across strokes; large batches are
split into contiguous chunks, one per thread. Distance and the impulse of every thrust
component are extra quadrature states of the same RK4 stages. From the samples, the peaks
are located between them (`frog_env.kernel.peaks`), the summaries written by name
(`frog_env.kernel.fields`), and the joint work integrated (`frog_env.kernel.work`).

Shapes: the kernel takes 1-D arrays of strokes (n,) and returns summaries (n, N_SUMMARY) and
time series (N_CHANNELS, steps + 1, n); `frog_env.model` reshapes to the caller's batch.
"""

import types

import numpy as np

from ..compile import precompiled
from ..compile.jit import njit, out_of_memory, prange, thread_count
from ..physics.leg import LegParameters
from . import work
from .builds import hydrodynamics, kinematics
from .dynamics import (
    Parameters,
    foot_state,
    forces,
    step_length,
    stroke_leg_parameters,
    stroke_parameters,
)
from .fields import N_CHANNELS, N_SUMMARY
from .outputs import (
    IMPULSE,
    SAMPLE,
    WORK_CHANNEL_ROWS,
    WORK_COLUMNS,
    Sample,
    body_point_samples,
    first_non_finite,
    write_series,
    write_summary,
)
from .peaks import force_extremes, quintic_peak, sampled_peaks

PARALLEL_MIN_STROKES = 64  # threads pay off only for batches of many strokes


@njit(inline="always")
def _rk4_sum(a, b, c, d):
    return a + 2.0 * b + 2.0 * c + d


@njit(inline="always")
def _sample(v, f):
    """The `Sample` kept at body velocity v with the forces `f` there."""
    thrust, drag, added_mass, _, _ = hydrodynamics.thrust_parts(
        f.drag_translational, f.drag_rotational, f.added_mass_translational, f.added_mass_rotational
    )
    return Sample(v, f.acceleration, thrust, drag, added_mass)


@njit(inline="always")
def _rk4_step(v, s0, s1, s2, h, p):
    """One classical RK4 step from body velocity v, given the foot's state at the step's
    start, middle and end. Returns (next v, the `Sample` at the start, distance covered,
    impulses of the five force components), the last two by the same RK4 weights."""
    f1 = forces(v, s0, p)
    v2 = v + 0.5 * h * f1.acceleration
    f2 = forces(v2, s1, p)
    v3 = v + 0.5 * h * f2.acceleration
    f3 = forces(v3, s1, p)
    v4 = v + h * f3.acceleration
    f4 = forces(v4, s2, p)
    w = h / 6.0
    impulses = (
        w
        * _rk4_sum(
            f1.drag_translational,
            f2.drag_translational,
            f3.drag_translational,
            f4.drag_translational,
        ),
        w
        * _rk4_sum(f1.drag_rotational, f2.drag_rotational, f3.drag_rotational, f4.drag_rotational),
        w
        * _rk4_sum(
            f1.added_mass_translational,
            f2.added_mass_translational,
            f3.added_mass_translational,
            f4.added_mass_translational,
        ),
        w
        * _rk4_sum(
            f1.added_mass_rotational,
            f2.added_mass_rotational,
            f3.added_mass_rotational,
            f4.added_mass_rotational,
        ),
        w * _rk4_sum(f1.body_drag, f2.body_drag, f3.body_drag, f4.body_drag),
    )
    v_next = v + w * _rk4_sum(f1.acceleration, f2.acceleration, f3.acceleration, f4.acceleration)
    return v_next, _sample(v, f1), w * _rk4_sum(v, v2, v3, v4), impulses


# The inlined functions below that take arrays only store into them: numba increfs the arrays
# an inlined function takes and decrefs them after it, and LLVM vectorizes the loop over strokes
# only if those calls are gone, which they are only if no call comes between the two
# (docs/numerics.md §3).
@njit(inline="always")
def _store_sample(samples, k, j, sample):
    """Stroke j's sample k."""
    samples[SAMPLE.velocity, k, j] = sample.velocity
    samples[SAMPLE.acceleration, k, j] = sample.acceleration
    samples[SAMPLE.thrust, k, j] = sample.thrust
    samples[SAMPLE.drag, k, j], samples[SAMPLE.added_mass, k, j] = sample.drag, sample.added_mass


@njit(inline="always")
def _store_step(j, k, step, samples, v, x, impulses):
    """Stroke j's RK4 step k (`_rk4_step`'s result): its sample k, and its velocity,
    distance and impulses advanced."""
    v_next, sample, dx, d_imp = step
    _store_sample(samples, k, j, sample)
    x[j] += dx
    impulses[IMPULSE.drag_translational, j] += d_imp[0]
    impulses[IMPULSE.drag_rotational, j] += d_imp[1]
    impulses[IMPULSE.added_mass_translational, j] += d_imp[2]
    impulses[IMPULSE.added_mass_rotational, j] += d_imp[3]
    impulses[IMPULSE.body_drag, j] += d_imp[4]
    v[j] = v_next


@njit
def _advance(
    steps, tanh_u, tanh_phi, trans, rot, v, p, table, samples, x, impulses, impulse_first_half
):
    """The RK4 steps of a chunk of strokes, samples 0..steps-1 written: the strokes in the
    inner loop (vectorized across them), or, for one stroke (an env step), a scalar loop of
    the same `_rk4_step` that carries the foot's state from one step's end to the next's
    start (in the vectorized loop, carrying it through memory costs more than recomputing
    it). Stroke j's parameters are `stroke_parameters(p, table, j)`."""
    m = v.shape[0]
    one = 0 if m == 1 else -1  # the single stroke's index, or none
    p_one = stroke_parameters(p, table, 0) if m == 1 else p
    s_end = foot_state(
        tanh_u[0],
        tanh_phi[one] if m == 1 else 0.0,
        trans[one] if m == 1 else 0.0,
        rot[one] if m == 1 else 0.0,
        p_one,
    )
    h_one = step_length(p_one, steps)
    for k in range(steps):
        if k == steps // 2:
            for j in range(m):
                impulse_first_half[j] = hydrodynamics.thrust_parts(
                    impulses[IMPULSE.drag_translational, j],
                    impulses[IMPULSE.drag_rotational, j],
                    impulses[IMPULSE.added_mass_translational, j],
                    impulses[IMPULSE.added_mass_rotational, j],
                )[0]
        tu0, tu1, tu2 = tanh_u[2 * k], tanh_u[2 * k + 1], tanh_u[2 * k + 2]
        if m == 1:
            tp, trans_j, rot_j = tanh_phi[0], trans[0], rot[0]
            s_start = s_end
            s_end = foot_state(tu2, tp, trans_j, rot_j, p_one)
            s_mid = foot_state(tu1, tp, trans_j, rot_j, p_one)
            step = _rk4_step(v[0], s_start, s_mid, s_end, h_one, p_one)
            _store_step(0, k, step, samples, v, x, impulses)
            continue
        for j in range(m):
            tp, trans_j, rot_j = tanh_phi[j], trans[j], rot[j]
            p_j = stroke_parameters(p, table, j)
            step = _rk4_step(
                v[j],
                foot_state(tu0, tp, trans_j, rot_j, p_j),
                foot_state(tu1, tp, trans_j, rot_j, p_j),
                foot_state(tu2, tp, trans_j, rot_j, p_j),
                step_length(p_j, steps),
                p_j,
            )
            _store_step(j, k, step, samples, v, x, impulses)


@njit
def _chunk_columns(table, lo, hi):
    """Columns lo..hi-1 of a per-stroke table, C-contiguous; None stays None."""
    if table is None:
        return table
    return table[:, lo:hi].copy()


@njit
def _integrate_chunk(
    lo,
    hi,
    trans_all,
    rot_all,
    phi_all,
    v0_all,
    p,
    lp,
    table_all,
    leg_table_all,
    steps,
    keep_series,
    with_work,
    tanh_u,
    series,
    summary,
):
    """RK4 over `steps` equal steps for strokes lo..hi-1 (see the module doc), on arrays
    local to the chunk; `series` (N_CHANNELS, steps + 1, n or 0) receives the time series
    when kept. Returns the chunk's first stroke with a non-finite result, or -1."""
    m = hi - lo
    trans, rot = trans_all[lo:hi].copy(), rot_all[lo:hi].copy()
    table, leg_table = _chunk_columns(table_all, lo, hi), _chunk_columns(leg_table_all, lo, hi)
    tanh_phi = np.tanh(phi_all[lo:hi])
    v = v0_all[lo:hi].copy()
    h = np.empty(m)  # each stroke's step
    for j in range(m):
        h[j] = step_length(stroke_parameters(p, table, j), steps)
    samples = np.empty((5, steps + 1, m))
    x, impulses, impulse_first_half = np.zeros(m), np.zeros((5, m)), np.zeros(m)
    _advance(
        steps, tanh_u, tanh_phi, trans, rot, v, p, table, samples, x, impulses, impulse_first_half
    )
    for j in range(m):  # the last sample, at the end of the stroke
        p_j = stroke_parameters(p, table, j)
        s = foot_state(tanh_u[2 * steps], tanh_phi[j], trans[j], rot[j], p_j)
        _store_sample(samples, steps, j, _sample(v[j], forces(v[j], s, p_j)))
    velocity, acceleration = samples[SAMPLE.velocity], samples[SAMPLE.acceleration]
    if keep_series:  # from the samples, recomputing the foot's state at each
        write_series(series, lo, steps, trans, rot, tanh_phi, tanh_u, velocity, p, table)
    reported_v, reported_a = velocity, acceleration
    if p.body_reference:  # the velocity of a point on the body, not the COM's
        reported_v, reported_a = np.empty((steps + 1, m)), np.empty((steps + 1, m))
        body_point_samples(
            tanh_u,
            trans,
            tanh_phi,
            rot,
            velocity,
            acceleration,
            p,
            table,
            lp,
            leg_table,
            reported_v,
            reported_a,
        )
    peak_v, peak_t, peak_k = np.empty(m), np.empty(m), np.zeros(m, dtype=np.int64)
    sampled_peaks(reported_v, reported_a, h, peak_v, peak_t, peak_k)
    thrust, drag, amass = samples[SAMPLE.thrust], samples[SAMPLE.drag], samples[SAMPLE.added_mass]
    extremes = force_extremes(thrust, drag, amass, h)
    for j in range(m):  # per-stroke summaries from the samples
        i = lo + j
        p_j = stroke_parameters(p, table, j)
        if peak_k[j] > 0:
            peak_v[j], peak_t[j] = quintic_peak(
                reported_v, reported_a, j, peak_k[j], peak_t[j], h[j]
            )
        write_summary(
            summary,
            i,
            p_j.duration,
            h[j],
            peak_v[j],
            peak_t[j],
            reported_v[steps, j],
            velocity[steps, j],
            x[j],
            extremes,
            j,
            impulses,
            impulse_first_half[j],
        )
        if with_work:
            work.write_stroke_work(
                summary[i],
                series,
                i,
                keep_series,
                h[j],
                trans[j],
                rot[j],
                tanh_phi[j],
                tanh_u,
                velocity[:, j],
                acceleration[:, j],
                p_j,
                stroke_leg_parameters(lp, leg_table, j),
            )
        else:
            for column in WORK_COLUMNS:
                summary[i, column] = np.nan
            if keep_series:
                for row in WORK_CHANNEL_ROWS:
                    series[row, :, i] = np.nan
    return first_non_finite(summary, series, lo, hi, with_work)  # in the thread, hot in cache


# Called, not written inline, by `_integrate_strokes`: in its parallel build numba would
# turn each array expression into a parallel region of its own, and under passive waiting
# every region costs a wake-up of the threads, 45-100 us (docs/numerics.md §9).
@njit
def _half_step_tanh_u(steps):
    """tanh(u) on the half-step grid: u is a function of the fraction of the stroke alone,
    so one table serves every stroke, whatever its duration."""
    return np.tanh(kinematics.stroke_clock(0.5 * np.arange(2 * steps + 1) / steps, 1.0))


@njit
def _chunk_bounds(n, chunks):
    """The first stroke of each of `chunks` contiguous blocks of n, then n."""
    return np.linspace(0, n, chunks + 1).astype(np.int64)


def _integrate_strokes(
    trans,
    rot,
    phi,
    v0,
    p_values,
    lp_values,
    table,
    leg_table,
    steps,
    keep_series,
    with_work,
    chunks,
):
    """Summaries (n, N_SUMMARY) and series (N_CHANNELS, steps + 1, n or 0) of n strokes, in
    `chunks` contiguous blocks (one per thread in the parallel build). The parameters come
    as plain tuples, which numba's dispatcher types several times faster than NamedTuples;
    `table` and `leg_table` are None (the strokes share them) or the strokes' own
    (`dynamics.stroke_parameters`)."""
    p, lp = Parameters(*p_values), LegParameters(*lp_values)
    n = trans.shape[0]
    summary = np.empty((n, N_SUMMARY))
    series = np.empty((N_CHANNELS, steps + 1, n if keep_series else 0))
    tanh_u, bounds = _half_step_tanh_u(steps), _chunk_bounds(n, chunks)
    non_finite = np.empty(chunks, dtype=np.int64)
    for c in prange(chunks):
        non_finite[c] = _integrate_chunk(
            bounds[c],
            bounds[c + 1],
            trans,
            rot,
            phi,
            v0,
            p,
            lp,
            table,
            leg_table,
            steps,
            keep_series,
            with_work,
            tanh_u,
            series,
            summary,
        )
    first = -1  # the first chunk's with one: the lowest-numbered stroke
    for c in range(chunks):
        first = non_finite[c] if first < 0 else first
    return summary, series, first


def _renamed(func, name):
    """A copy of `func` under another name: numba's on-disk cache keys on the name, and the
    serial and parallel builds of one kernel must not share a cache entry."""
    clone = types.FunctionType(func.__code__, func.__globals__, name)
    clone.__qualname__ = name
    return clone


integrate_serial = njit(_integrate_strokes)  # built ahead of time too: `ahead_of_time`
_integrate_parallel = njit(parallel=True)(
    _renamed(_integrate_strokes, "_integrate_strokes_parallel")
)


_serial_entry = precompiled.entry("integrate_serial", integrate_serial)


def ahead_of_time() -> dict:
    """The entry point `frog_env.compile.precompiled` builds at install: `integrate_serial`,
    which `simulate` of fewer than `PARALLEL_MIN_STROKES` strokes calls, with its signature
    as the Python caller passes its arguments."""
    from numba import types

    f8, b1, i8 = types.float64, types.boolean, types.int64
    params, leg_params = precompiled.tuple_type(Parameters), precompiled.tuple_type(LegParameters)
    strokes = types.Array(f8, 1, "C")
    result = types.Tuple((types.Array(f8, 2, "C"), types.Array(f8, 3, "C"), i8))
    shared = types.none  # no per-stroke tables: the strokes share the parameters
    signature = result(
        strokes, strokes, strokes, strokes, params, leg_params, shared, shared, i8, b1, b1, i8
    )
    return {"integrate_serial": (integrate_serial, signature)}


def integrate_strokes(
    trans,
    rot,
    phi,
    v0,
    p_values,
    lp_values,
    steps,
    keep_series,
    with_work,
    table=None,
    leg_table=None,
):
    """Summaries (n, N_SUMMARY), series (N_CHANNELS, steps + 1, n or 0) of n strokes, and
    the first stroke with a non-finite result (or -1); `p_values`, `lp_values`: `Parameters`
    and `LegParameters` as plain tuples. Strokes with parameters of their own come with
    `table` (len(STROKE_FIELDS), n) and `leg_table` (len(LegParameters), n), C-contiguous
    float64, both or neither; the readings of `p_values` hold for every stroke."""
    arguments = (trans, rot, phi, v0, p_values, lp_values, table, leg_table, steps)
    if trans.shape[0] < PARALLEL_MIN_STROKES:
        serial = _serial_entry if table is None else integrate_serial  # built ahead: shared
        return serial(*arguments, keep_series, with_work, 1)
    threads = thread_count()
    try:
        return _integrate_parallel(*arguments, keep_series, with_work, threads)
    except SystemError as exc:  # the result is discarded
        if not out_of_memory(exc):
            raise
        raise MemoryError(
            f"out of memory integrating {trans.shape[0]} strokes on {threads} threads: "
            f"simulate fewer at a time"
        ) from exc
