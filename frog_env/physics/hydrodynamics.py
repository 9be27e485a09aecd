"""Hydrodynamic forces on the feet, the leg segments and the body (docs/model.md §3-5).

Elementwise in every argument (scalars or broadcasting numpy arrays), using only arithmetic
and numpy ufuncs, so that `frog_env.kernel.builds` can compile the same code with numba.
Divisions in the integrator's path are written as products with a reciprocal, a constant
one or one that depends on the foot's state alone (shared by the calls at one state): the
kernel is compiled without fastmath (docs/numerics.md), and a division costs as much as
several multiplications in its vectorized loop.
Symbols: `v_n` net aft foot velocity (v_t - v), `omega` foot angular velocity, `sin_theta`
the sine of the foot angle theta_f (computed once per instant by the caller), `a`, `b` foot
half-widths at ankle and tip, `c` foot length, `rho` water density.
"""

import numpy as np


def abs_q_moments(v_n, omega, a, b, c):
    """(J0, J1, J2) = int_0^c w(r) |q(r)| r^k dr, k = 0, 1, 2, exactly (§3.1).

    q = v_n + r omega changes sign at most once on [0, c], at r* = -v_n/omega; the
    polynomial antiderivatives are split there.
    """
    k = (b - a) / c  # dw/dr
    q_base, q_tip = v_n, v_n + omega * c
    # Length before the zero of q, clipped to [0, c]; where q keeps its sign over [0, c]
    # (or omega = 0) any value in [0, c] gives the same integral. A |span| below 1e-300 is
    # replaced by about 1 (its reciprocal would overflow; q is then ~constant on the foot).
    span = -omega * c  # q_base - q_tip
    r_star = c * np.minimum(np.maximum(q_base * (1.0 / (span + (np.abs(span) < 1e-300))), 0.0), 1.0)
    lin = a * omega + k * v_n  # w q = a v_n + lin r + k omega r^2

    def w_q_r0(r):  # int_0^r w q dr
        return r * (a * v_n + r * (0.5 * lin + r * k * omega * (1.0 / 3.0)))

    def w_q_r1(r):  # int_0^r w q r dr
        return r * r * (a * v_n * 0.5 + r * (lin * (1.0 / 3.0) + r * k * omega * 0.25))

    def w_q_r2(r):  # int_0^r w q r^2 dr
        return r * r * r * (a * v_n * (1.0 / 3.0) + r * (lin * 0.25 + r * k * omega * 0.2))

    s_base, s_tip = np.sign(q_base), np.sign(q_tip)
    j0 = s_base * w_q_r0(r_star) + s_tip * (w_q_r0(c) - w_q_r0(r_star))
    j1 = s_base * w_q_r1(r_star) + s_tip * (w_q_r1(c) - w_q_r1(r_star))
    j2 = s_base * w_q_r2(r_star) + s_tip * (w_q_r2(c) - w_q_r2(r_star))
    return j0, j1, j2


def blade_element_drag(v_n, omega, sin_theta, a, b, c, rho, drag_coefficient):
    """Drag thrust of ONE foot, split into (translational, rotational) parts (Eq. 1, §3.1).

    T = rho C_D sin(theta) int_0^c w(r) q|q| dr with q = r omega + v_n and w = a + (b-a) r/c;
    the parts are int w v_n |q| and int w r omega |q| (§3.3 decision), which add up
    to T exactly.
    """
    j0, j1, _ = abs_q_moments(v_n, omega, a, b, c)
    scale = rho * drag_coefficient * sin_theta
    return scale * v_n * j0, scale * omega * j1


def foot_width_moments(a, b, c):
    """(I0, I1, I2) = int_0^c r^k w(r)^2 dr, k = 0, 1, 2, of the trapezoidal foot (§3.2)."""
    k = (b - a) / c  # dw/dr
    i0 = c * (a * a + a * b + b * b) * (1.0 / 3.0)
    i1 = c * c * (a * a + 2.0 * a * b + 3.0 * b * b) * (1.0 / 12.0)
    i2 = c**3 * (a * a * (1.0 / 3.0) + a * k * c * 0.5 + k * k * c * c * 0.2)
    return i0, i1, i2


