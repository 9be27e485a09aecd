"""The stroke physics (docs/model.md §2-4) against independent expectations."""

import itertools
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import quad

from frog_env.kernel import vecmath
from frog_env.kernel.peaks import quintic_peak, sampled_extrema
from frog_env.physics import hydrodynamics, kinematics


def test_zero_stroke_follows_closed_form_quadratic_drag_decay(model):
    """No foot motion: m_eff dv/dt = -k v|v|, so v = v0 / (1 + k v0 t / m_eff)."""
    cfg = model.config
    a, b, c, rho = (
        cfg.foot.base_half_width,
        cfg.foot.tip_half_width,
        cfg.foot.length,
        cfg.fluid.density,
    )
    # Feet broadside (theta = 90 deg), dragged at -v: 2 rho C_D v|v| int_0^c w dr.
    k = (
        0.5 * rho * cfg.body.frontal_area * cfg.body.drag_coefficient
        + 2.0 * rho * cfg.foot.drag_coefficient * c * (a + b) / 2.0
    )
    # Body plus the feet's added mass rho pi I0 each, I0 = c (a^2 + ab + b^2) / 3.
    m_eff = (
        cfg.body.mass * (1 + cfg.body.added_mass_coefficient)
        + 2.0 * rho * np.pi * c * (a * a + a * b + b * b) / 3.0
    )
    v0 = 0.5
    res = model.simulate(0.0, 0.0, v0=v0)
    expected = v0 / (1.0 + k * v0 * res.t / m_eff)
    np.testing.assert_allclose(res.velocity, expected, rtol=1e-8)
    distance = m_eff / k * np.log(1.0 + k * v0 * cfg.stroke.duration / m_eff)
    assert res.distance == pytest.approx(distance, rel=1e-8)
    assert res.peak_velocity == v0 and res.peak_velocity_time == 0.0


def _relative_error(value, reference):
    return abs(value - reference) / (abs(reference) if reference != 0.0 else 1.0)


@pytest.mark.parametrize("v0", [0.0, 0.5])
def test_agrees_with_solve_ivp_dop853_over_the_stroke_box(model, v0):
    """Corners and middle of trans x rot x phase: peak and glide within 1e-5 of DOP853."""
    s = model.config.stroke
    for ft, fr, fp in itertools.product((0.0, 0.5, 1.0), repeat=3):
        stroke = (ft * s.max_translational_velocity, fr * s.max_rotational_velocity, fp - 0.5, v0)
        res, ref = model.simulate(*stroke, series=False), model.simulate_reference(*stroke)
        for key in ("peak_velocity", "glide_velocity", "distance"):
            assert _relative_error(res[key], ref[key]) < 1e-5, (stroke, key, res[key], ref[key])
        # Every other reference result; impulses relative to 1e-2 N s at least (a third of
        # a full stroke's total, ~3e-2 N s), since a component may nearly vanish.
        for key in ref.keys():
            floor = 1e-2 if key.startswith("impulse") else 1e-12
            error = abs(res[key] - ref[key]) / max(abs(ref[key]), floor)
            assert error < 3e-5, (stroke, key, res[key], ref[key])


def test_import_leaves_scipy_integrate_alone():
    """scipy.integrate is imported by simulate_reference, not with frog_env."""
    code = "import sys, frog_env; print('scipy.integrate' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "False"


def test_peak_is_located_between_samples(model):
    """A stroke whose velocity peaks inside the stroke: the peak beats every sample and
    matches the event-located peak of solve_ivp in value and time."""
    res = model.simulate(0.8, 0.0)
    ref = model.simulate_reference(0.8, 0.0)
    assert 0.0 < ref["peak_velocity_time"] < model.config.stroke.duration
    assert res.peak_velocity >= res.velocity.max()
    # The best sample misses the peak by ~4e-4 relative; the located peak is 100x closer.
    sample_error = _relative_error(res.velocity.max(), ref["peak_velocity"])
    assert _relative_error(res.peak_velocity, ref["peak_velocity"]) < min(1e-5, sample_error / 100)
    assert res.peak_velocity_time == pytest.approx(
        ref["peak_velocity_time"], abs=1e-3 * model.config.stroke.duration
    )


