"""§2 of docs/model.md: the prescribed foot kinematics, in torch.

Elementwise over broadcastable tensors: time samples on a leading axis, strokes on the
last, e.g. t (samples, 1) against strokes (n,).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import torch


class FootMotion(NamedTuple):
    v_t: torch.Tensor  # aft foot velocity, m/s
    dv_t: torch.Tensor  # its time derivative, m/s^2
    theta: torch.Tensor  # foot angle from the body midline, rad
    omega: torch.Tensor  # foot angular velocity, rad/s
    domega: torch.Tensor  # its time derivative, rad/s^2


def stroke_variable(t, duration):
    """u(t) = pi (t - t_ps/2) / t_ps (docs/model.md §2.1)."""
    return math.pi * (t - 0.5 * duration) / duration


def foot_motion(t, duration, trans, rot, phi) -> FootMotion:
    """The foot's prescribed translation and rotation and their exact derivatives (§2.3, §2.4)."""
    rate = math.pi / duration  # du/dt
    u = stroke_variable(t, duration)
    sech2_u = 1.0 / torch.cosh(u) ** 2
    s = phi - u
    sech2_s = 1.0 / torch.cosh(s) ** 2
    v_t = trans * sech2_u  # §2.3: v_t = V_t sech^2(u)
    dv_t = -2.0 * rate * trans * sech2_u * torch.tanh(u)
    half_rotation = duration * rot / math.pi  # A_r / 2, from W_r = pi A_r / (2 t_ps)
    theta_i = 0.5 * math.pi - half_rotation  # §2.4: theta_i = pi/2 - A_r/2
    theta = half_rotation - half_rotation * torch.tanh(s) + theta_i  # §2.4: theta_f(t)
    omega = rot * sech2_s  # §2.4: omega = W_r sech^2(phi - u)
    domega = 2.0 * rate * rot * sech2_s * torch.tanh(s)  # d/dt of omega; ds/dt = -rate
    return FootMotion(v_t, dv_t, theta, omega, domega)


def ankle_travel(t, duration, trans):
    """Aft travel of the ankle since t = 0, x(0) - x(t) = (A_t/2) (tanh u + tanh(pi/2)): the
    ankle follows the foot's translation (§2.3, §5.1 decision)."""
    half_amplitude = duration * trans / math.pi  # A_t / 2, from V_t = pi A_t / (2 t_ps)
    return half_amplitude * (torch.tanh(stroke_variable(t, duration)) + math.tanh(0.5 * math.pi))