def added_mass_coefficients(sin_theta, i0, i1, rho, rotational_scale):
    """Added-mass tensor entries (m11, m22, m61) of one foot (Eq. 2, §3.2):
    m11 = rho pi sin^2 I0, m22 = rho pi cos^2 I0, m61 = s rho (pi/2) sin I1, with s =
    `rotational_scale`: 1 as printed, 2 by strip theory (`readings.rotational_added_mass`)."""
    sin2 = sin_theta * sin_theta
    return (
        rho * np.pi * sin2 * i0,
        rho * np.pi * (1.0 - sin2) * i0,
        rotational_scale * rho * 0.5 * np.pi * sin_theta * i1,
    )


def added_mass_thrust_translational(dv_n, m11):
    """Translational added-mass thrust of BOTH feet, 2 m11 dv_n/dt (Eq. 2, first term, §3.2)."""
    return 2.0 * m11 * dv_n


def added_mass_thrust_rotational(v_l, omega, domega, m22, m61):
    """Rotational added-mass thrust of BOTH feet, 2 (v_l omega m22 + domega/dt m61) (Eq. 2,
    omega terms, §3.2)."""
    return 2.0 * (v_l * omega * m22 + domega * m61)


def foot_normal_load(
    v_n, omega, dv_n, domega, sin_theta, a, b, c, rho, drag_coefficient, rotational_scale
):
    """Resultant (N, Q) of ONE foot's blade-element loads normal to the foot (§5.3).

    N = rho C_D int w q|q| dr + (m11 dv_n/dt + m61 domega/dt) / sin(theta) and Q = the same
    elementwise loads times r: the water pushes the foot with force -N along the foot's
    normal (the direction its rotation moves the tip) and moment -Q about the ankle. N's aft
    component N sin(theta) is the foot's thrust of Eq. 1 and Eq. 2 (the v_l omega m22 term,
    zero unless lateral_ratio > 0, has no normal resultant here and is left out); Q / N is
    the centre of pressure. The added-mass parts are Eq. 2's coefficients of a broadside
    foot, over the width moments (I0, I1) for N and (I1, I2) for Q.
    """
    j0, j1, j2 = abs_q_moments(v_n, omega, a, b, c)
    i0, i1, i2 = foot_width_moments(a, b, c)
    force_m11, _, force_m61 = added_mass_coefficients(1.0, i0, i1, rho, rotational_scale)
    moment_m11, _, moment_m61 = added_mass_coefficients(1.0, i1, i2, rho, rotational_scale)
    drag = rho * drag_coefficient
    force = drag * (v_n * j0 + omega * j1) + force_m11 * sin_theta * dv_n + force_m61 * domega
    moment = drag * (v_n * j1 + omega * j2) + moment_m11 * sin_theta * dv_n + moment_m61 * domega
    return force, moment


def cylinder_normal_load(u_base, omega, a_base, alpha, radius, length, rho, drag_coefficient):
    """Resultant (N, Q) of the water's resistance on a leg segment (§5.3).

    A cylinder in cross-flow whose normal velocity is u_base + s omega and normal
    acceleration a_base + s alpha at distance s from its proximal joint: drag per length
    (1/2) rho C_D (2 r) u|u| plus added mass per length rho pi r^2 (normal acceleration).
    The water pushes the segment with -N along its normal and moment -Q about the joint.
    """
    j0, j1, j2 = abs_q_moments(u_base, omega, 1.0, 1.0, length)
    drag = rho * drag_coefficient * radius
    added = rho * np.pi * radius * radius
    force = drag * (u_base * j0 + omega * j1) + added * (a_base * length + alpha * length**2 / 2.0)
    moment = drag * (u_base * j1 + omega * j2) + added * (
        a_base * length**2 / 2.0 + alpha * length**3 / 3.0
    )
    return force, moment


def body_drag(v, rho, frontal_area, drag_coefficient):
    """Drag on the body, D = -(1/2) rho A C_D,body v|v| (§4.1)."""
    return -0.5 * rho * frontal_area * drag_coefficient * v * np.abs(v)


def thrust_parts(
    drag_translational, drag_rotational, added_mass_translational, added_mass_rotational
):
    """(T, T_drag, T_amass, T_trans, T_rot) from the four parts of the thrust (or of its
    impulse): T = T_drag + T_amass = T_trans + T_rot (§3.3)."""
    drag = drag_translational + drag_rotational
    added_mass = added_mass_translational + added_mass_rotational
    return (
        drag + added_mass,
        drag,
        added_mass,
        drag_translational + added_mass_translational,
        drag_rotational + added_mass_rotational,
    )
