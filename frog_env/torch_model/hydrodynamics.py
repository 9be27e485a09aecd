"""§3 of docs/model.md (the feet's thrust), §4.1 (body drag) and §5.3 (the water's loads on
the leg), in torch: elementwise over broadcastable tensors.
"""

from __future__ import annotations

import math

import torch


def linear_width_moments(v_n, omega, base, slope, length, powers_of_r, power):
    """integral_0^length w(r) |q(r)|^power sign-kept r^k dr for each k in `powers_of_r`,
    exactly, for w = base + slope r and q = v_n + omega r (§3.1): `power` 1 gives
    int w |q| r^k, `power` 2 gives int w q|q| r^k. q is linear, so it changes sign at most
    once, at r* = -v_n / omega; each side is a polynomial, integrated in closed form. The
    integrand vanishes at r* (q = 0), so the result is differentiable across it."""
    # The polynomial w q^power on each side, before the sign: coefficients of r^j.
    if power == 1:  # w q = base v_n + (base omega + slope v_n) r + slope omega r^2
        coeffs = (base * v_n, base * omega + slope * v_n, slope * omega)
    else:  # w q^2
        coeffs = (
            base * v_n * v_n,
            2.0 * base * v_n * omega + slope * v_n * v_n,
            base * omega * omega + 2.0 * slope * v_n * omega,
            slope * omega * omega,
        )

    def antiderivative(r, scaled, k):  # int_0^r sum_j c_j r^(j + k) dr, by Horner's rule
        inner = scaled[-1]
        for c in scaled[-2::-1]:
            inner = inner * r + c
        return inner * r if k == 0 else inner * r ** (k + 1)

    still = omega == 0.0  # q is constant over the foot
    r_star = torch.where(still, 0.0, -v_n / torch.where(still, 1.0, omega))
    tip = torch.as_tensor(length, dtype=r_star.dtype, device=r_star.device)
    r_star = torch.minimum(torch.clamp(r_star, min=0.0), tip)
    sign_base, sign_tip = torch.sign(v_n), torch.sign(v_n + omega * length)
    out = []
    for k in powers_of_r:
        scaled = [c if j + k == 0 else c / (j + k + 1) for j, c in enumerate(coeffs)]
        at_star = antiderivative(r_star, scaled, k)
        at_tip = antiderivative(length, scaled, k)
        out.append(sign_base * at_star + sign_tip * (at_tip - at_star))
    return tuple(out)


def foot_area_moments(a, b, c):
    """(I0, I1, I2) = integral_0^c r^k w(r)^2 dr, k = 0, 1, 2, of the trapezoidal foot (§3.2)."""
    return (
        c * (a * a + a * b + b * b) / 3.0,
        c**2 * (a * a + 2.0 * a * b + 3.0 * b * b) / 12.0,
        c**3 * (a * a + 3.0 * a * b + 6.0 * b * b) / 30.0,
    )


def drag_thrust_one_foot(v_n, omega, sin_theta, a, b, c, rho, drag_coefficient):
    """Eq. 1, one foot, split (translational, rotational) (§3.1, §3.3 decision):
    rho C_D sin(theta_f) int w [v_n |q|] dr and rho C_D sin(theta_f) int w [r omega |q|] dr."""
    scale = rho * drag_coefficient * sin_theta
    j0, j1 = linear_width_moments(v_n, omega, a, (b - a) / c, c, (0, 1), 1)
    return scale * v_n * j0, scale * omega * j1


def added_mass_tensor(theta, a, b, c, rho, rotational_scale):
    """(m11, m22, m61) of one foot (Eq. 2): rho pi sin^2 I0, rho pi cos^2 I0 and
    `rotational_scale` x rho pi/2 sin I1 (1 as printed, 2 by strip theory)."""
    i0, i1, _ = foot_area_moments(a, b, c)
    return (
        rho * math.pi * torch.sin(theta) ** 2 * i0,
        rho * math.pi * torch.cos(theta) ** 2 * i0,
        rotational_scale * rho * 0.5 * math.pi * torch.sin(theta) * i1,
    )


def body_drag(v, rho, frontal_area, drag_coefficient):
    """D = -(1/2) rho A C_D,body v |v| (§4.1)."""
    return -0.5 * rho * frontal_area * drag_coefficient * v * torch.abs(v)


def segment_normal_load(u_base, du_base, omega, alpha, length, rho, drag_coefficient, radius):
    """(N, Q): resultant and moment about the proximal end of the water's resistance normal to
    a cylinder (§5.3): drag (1/2) rho C_D (2 r_s) u|u| and added mass rho pi r_s^2 (normal
    acceleration) per length, u = u_base + s omega. The water pushes with -N, -Q."""
    unit = torch.ones_like(u_base)
    drag = rho * drag_coefficient * radius
    mass_per_length = rho * math.pi * radius * radius
    j0, j1 = linear_width_moments(u_base, omega, unit, 0.0 * unit, length, (0, 1), 2)
    force = drag * j0 + mass_per_length * (du_base * length + alpha * length**2 / 2.0)
    moment = drag * j1 + mass_per_length * (du_base * length**2 / 2.0 + alpha * length**3 / 3.0)
    return force, moment


def foot_normal_load(
    v_n, dv_n, sin_theta, omega, domega, a, b, c, rho, drag_coefficient, rotational_scale
):
    """(N, Q) of one foot's blade-element drag and added-mass loads normal to the foot, and
    their moment about the ankle (§5.3 external moment: the force at its centre of pressure
    Q / N). N sin(theta_f) is the foot's thrust of Eq. 1 and Eq. 2's m11 and m61 terms."""
    slope = (b - a) / c
    i0, i1, i2 = foot_area_moments(a, b, c)
    translational = rho * math.pi * sin_theta * dv_n  # m11 dv_n / sin(theta) / I0
    rotational = rotational_scale * rho * 0.5 * math.pi * domega  # m61 domega / sin / I1
    drag = rho * drag_coefficient
    j0, j1 = linear_width_moments(v_n, omega, a, slope, c, (0, 1), 2)
    force = drag * j0 + translational * i0 + rotational * i1
    moment = drag * j1 + translational * i1 + rotational * i2
    return force, moment
