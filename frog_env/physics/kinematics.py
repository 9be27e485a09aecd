"""Prescribed foot kinematics of one power stroke (docs/model.md §2).

Elementwise: every argument may be a scalar or a numpy array, and arrays broadcast. The
same functions are compiled by numba (`frog_env.kernel.builds`) for the integrator, so they use
only arithmetic and numpy ufuncs. The profiles are written in tanh(u): the integrator
tabulates tanh(u) once for every stroke, and tanh(phi - u) follows from the subtraction
formula.
"""

import numpy as np

TANH_HALF_PI = np.tanh(0.5 * np.pi)  # tanh(u) at the end of the stroke


def stroke_clock(t, duration):
    """u(t) = pi (t - t_ps/2) / t_ps, from -pi/2 to pi/2 over the stroke (§2.1)."""
    return np.pi * (t - 0.5 * duration) * (1.0 / duration)


def amplitude(peak_rate, duration):
    """A from the peak rate of a tanh profile, V = pi A / (2 t_ps): A_t from V_t, A_r from W_r
    (§2.2)."""
    return peak_rate * duration * (2.0 / np.pi)


def foot_translation(tanh_u, duration, trans):
    """(v_t, dv_t/dt): aft foot velocity V_t sech^2(u) and its exact derivative (§2.3)."""
    sech2_u = 1.0 - tanh_u * tanh_u
    return trans * sech2_u, -2.0 * (np.pi / duration) * trans * sech2_u * tanh_u


def foot_travel(tanh_u, duration, trans):
    """Aft travel of the foot since t = 0, x(0) - x(t) = (A_t/2) (tanh u + tanh(pi/2)) (§2.3)."""
    return 0.5 * amplitude(trans, duration) * (tanh_u + TANH_HALF_PI)


def lateral_velocity(aft, lateral_ratio):
    """v_l = lambda v_t (§2.5 decision); being linear, the same for travel and acceleration."""
    return lateral_ratio * aft


def foot_rotation(tanh_u, tanh_phi, duration, rot):
    """(theta_f, omega, domega/dt) of the foot (§2.4): theta_f = A_r/2 - (A_r/2) tanh(phi - u)
    + theta_i with theta_i = pi/2 - A_r/2, so theta_f = pi/2 - (A_r/2) tanh(phi - u), and
    omega = W_r sech^2(phi - u)."""
    tanh_s = (tanh_phi - tanh_u) / (1.0 - tanh_phi * tanh_u)  # s = phi - u
    sech2_s = 1.0 - tanh_s * tanh_s
    theta = 0.5 * np.pi - 0.5 * amplitude(rot, duration) * tanh_s
    return theta, rot * sech2_s, 2.0 * (np.pi / duration) * rot * sech2_s * tanh_s


def foot_kinematics_tanh(tanh_u, tanh_phi, duration, trans, rot):
    """`foot_kinematics` from tanh(u) and tanh(phi)."""
    v_t, dv_t = foot_translation(tanh_u, duration, trans)
    theta, omega, domega = foot_rotation(tanh_u, tanh_phi, duration, rot)
    return v_t, dv_t, theta, omega, domega


def foot_kinematics(t, duration, trans, rot, phi):
    """Foot motion at time t of a stroke with peaks `trans` (V_t) and `rot` (W_r), lag `phi`.

    Returns (v_t, dv_t/dt, theta_f, omega, domega/dt): aft foot velocity and its exact time
    derivative, foot angle from the body midline, angular velocity and its derivative.
    """
    return foot_kinematics_tanh(
        np.tanh(stroke_clock(t, duration)), np.tanh(phi), duration, trans, rot
    )