@pytest.mark.parametrize("t_peak", [0.537, 0.05, 1.96])  # mid-stroke, first and last step
def test_quintic_peak_is_exact_for_a_quintic(t_peak):
    """Sampled (v, dv/dt) of a degree-5 polynomial with its maximum between two samples:
    the quintic Hermite refinement reproduces the polynomial, so its maximum exactly."""
    h, t = 0.1, np.linspace(0.0, 2.0, 21)
    u = t - t_peak  # v = 1 - u^2 + 0.2 u^3 - 0.1 u^5: maximum 1 at u = 0
    velocity, acceleration = 1 - u**2 + 0.2 * u**3 - 0.1 * u**5, -2 * u + 0.6 * u**2 - 0.5 * u**4
    k = int(np.ceil(t_peak / h))  # the samples k - 1, k bracket the peak
    beside = np.zeros_like(velocity)  # another stroke's column, not to be read
    value, time = quintic_peak(
        np.column_stack([beside, velocity]),
        np.column_stack([beside, acceleration]),
        1,
        k,
        (k - 0.5) * h,
        h,
    )
    assert value == pytest.approx(1.0, abs=1e-14)
    assert time == pytest.approx(t_peak, abs=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_sampled_extrema_are_exact_for_quartics(sign):
    """Samples of quartics with their extremum between samples (minima for sign -1), also
    next to the stroke's ends, one stroke per column: the force peaks' refinement reproduces
    each exactly, whatever the other strokes of the batch."""
    t_peaks = np.array([0.537, 0.11, 1.93, 1.0])
    h, t = 0.1, np.linspace(0.0, 2.0, 21)
    u = t[:, None] - t_peaks  # sign * y = 2 - u^2 + 0.3 u^3 - 0.2 u^4: maximum 2 at u = 0
    y = sign * (2.0 - u**2 + 0.3 * u**3 - 0.2 * u**4)
    k = np.argmax(sign * y, axis=0)
    offset, value = np.empty(4), np.empty(4)
    sampled_extrema(
        y, k, sign, np.full(4, h), offset, value, np.zeros((9, 4)), np.empty(4, np.int8)
    )
    np.testing.assert_allclose(value, 2.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(k * h + offset, t_peaks, rtol=0, atol=1e-9)
    alone_offset, alone_value = np.empty(1), np.empty(1)
    sampled_extrema(
        y[:, 1:2].copy(),
        k[1:2],
        sign,
        np.full(1, h),
        alone_offset,
        alone_value,
        np.zeros((9, 1)),
        np.empty(1, np.int8),
    )
    assert (alone_offset[0], alone_value[0]) == (offset[1], value[1])


def test_sampled_extrema_of_a_batch_are_each_strokes_alone():
    """Heavy-tailed noise at scales from 1e-3 to 1e3, a flat column, a NaN and the largest
    sample at either end: the strokes leave the Newton steps converged, at the vertex's
    fallback or in the set-up, and in a batch each gets the bits it gets alone, as the
    vector env's equality needs."""
    rng = np.random.default_rng(12)
    samples, m = 21, 64
    y = rng.standard_cauchy((samples, m)) * 10.0 ** rng.uniform(-3, 3, m)
    y[:, 1] = 1.0  # flat: curvature 0
    y[5, 2] = np.nan
    k = np.argmax(np.nan_to_num(y, nan=-np.inf), axis=0)
    k[3], k[4] = 0, samples - 1
    h = rng.uniform(1e-3, 2e-3, m)
    offset, value, state = np.empty(m), np.empty(m), np.empty(m, np.int8)
    sampled_extrema(y, k, 1.0, h, offset, value, np.zeros((9, m)), state)
    assert set(state.tolist()) == {0, 2, 3}  # set up, converged, the vertex's fallback
    for j in range(m):
        one_offset, one_value = np.empty(1), np.empty(1)
        sampled_extrema(
            y[:, j : j + 1].copy(),
            k[j : j + 1],
            1.0,
            h[j : j + 1],
            one_offset,
            one_value,
            np.zeros((9, 1)),
            np.empty(1, np.int8),
        )
        assert (one_offset.tobytes(), one_value.tobytes()) == (
            offset[j : j + 1].tobytes(),
            value[j : j + 1].tobytes(),
        )
    assert value[1] == 1.0 and offset[1] == 0.0  # flat: the largest sample itself
    assert value[3] == y[0, 3] and value[4] == y[-1, 4]  # at an end: the sample


def test_thrust_components_add_up_exactly(model):
    rng = np.random.default_rng(0)
    res = model.simulate(
        rng.uniform(0, 0.8, 20),
        rng.uniform(0, 60, 20),
        rng.uniform(-0.5, 0.5, 20),
        rng.uniform(0, 0.6, 20),
    )
    scale = np.abs(res.thrust).max()
    np.testing.assert_allclose(
        res.thrust_drag + res.thrust_added_mass, res.thrust, rtol=0, atol=1e-12 * scale
    )
    np.testing.assert_allclose(
        res.thrust_translational + res.thrust_rotational, res.thrust, rtol=0, atol=1e-12 * scale
    )
    for a, b in (("drag", "added_mass"), ("translational", "rotational")):
        np.testing.assert_allclose(
            res[f"impulse_{a}"] + res[f"impulse_{b}"], res.impulse_total, atol=1e-15
        )
    np.testing.assert_allclose(
        res.impulse_first_half + res.impulse_second_half, res.impulse_total, atol=1e-15
    )


def test_impulse_equals_momentum_change(model):
    """Newton: m_body,eff (v_end - v0) = int (T + D) dt, with T including the feet's added mass
    and v_end the COM's (under either velocity reading)."""
    cfg = model.config
    res = model.simulate(np.array([0.3, 0.8, 0.0]), np.array([50.0, 20.0, 60.0]), 0.1, 0.2)
    inertia = cfg.body.mass * (1 + cfg.body.added_mass_coefficient)
    np.testing.assert_allclose(
        inertia * (res.end_velocity - 0.2), res.impulse_total + res.impulse_body_drag, rtol=1e-6
    )


def test_blade_element_integral_is_exact_against_quadrature(model):
    """int_0^c w q|q| dr split at the zero of q, against scipy.integrate.quad."""
    a, b, c = 0.003, 0.012, 0.04
    rng = np.random.default_rng(1)
    for v_n, omega in zip(rng.uniform(-1, 1, 40), rng.uniform(-60, 60, 40), strict=True):
        trans, rot = hydrodynamics.blade_element_drag(v_n, omega, 1.0, a, b, c, 1.0, 1.0)

        def total_integrand(r, v_n=v_n, omega=omega):
            q = r * omega + v_n
            return (a + (b - a) * r / c) * q * abs(q)

        def translational_integrand(r, v_n=v_n, omega=omega):
            return (a + (b - a) * r / c) * v_n * abs(r * omega + v_n)

        kink = [-v_n / omega] if 0 < -v_n / omega < c else None
        total = quad(total_integrand, 0, c, points=kink, epsabs=0, epsrel=1e-13)[0]
        part_t = quad(translational_integrand, 0, c, points=kink, epsabs=0, epsrel=1e-13)[0]
        assert trans + rot == pytest.approx(total, rel=1e-10, abs=1e-16)
        assert trans == pytest.approx(part_t, rel=1e-10, abs=1e-16)


def test_sign_conventions():
    a, b, c = 0.003, 0.012, 0.04
    # A foot slower than the body (v_n < 0) gives negative translational drag.
    trans, rot = hydrodynamics.blade_element_drag(-0.3, 0.0, 1.0, a, b, c, 1000.0, 2.0)
    assert trans < 0 and rot == 0
    # A foot moving aft through still water gives positive thrust.
    assert hydrodynamics.blade_element_drag(0.3, 0.0, 1.0, a, b, c, 1000.0, 2.0)[0] > 0
    # Rotation alone (the foot moving with the water, v_n = 0): rotational only, positive.
    trans, rot = hydrodynamics.blade_element_drag(0.0, 20.0, 1.0, a, b, c, 1000.0, 2.0)
    assert trans == 0 and rot > 0
    # Added mass: the dv_n/dt term is translational, the omega terms rotational.
    i0, i1, _ = hydrodynamics.foot_width_moments(a, b, c)
    m11, m22, m61 = hydrodynamics.added_mass_coefficients(1.0, i0, i1, 1000.0, 1.0)
    assert hydrodynamics.added_mass_thrust_translational(0.0, m11) == 0
    assert hydrodynamics.added_mass_thrust_rotational(0.0, 0.0, 0.0, m22, m61) == 0
    assert hydrodynamics.added_mass_thrust_translational(5.0, m11) > 0


def test_pure_translation_has_no_rotational_thrust(model):
    res = model.simulate(0.8, 0.0)
    assert np.all(res.thrust_rotational == 0.0) and res.impulse_rotational == 0.0
    assert np.all(res.foot_angle == np.pi / 2)


def test_pure_rotation_translational_thrust_is_only_the_body_motion(model):
    """With no foot translation, v_n = -v: the translational parts come from the body's own
    velocity and acceleration alone, so they vanish at rest and oppose the motion after
    (as seen by the foot: their sign is that of -sin(theta_f))."""
    res = model.simulate(0.0, 60.0)
    assert res.thrust_drag_translational[0] == 0.0
    moving = res.velocity > 0
    assert np.all(res.thrust_drag_translational[moving] * np.sin(res.foot_angle[moving]) < 0)
    cfg = model.config
    a, b, c = cfg.foot.base_half_width, cfg.foot.tip_half_width, cfg.foot.length
    m11 = cfg.fluid.density * np.pi * np.sin(res.foot_angle) ** 2 * c * (a * a + a * b + b * b) / 3
    np.testing.assert_allclose(
        res.thrust_added_mass_translational, -2 * m11 * res.acceleration, atol=1e-14
    )


def test_kinematics_match_the_specification(model):
    duration = model.config.stroke.duration
    t = np.linspace(0, duration, 1001)
    v_t, dv_t, theta, omega, domega = kinematics.foot_kinematics(
        t, duration, 0.8, 60.0, np.pi * 0.2
    )
    # Peaks where docs/model.md §2 puts them: translation at mid-stroke, rotation phase/pi later.
    assert v_t.max() == pytest.approx(0.8) and t[np.argmax(v_t)] == pytest.approx(duration / 2)
    assert omega.max() == pytest.approx(60.0, rel=1e-4)
    assert t[np.argmax(omega)] == pytest.approx(duration * 0.7, abs=duration / 1000)
    assert theta[np.argmax(omega)] == pytest.approx(
        np.pi / 2, abs=1e-3
    )  # broadside at peak rotation
    assert v_t[0] / 0.8 == pytest.approx(1 / np.cosh(np.pi / 2) ** 2)  # 16 % at t = 0
    # Exact derivatives against finite differences of the profiles.
    np.testing.assert_allclose(dv_t[1:-1], np.gradient(v_t, t)[1:-1], rtol=1e-3, atol=1e-3)
    np.testing.assert_allclose(omega[1:-1], np.gradient(theta, t)[1:-1], rtol=1e-3, atol=1e-3)
    np.testing.assert_allclose(domega[1:-1], np.gradient(omega, t)[1:-1], rtol=1e-3, atol=1e-1)
    # The translational amplitude is the integral of v_t over the infinite profile; over the
    # stroke the tanh profile covers tanh(pi/2) of it.
    travel = np.trapezoid(v_t, t)
    assert travel == pytest.approx(
        kinematics.amplitude(0.8, duration) * np.tanh(np.pi / 2), rel=1e-5
    )


def test_batched_equals_one_at_a_time(model):
    rng = np.random.default_rng(2)
    strokes = [
        rng.uniform(0, 0.8, 100),
        rng.uniform(0, 60, 100),
        rng.uniform(-0.5, 0.5, 100),
        rng.uniform(0, 0.5, 100),
    ]
    batch = model.simulate(*strokes)
    for i in range(0, 100, 7):
        single = model.simulate(*(float(s[i]) for s in strokes))
        assert single.summary() == batch.summary(i)
        np.testing.assert_array_equal(single.velocity, batch.velocity[i])


def test_broadcast_shapes(model):
    res = model.simulate(np.linspace(0, 0.8, 3)[:, None], np.linspace(0, 60, 4)[None, :])
    assert res.peak_velocity.shape == (3, 4) and res.thrust.shape == (3, 4, model.steps + 1)
    assert res.summary((2, 1))["rot"] == 20.0 and res.summary((2, 1))["trans"] == 0.8


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(trans=float("nan"), rot=1.0), "trans must be finite (got nan)"),
        (dict(trans=0.1, rot=np.array([1.0, np.inf])), "rot must be finite (got inf)"),
        (
            dict(trans=0.1, rot=1.0, phase=1.5),
            "phase is a fraction of the stroke and must lie in [-1, 1] (got 1.5)",
        ),
        (
            dict(trans=0.1, rot=1.0, v0="fast"),
            "v0 must be a real number or an array of real numbers (got 'fast')",
        ),
        (dict(trans=np.zeros(3), rot=np.zeros(4)), "do not broadcast together: trans(3,), rot(4,)"),
    ],
)
def test_bad_stroke_inputs_are_named(model, kwargs, message):
    with pytest.raises(ValueError) as err:
        model.simulate(**kwargs)
    assert message in str(err.value)


