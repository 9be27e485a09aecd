"""Prescribed foot kinematics of one power stroke (MODEL.md §2).

Elementwise: every argument may be a scalar or a numpy array, and arrays broadcast. The
same functions are compiled by numba for the integrator (`frog_env.dynamics`), so they use
only arithmetic and numpy ufuncs.
"""
import numpy as np


def translational_amplitude(peak_velocity, duration):
    """A_t from V_t = pi A_t / (2 t_ps) (MODEL.md §2)."""
    return 2.0 * duration * peak_velocity / np.pi


def rotational_amplitude(peak_angular_velocity, duration):
    """A_r from W_r = pi A_r / (2 t_ps) (MODEL.md §2)."""
    return 2.0 * duration * peak_angular_velocity / np.pi


def foot_kinematics(t, duration, trans, rot, phi):
    """Foot motion at time t of a stroke with peaks `trans` (V_t) and `rot` (W_r), lag `phi`.

    Returns (v_t, dv_t/dt, theta_f, omega, domega/dt): aft foot velocity and its exact time
    derivative, foot angle from the body midline, angular velocity and its derivative.
    """
    u = np.pi * (t - 0.5 * duration) / duration  # MODEL.md §2: u(t)
    return foot_kinematics_tanh(np.tanh(u), np.tanh(phi), duration, trans, rot)


def foot_kinematics_tanh(tanh_u, tanh_phi, duration, trans, rot):
    """`foot_kinematics` from tanh(u) and tanh(phi): the integrator tabulates tanh(u) once
    for every stroke, and tanh(phi - u) follows from the subtraction formula."""
    rate = np.pi / duration  # du/dt
    tanh_s = (tanh_phi - tanh_u) / (1.0 - tanh_phi * tanh_u)  # s = phi - u
    sech2_u, sech2_s = 1.0 - tanh_u * tanh_u, 1.0 - tanh_s * tanh_s
    v_t = trans * sech2_u  # §2: v_t = V_t sech^2(u)
    dv_t = -2.0 * rate * trans * sech2_u * tanh_u
    # §2: theta_f = A_r/2 - (A_r/2) tanh(phi - u) + theta_i with theta_i = pi/2 - A_r/2
    # and A_r/2 = t_ps W_r / pi.
    theta = 0.5 * np.pi - (duration * rot * (1.0 / np.pi)) * tanh_s
    omega = rot * sech2_s  # §2: omega = W_r sech^2(phi - u)
    domega = 2.0 * rate * rot * sech2_s * tanh_s
    return v_t, dv_t, theta, omega, domega
