"""Hydrodynamic forces on the feet and the body (MODEL.md §3-4).

Elementwise in every argument (scalars or broadcasting numpy arrays), using only arithmetic
and numpy ufuncs, so that `frog_env.dynamics` can compile the same code with numba.
Divisions in the integrator's path are written as products with a reciprocal, a constant
one or one that depends on the foot's state alone (shared by the calls at one state): the
kernel is compiled without fastmath (see `frog_env.dynamics`), and a division costs as much
as several multiplications in its vectorized loop.
Symbols: `v_n` net aft foot velocity (v_t - v), `omega` foot angular velocity, `sin_theta`
the sine of the foot angle theta_f (computed once per instant by the caller), `a`, `b` foot half-widths at ankle and tip, `c` foot length, `rho` water density.
"""
import numpy as np


def abs_q_moments(v_n, omega, a, b, c):
    """(J0, J1, J2) = int_0^c w(r) |q(r)| r^k dr, k = 0, 1, 2, exactly (MODEL.md §3).

    q = v_n + r omega changes sign at most once on [0, c], at r* = -v_n/omega; the
    polynomial antiderivatives are split there.
    """
    k = (b - a) / c  # dw/dr
    q_base, q_tip = v_n, v_n + omega * c
    # Length before the zero of q, clipped to [0, c]; where q keeps its sign over [0, c]
    # (or omega = 0) any value in [0, c] gives the same integral.
    span = -omega * c  # q_base - q_tip
    r_star = c * np.minimum(np.maximum(q_base * (1.0 / (span + (span == 0.0))), 0.0), 1.0)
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
    """Drag thrust of ONE foot, split into (translational, rotational) parts (Eq. 1).

    T = rho C_D sin(theta) int_0^c w(r) q|q| dr with q = r omega + v_n and w = a + (b-a) r/c;
    the parts are int w v_n |q| and int w r omega |q| (MODEL.md §3 decision), which add up
    to T exactly.
    """
    j0, j1, _ = abs_q_moments(v_n, omega, a, b, c)
    scale = rho * drag_coefficient * sin_theta
    return scale * v_n * j0, scale * omega * j1


def foot_normal_load(v_n, omega, dv_n, domega, sin_theta, a, b, c, rho, drag_coefficient):
    """Resultant (N, Q) of ONE foot's blade-element loads normal to the foot (MODEL.md §5).

    N = rho C_D int w q|q| dr + (m11 dv_n/dt + m61 domega/dt) / sin(theta) and Q = the same
    elementwise loads times r: the water pushes the foot with force -N along the foot's
    normal (the direction its rotation moves the tip) and moment -Q about the ankle. N's aft
    component N sin(theta) is the foot's thrust of Eq. 1 and Eq. 2 (the v_l omega m22 term,
    zero unless lateral_ratio > 0, has no normal resultant here and is left out); Q / N is
    the centre of pressure.
    """
    j0, j1, j2 = abs_q_moments(v_n, omega, a, b, c)
    drag = rho * drag_coefficient
    i0 = c * (a * a + a * b + b * b) / 3.0  # int w^2 dr
    i1 = c * c * (a * a + 2.0 * a * b + 3.0 * b * b) / 12.0  # int r w^2 dr
    k = (b - a) / c
    i2 = c**3 * (a * a / 3.0 + a * k * c / 2.0 + k * k * c * c / 5.0)  # int r^2 w^2 dr
    am_trans, am_rot = rho * np.pi * sin_theta * dv_n, rho * 0.5 * np.pi * domega
    force = drag * (v_n * j0 + omega * j1) + am_trans * i0 + am_rot * i1
    moment = drag * (v_n * j1 + omega * j2) + am_trans * i1 + am_rot * i2
    return force, moment


def cylinder_normal_load(u_base, omega, a_base, alpha, radius, length, rho, drag_coefficient):
    """Resultant (N, Q) of the water's resistance on a leg segment (MODEL.md §5).

    A cylinder in cross-flow whose normal velocity is u_base + s omega and normal
    acceleration a_base + s alpha at distance s from its proximal joint: drag per length
    (1/2) rho C_D (2 r) u|u| plus added mass per length rho pi r^2 (normal acceleration).
    The water pushes the segment with -N along its normal and moment -Q about the joint.
    """
    j0, j1, j2 = abs_q_moments(u_base, omega, 1.0, 1.0, length)
    drag = rho * drag_coefficient * radius
    added = rho * np.pi * radius * radius
    force = drag * (u_base * j0 + omega * j1) + added * (a_base * length + alpha * length**2 / 2.0)
    moment = drag * (u_base * j1 + omega * j2) + added * (a_base * length**2 / 2.0 + alpha * length**3 / 3.0)
    return force, moment


def added_mass_coefficients(sin_theta, a, b, c, rho):
    """Added-mass tensor entries (m11, m22, m61) of one foot (Eq. 2); cos^2 = 1 - sin^2."""
    i0 = c * (a * a + a * b + b * b) / 3.0  # I0 = int_0^c w^2 dr
    i1 = c * c * (a * a + 2.0 * a * b + 3.0 * b * b) / 12.0  # I1 = int_0^c r w^2 dr
    sin2 = sin_theta * sin_theta
    return rho * np.pi * sin2 * i0, rho * np.pi * (1.0 - sin2) * i0, rho * 0.5 * np.pi * sin_theta * i1


def added_mass_thrust(dv_n, v_l, omega, domega, m11, m22, m61):
    """Added-mass thrust of BOTH feet, split into (translational, rotational) parts (Eq. 2).

    T_amass = 2 (dv_n/dt m11 + v_l omega m22 + domega/dt m61); the dv_n/dt term is
    translational, the omega terms rotational (MODEL.md §3 decision).
    """
    return 2.0 * dv_n * m11, 2.0 * (v_l * omega * m22 + domega * m61)


def body_drag(v, rho, frontal_area, drag_coefficient):
    """Drag on the body, D = -(1/2) rho A C_D,body v|v| (MODEL.md §4)."""
    return -0.5 * rho * frontal_area * drag_coefficient * v * np.abs(v)