def test_polynomial_cosine_matches_numpy():
    """The kernel's vectorizable cosine (for sin(theta_f)) agrees with libm to a few ulp."""
    x = np.linspace(-4 * np.pi, 4 * np.pi, 20001)
    got = np.array([vecmath.cos(v) for v in x])
    np.testing.assert_allclose(got, np.cos(x), rtol=0, atol=1e-15)


def test_simulate_batch_equals_simulate(model):
    """The env's entry point gives simulate's bits for the same strokes."""
    rng = np.random.default_rng(4)
    strokes = [
        rng.uniform(0, 0.8, 9),
        rng.uniform(0, 60, 9),
        rng.uniform(-0.5, 0.5, 9),
        rng.uniform(0, 0.5, 9),
    ]
    batch, full = model.simulate_batch(*strokes), model.simulate(*strokes, series=False)
    for name, column in batch.columns().items():
        np.testing.assert_array_equal(column, full[name])


def test_glide_is_the_drag_decay_of_solve_ivp(model):
    """The public compiled glide against integrating m (1 + C_amass) dv/dt = D numerically."""
    from scipy.integrate import solve_ivp

    from frog_env.model import glide

    cfg = model.config
    m_eff = cfg.body.mass * (1 + cfg.body.added_mass_coefficient)
    k = 0.5 * cfg.fluid.density * cfg.body.frontal_area * cfg.body.drag_coefficient
    for v in (0.7, -0.3):
        sol = solve_ivp(
            lambda t, y: [-k * y[0] * abs(y[0]) / m_eff, y[0]],
            (0, 0.2),
            [v, 0.0],
            rtol=1e-12,
            atol=1e-14,
        )
        end, distance = glide(v, 0.2, model.params)
        assert end == pytest.approx(sol.y[0, -1], rel=1e-9)
        assert distance == pytest.approx(sol.y[1, -1], rel=1e-9)
