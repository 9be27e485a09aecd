"""Hydrodynamic forces on the feet and the body (MODEL.md §3-4).

Elementwise in every argument (scalars or broadcasting numpy arrays); compiled by numba for
the integrator, so each function stands alone and uses only arithmetic and numpy ufuncs.
Symbols: `v_n` net aft foot velocity (v_t - v), `omega` foot angular velocity, `sin_theta`
the sine of the foot angle theta_f (computed once per instant by the caller), `a`, `b` foot half-widths at ankle and tip, `c` foot length, `rho` water density.
"""
import numpy as np


def blade_element_drag(v_n, omega, sin_theta, a, b, c, rho, drag_coefficient):
    """Drag thrust of ONE foot, split into (translational, rotational) parts (Eq. 1).

    T = rho C_D sin(theta) int_0^c w(r) q|q| dr with q = r omega + v_n and w = a + (b-a) r/c;
    the parts are int w v_n |q| and int w r omega |q| (MODEL.md §3 decision), which add up
    to T exactly. The integrals are exact: the sign of q changes at most once on the foot,
    at r* = -v_n/omega, and the polynomial antiderivatives are split there.
    """
    k = (b - a) / c  # dw/dr
    q_ankle, q_tip = v_n, v_n + omega * c
    # Fraction of the foot before the zero of q, clipped to [0, 1]; where q keeps its sign
    # over the foot (or omega = 0) any value in [0, 1] gives the same integral.
    span = q_ankle - q_tip
    r_star = c * np.minimum(np.maximum(q_ankle / (span + (span == 0.0)), 0.0), 1.0)
    lin = a * omega + k * v_n

    def w_q(r):  # int_0^r w q dr
        return r * (a * v_n + r * (lin / 2.0 + r * k * omega / 3.0))

    def w_r_q(r):  # int_0^r w r q dr
        return r * r * (a * v_n / 2.0 + r * (lin / 3.0 + r * k * omega / 4.0))

    s_ankle, s_tip = np.sign(q_ankle), np.sign(q_tip)
    w_abs_q = s_ankle * w_q(r_star) + s_tip * (w_q(c) - w_q(r_star))  # int w |q| dr
    w_r_abs_q = s_ankle * w_r_q(r_star) + s_tip * (w_r_q(c) - w_r_q(r_star))  # int w r |q| dr
    scale = rho * drag_coefficient * sin_theta
    return scale * v_n * w_abs_q, scale * omega * w_r_abs_q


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
