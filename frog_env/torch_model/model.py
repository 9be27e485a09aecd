"""The swimming model of docs/model.md, written in plain PyTorch, equation by equation.

An independent twin of the compiled kernel (`frog_env.kernel.dynamics`): float64 tensors, every
operation differentiable, batched over any broadcastable stroke inputs. The section numbers
are those of docs/model.md. Shapes: strokes are flattened to a batch axis
(n,); time samples add a leading axis, (steps + 1, n).

    model = load_torch_model()
    model.params["foot.length"].requires_grad_()
    res = model.simulate(0.8, 60.0)
    res.peak_velocity.backward()       # d peak / d foot length in model.params[...].grad
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import torch

from frog_env.config import Config, load_config

# The config values the equations take, by their config key (SI units). Each is a 0-d
# tensor in `TorchFrogModel.params`, which a user may mark requires_grad.
PARAMETERS = (
    "fluid.density",
    "body.mass",
    "body.frontal_area",
    "body.drag_coefficient",
    "body.added_mass_coefficient",
    "foot.base_half_width",
    "foot.tip_half_width",
    "foot.length",
    "foot.drag_coefficient",
    "stroke.duration",
    "stroke.lateral_ratio",
    "leg.thigh_length",
    "leg.thigh_radius",
    "leg.thigh_mass",
    "leg.shank_length",
    "leg.shank_radius",
    "leg.shank_mass",
    "leg.foot_mass",
    "leg.ankle_start_forward",
    "leg.ankle_start_lateral",
    "leg.segment_drag_coefficient",
)


# ---------------------------------------------------------------------------------------
# §2 Prescribed foot kinematics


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


# ---------------------------------------------------------------------------------------
# §3 Blade-element integrals, exact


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

    def antiderivative(r, k):  # int_0^r sum_j coeffs_j r^(j + k) dr
        return sum(cj * r ** (j + k + 1) / (j + k + 1) for j, cj in enumerate(coeffs))

    safe_omega = torch.where(omega == 0.0, torch.ones_like(omega), omega)
    r_star = torch.where(omega == 0.0, torch.zeros_like(v_n), -v_n / safe_omega)
    r_star = torch.minimum(torch.clamp(r_star, min=0.0), length * torch.ones_like(r_star))
    sign_base, sign_tip = torch.sign(v_n), torch.sign(v_n + omega * length)
    out = []
    for k in powers_of_r:
        at_star = antiderivative(r_star, k)
        out.append(sign_base * at_star + sign_tip * (antiderivative(length, k) - at_star))
    return tuple(out)


class FootThrust(NamedTuple):
    drag_translational: torch.Tensor  # both feet, N
    drag_rotational: torch.Tensor
    added_mass_translational: torch.Tensor
    added_mass_rotational: torch.Tensor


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


def added_mass_tensor(theta, a, b, c, rho):
    """(m11, m22, m61) of one foot (Eq. 2): rho pi sin^2 I0, rho pi cos^2 I0, rho pi/2 sin I1."""
    i0, i1, _ = foot_area_moments(a, b, c)
    return (
        rho * math.pi * torch.sin(theta) ** 2 * i0,
        rho * math.pi * torch.cos(theta) ** 2 * i0,
        rho * 0.5 * math.pi * torch.sin(theta) * i1,
    )


def body_drag(v, rho, frontal_area, drag_coefficient):
    """D = -(1/2) rho A C_D,body v |v| (§4.1)."""
    return -0.5 * rho * frontal_area * drag_coefficient * v * torch.abs(v)


# ---------------------------------------------------------------------------------------
# §4 Forward model


class FootState(NamedTuple):
    """What the stroke prescribes at an instant, whatever the body does (§2, §3.2)."""

    v_t: torch.Tensor
    dv_t: torch.Tensor
    theta: torch.Tensor
    omega: torch.Tensor
    domega: torch.Tensor
    sin_theta: torch.Tensor
    m11: torch.Tensor  # Eq. 2, one foot
    amass_rot: torch.Tensor  # Eq. 2's omega terms, both feet, N

    def at(self, index) -> FootState:
        return FootState(*(x[index] for x in self))


def prescribed_foot(t, stroke, p) -> FootState:
    """The foot's motion (§2.3-2.5) and the added-mass terms that follow from it alone (Eq. 2)."""
    motion = foot_motion(t, p["stroke.duration"], *stroke)
    m11, m22, m61 = added_mass_tensor(
        motion.theta, p["eq.a"], p["eq.b"], p["foot.length"], p["fluid.density"]
    )
    v_l = p["stroke.lateral_ratio"] * motion.v_t  # §2.5 decision: v_l = lambda v_t
    amass_rot = 2.0 * (v_l * motion.omega * m22 + motion.domega * m61)  # Eq. 2, omega terms
    return FootState(*motion, torch.sin(motion.theta), m11, amass_rot)


class Forces(NamedTuple):
    acceleration: torch.Tensor  # dv/dt, m/s^2
    thrust: FootThrust
    body_drag: torch.Tensor  # D, N


def body_forces(v, foot: FootState, p) -> Forces:
    """m (1 + C_amass) dv/dt = T + D (§4.2) with T = 2 T_drag,foot + T_amass (§3), solved for
    dv/dt exactly: T_amass's dv_n/dt = dv_t/dt - dv/dt term moves to the left-hand side,
    (m (1 + C_amass) + 2 m11) dv/dt = 2 T_drag,foot + 2 m11 dv_t/dt + T_amass,rot + D."""
    v_n = foot.v_t - v  # §3.1: net translational velocity
    drag_t, drag_r = drag_thrust_one_foot(
        v_n,
        foot.omega,
        foot.sin_theta,
        p["eq.a"],
        p["eq.b"],
        p["foot.length"],
        p["fluid.density"],
        p["foot.drag_coefficient"],
    )
    drag_t, drag_r = p["eq.drag_feet"] * drag_t, p["eq.drag_feet"] * drag_r  # §3.4: both feet
    drag = body_drag(v, p["fluid.density"], p["body.frontal_area"], p["body.drag_coefficient"])
    body_inertia = p["body.mass"] * (1.0 + p["body.added_mass_coefficient"])
    dv = (drag_t + drag_r + 2.0 * foot.m11 * foot.dv_t + foot.amass_rot + drag) / (
        body_inertia + 2.0 * foot.m11
    )
    amass_trans = 2.0 * foot.m11 * (foot.dv_t - dv)  # Eq. 2, dv_n/dt term
    return Forces(dv, FootThrust(drag_t, drag_r, amass_trans, foot.amass_rot), drag)


def state_rates(v, foot: FootState, p):
    """d/dt of the integrated state (v, x, the impulses of the five force components)."""
    f = body_forces(v, foot, p)
    return torch.stack((f.acceleration, v, *f.thrust, f.body_drag))


def rk4_step(y, h, start: FootState, middle: FootState, end: FootState, p):
    """Classical RK4 on the state y (7, n), given the foot at the step's start, middle and
    end; v = y[0] is the only state the rates depend on."""
    k1 = state_rates(y[0], start, p)
    k2 = state_rates(y[0] + 0.5 * h * k1[0], middle, p)
    k3 = state_rates(y[0] + 0.5 * h * k2[0], middle, p)
    k4 = state_rates(y[0] + h * k3[0], end, p)
    return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


# ---------------------------------------------------------------------------------------
# §4 Peaks located between samples


def quintic_hermite(v, d):
    """Coefficients c0..c5 (each (n,)) of the quintic P(s) with P = v and P' = d at
    s = -1, 0, 1; v, d: (3, n), d being h dv/dt."""
    even = 0.5 * (v[2] + v[0]) - v[1]  # c2 + c4
    odd = 0.5 * (v[2] - v[0]) - d[1]  # c3 + c5
    c4 = 0.25 * (d[2] - d[0]) - even  # from P'(1) - P'(-1) = 4 c2 + 8 c4
    c5 = 0.5 * (0.5 * (d[2] + d[0]) - d[1] - 3.0 * odd)  # from P'(1) + P'(-1) - 2 P'(0)
    return v[1], d[1], even - c4, odd - c5, c4, c5


def nonzero(x):
    """x, with exact zeros replaced by -1: a divisor whose unused branch stays finite."""
    return torch.where(x == 0.0, -torch.ones_like(x), x)


def polynomial(coeffs, s):
    return sum(c * s**j for j, c in enumerate(coeffs))


def polynomial_slope(coeffs, s):
    return sum(j * c * s ** (j - 1) for j, c in enumerate(coeffs) if j > 0)


def polynomial_curvature(coeffs, s):
    return sum(j * (j - 1) * c * s ** (j - 2) for j, c in enumerate(coeffs) if j > 1)


def peak_velocity(v, a, h):
    """(peak, time) of v over the stroke, from samples v, a = dv/dt (steps + 1, n) (§4.3).

    The candidates are the samples and, on each step where dv/dt falls through zero, the
    maximum of the cubic Hermite interpolant of (v, dv/dt); the best is refined on the
    quintic Hermite interpolant through the samples before, at and after the step's end
    (§4.3: locate the peak between samples). The maximum is found by bisection on P' = 0
    without gradients; its value is P at that point, whose derivative with respect to any
    input is the partial one because P' = 0 there (an interior peak: dv/dt = 0).
    """
    steps = v.shape[0] - 1
    a0, a1, v0, v1 = a[:-1], a[1:], v[:-1], v[1:]
    falling = (a0 > 0.0) & (a1 <= 0.0)
    s = torch.where(falling, a0 / torch.where(falling, a0 - a1, torch.ones_like(a0)), 0.0)
    cubic = (
        v0 * (1 + 2 * s) * (1 - s) ** 2
        + h * a0 * s * (1 - s) ** 2
        + v1 * s * s * (3 - 2 * s)
        - h * a1 * s * s * (1 - s)
    )
    cubic = torch.where(falling, cubic, -math.inf)
    # Candidates in time order v_0, v_1, cubic_1, v_2, cubic_2, ...: the first best wins.
    candidates = torch.cat((v[:1], torch.stack((v1, cubic), 1).reshape(2 * steps, -1)))
    best = torch.argmax(candidates.detach(), 0)
    columns = torch.arange(v.shape[1], device=v.device)
    is_sample = (best % 2 == 1) | (best == 0)
    sample_k = (best + 1) // 2  # v_k sits at 2k - 1
    step_k = torch.where(is_sample, torch.ones_like(best), best // 2)  # cubic of step k at 2k
    centre = torch.clamp(step_k, max=steps - 1)
    rows = torch.stack((centre - 1, centre, centre + 1)).clamp(0, steps)
    coeffs = quintic_hermite(v[rows, columns], h * a[rows, columns])
    with torch.no_grad():
        lo = (step_k - 1 - centre).to(v.dtype)
        hi = (step_k - centre).to(v.dtype)
        plain = tuple(c.detach() for c in coeffs)
        for _ in range(60):  # bisection on the sign of P' (P' > 0 at lo, <= 0 at hi)
            mid = 0.5 * (lo + hi)
            rising = polynomial_slope(plain, mid) > 0.0
            lo, hi = torch.where(rising, mid, lo), torch.where(rising, hi, mid)
        s_star = 0.5 * (lo + hi)
    value = polynomial(coeffs, s_star)
    # One Newton step with gradients: the implicit derivative of the peak's time.
    s_grad = s_star - polynomial_slope(coeffs, s_star) / nonzero(
        polynomial_curvature(coeffs, s_star)
    )
    sample_value = v[sample_k.clamp(max=steps), columns]
    peak = torch.where(is_sample, sample_value, value)
    time = torch.where(is_sample, sample_k.to(v.dtype) * h, (centre + s_grad) * h)
    return peak, time


def sampled_maximum(y, h):
    """(value, time) of the largest value of y (steps + 1, n), refined between samples (§4.3).

    On the quartic through the five samples around the largest one (shifted inwards near
    the ends), by Newton steps from the vertex of the parabola through its neighbours; the
    vertex where the quartic does not curve down or its maximum leaves the sample's two
    neighbouring steps; the sample itself at the first or last sample or where the samples
    do not curve down.
    """
    last = y.shape[0] - 1
    columns = torch.arange(y.shape[1], device=y.device)
    k = torch.argmax(y.detach(), 0)
    near = torch.stack((k - 1, k, k + 1)).clamp(0, last)
    before, at, after = y[near, columns]
    curvature = before - 2.0 * at + after
    interior = (k > 0) & (k < last) & (curvature < 0.0)
    safe_curvature = torch.where(interior, curvature, -torch.ones_like(curvature))
    vertex = 0.5 * (before - after) / safe_curvature
    vertex_value = at - 0.25 * (before - after) * vertex
    c = k.clamp(2, last - 2)
    f = y[torch.stack([c + i for i in range(-2, 3)]), columns]  # f(-2) .. f(2)
    quartic = (
        f[2],
        (f[0] - 8.0 * f[1] + 8.0 * f[3] - f[4]) / 12.0,
        (-f[0] + 16.0 * f[1] - 30.0 * f[2] + 16.0 * f[3] - f[4]) / 24.0,
        (-f[0] + 2.0 * f[1] - 2.0 * f[3] + f[4]) / 12.0,
        (f[0] - 4.0 * f[1] + 6.0 * f[2] - 4.0 * f[3] + f[4]) / 24.0,
    )
    offset = (k - c).to(y.dtype)
    with torch.no_grad():
        plain = tuple(q.detach() for q in quartic)
        s = offset + vertex.detach()
        curving = torch.ones_like(s, dtype=torch.bool)
        for _ in range(8):  # Newton converges from the vertex in about 3 steps
            bend = polynomial_curvature(plain, s)
            curving &= bend < 0.0
            s = torch.where(
                curving,
                s - polynomial_slope(plain, s) / torch.where(curving, bend, -torch.ones_like(bend)),
                s,
            )
        on_quartic = curving & (torch.abs(s - offset) <= 1.0)
    s_grad = s - polynomial_slope(quartic, s) / nonzero(polynomial_curvature(quartic, s))
    value = torch.where(on_quartic, polynomial(quartic, s), vertex_value)
    step = torch.where(on_quartic, s_grad - offset, vertex)
    value = torch.where(interior, value, at)
    time = (k.to(y.dtype) + torch.where(interior, step, torch.zeros_like(step))) * h
    return value, time


# ---------------------------------------------------------------------------------------
# §5 Inverse dynamics of the leg


def cross(ax, ay, bx, by):
    return ax * by - ay * bx


def two_link_angles(px, py, l1, l2):
    """Thigh and shank angles (from +x towards +y) putting the ankle at (px, py) (§5.1
    decision: planar two-link inverse kinematics), the knee on the outer side."""
    cos_knee = (px * px + py * py - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)  # law of cosines
    knee = torch.arccos(torch.clamp(cos_knee, -1.0, 1.0))
    thigh = torch.atan2(py, px) - torch.atan2(l2 * torch.sin(knee), l1 + l2 * torch.cos(knee))
    return thigh, thigh + knee


def two_link_rates(phi1, phi2, vx, vy, l1, l2):
    """(w1, w2) solving J (w1, w2) = (vx, vy), J = d(ankle)/d(phi1, phi2) of the two links."""
    j11, j12 = -l1 * torch.sin(phi1), -l2 * torch.sin(phi2)
    j21, j22 = l1 * torch.cos(phi1), l2 * torch.cos(phi2)
    det = j11 * j22 - j12 * j21
    return (j22 * vx - j12 * vy) / det, (-j21 * vx + j11 * vy) / det


def cylinder_inertia(mass, length, radius, paper_formula):
    """Central inertia of a solid cylinder about a transverse axis, m (l^2/12 + r^2/4) (§5.2
    decision), or Richards (2008) Appendix B's m (l^2/16 + r^2/12)."""
    if paper_formula:
        return mass * (length**2 / 16.0 + radius**2 / 12.0)
    return mass * (length**2 / 12.0 + radius**2 / 4.0)


def trapezoid_plate(mass, a, b, c):
    """(centre of mass from the ankle, central inertia) of a uniform trapezoidal foot plate
    of half-widths a, b and length c, rotating in its own plane about the ankle (§1.3)."""
    area = c * (a + b)  # full widths 2w: the 2 cancels in each ratio below
    first = c * c * (a + 2.0 * b) / 3.0  # int r 2 w dr
    second = c**3 * (a + 3.0 * b) / 6.0  # int r^2 2 w dr
    com = first / area
    return com, mass * (second / area - com * com)


def point_acceleration(base_x, base_y, r, phi, w, alpha):
    """Acceleration of the point at r along a segment of angle phi, rate w, acceleration
    alpha, whose base accelerates by (base_x, base_y)."""
    return (
        base_x - r * (alpha * torch.sin(phi) + w * w * torch.cos(phi)),
        base_y + r * (alpha * torch.cos(phi) - w * w * torch.sin(phi)),
    )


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


def foot_normal_load(v_n, dv_n, foot: FootState, a, b, c, rho, drag_coefficient):
    """(N, Q) of one foot's blade-element drag and added-mass loads normal to the foot, and
    their moment about the ankle (§5.3 external moment: the force at its centre of pressure
    Q / N). N sin(theta_f) is the foot's thrust of Eq. 1 and Eq. 2's m11 and m61 terms."""
    slope = (b - a) / c
    i0, i1, i2 = foot_area_moments(a, b, c)
    translational = rho * math.pi * foot.sin_theta * dv_n  # m11 dv_n / sin(theta) / I0
    rotational = rho * 0.5 * math.pi * foot.domega  # m61 domega / sin(theta) / I1
    drag = rho * drag_coefficient
    j0, j1 = linear_width_moments(v_n, foot.omega, a, slope, c, (0, 1), 2)
    force = drag * j0 + translational * i0 + rotational * i1
    moment = drag * j1 + translational * i1 + rotational * i2
    return force, moment


def chain_moments(segments):
    """Moments at the proximal joints of a planar chain by Newton-Euler, distal to proximal.

    segments: proximal first, each a dict with the joint (jx, jy), centre of mass (gx, gy),
    mass m, central inertia I, angular acceleration alpha, absolute centre-of-mass
    acceleration (ax, ay), and the water's force (wx, wy) at the joint and moment wm about
    it. Newton: F_i = m a - W + F_(i+1); Euler about the joint:
    M_i = I alpha + (G - p) x m a - W_m + M_(i+1) + (p_(i+1) - p) x F_(i+1).
    Returns the moments, proximal first.
    """
    fx = fy = moment = 0.0
    distal = None
    out = []
    for s in reversed(segments):
        lever = (0.0, 0.0) if distal is None else (distal["jx"] - s["jx"], distal["jy"] - s["jy"])
        moment = (
            s["I"] * s["alpha"]
            + s["m"] * cross(s["gx"] - s["jx"], s["gy"] - s["jy"], s["ax"], s["ay"])
            - s["wm"]
            + moment
            + cross(*lever, fx, fy)
        )
        fx, fy = s["m"] * s["ax"] - s["wx"] + fx, s["m"] * s["ay"] - s["wy"] + fy
        out.append(moment)
        distal = s
    return out[::-1]


class JointPowers(NamedTuple):
    hip: torch.Tensor  # W, both legs: 2 M omega_joint
    knee: torch.Tensor
    ankle: torch.Tensor
    internal: torch.Tensor  # sum over joints of the inertial share
    external: torch.Tensor
    hydrodynamic: torch.Tensor
    extension: torch.Tensor  # hip-ankle distance / (thigh + shank)


def joint_powers(t, foot: FootState, v, acceleration, stroke, p, paper_inertia) -> JointPowers:
    """Power at hip, knee and ankle of both legs at times t, with body velocity v and
    acceleration dv/dt and the foot's state `foot` (§5.2, §5.4): M_j from the chain's Newton-Euler
    inverse dynamics, M = M_internal + M_external + M_hydrodynamic, times the joint's rate
    (the distal segment's angular velocity less the proximal one's)."""
    trans = stroke[0]
    duration, lam = p["stroke.duration"], p["stroke.lateral_ratio"]
    l1, l2, rho = p["leg.thigh_length"], p["leg.shank_length"], p["fluid.density"]
    # The ankle path (§5.1 decision): aft with the foot, outward by lambda times as much.
    travel = ankle_travel(t, duration, trans)
    px, py = p["leg.ankle_start_forward"] - travel, p["leg.ankle_start_lateral"] + lam * travel
    vx, vy = -foot.v_t, lam * foot.v_t
    ax_rel, ay_rel = -foot.dv_t, lam * foot.dv_t
    phi1, phi2 = two_link_angles(px, py, l1, l2)
    w1, w2 = two_link_rates(phi1, phi2, vx, vy, l1, l2)
    # Angular accelerations: J alpha = ankle acceleration - the links' centripetal terms.
    cx, cy = point_acceleration(0.0, 0.0, l1, phi1, w1, 0.0)
    cx, cy = point_acceleration(cx, cy, l2, phi2, w2, 0.0)
    alpha1, alpha2 = two_link_rates(phi1, phi2, ax_rel - cx, ay_rel - cy, l1, l2)
    kx, ky = l1 * torch.cos(phi1), l1 * torch.sin(phi1)
    # Absolute accelerations (the body's a along x included) of knee and centres of mass.
    knee_ax, knee_ay = point_acceleration(acceleration, 0.0, l1, phi1, w1, alpha1)
    a1 = point_acceleration(acceleration, 0.0, 0.5 * l1, phi1, w1, alpha1)
    a2 = point_acceleration(knee_ax, knee_ay, 0.5 * l2, phi2, w2, alpha2)
    foot_com, foot_inertia = trapezoid_plate(
        p["leg.foot_mass"], p["foot.base_half_width"], p["foot.tip_half_width"], p["foot.length"]
    )
    a3 = point_acceleration(
        acceleration + ax_rel, ay_rel, foot_com, foot.theta, foot.omega, foot.domega
    )
    # Water loads normal to each segment (§5.3), the segments' normal n = (-sin phi, cos phi).
    n_foot, q_foot = foot_normal_load(
        foot.v_t - v,
        foot.dv_t - acceleration,
        foot,
        p["eq.a"],
        p["eq.b"],
        p["foot.length"],
        rho,
        p["foot.drag_coefficient"] * p["eq.drag_feet"] / 2.0,
    )
    cd, r1, r2 = p["leg.segment_drag_coefficient"], p["leg.thigh_radius"], p["leg.shank_radius"]
    n_thigh, q_thigh = segment_normal_load(
        -v * torch.sin(phi1), -acceleration * torch.sin(phi1), w1, alpha1, l1, rho, cd, r1
    )
    knee_vx, knee_vy = v - l1 * w1 * torch.sin(phi1), l1 * w1 * torch.cos(phi1)
    n_shank, q_shank = segment_normal_load(
        -knee_vx * torch.sin(phi2) + knee_vy * torch.cos(phi2),
        -knee_ax * torch.sin(phi2) + knee_ay * torch.cos(phi2),
        w2,
        alpha2,
        l2,
        rho,
        cd,
        r2,
    )

    def water(n, q, phi):  # force -N n at the proximal joint and moment -Q
        return {"wx": n * torch.sin(phi), "wy": -n * torch.cos(phi), "wm": -q}

    zero = torch.zeros_like(v)
    dry = {"wx": zero, "wy": zero, "wm": zero}
    massless = {"m": 0.0, "I": 0.0}
    inertias = (
        cylinder_inertia(p["leg.thigh_mass"], l1, r1, paper_inertia),
        cylinder_inertia(p["leg.shank_mass"], l2, r2, paper_inertia),
        foot_inertia,
    )
    geometry = (
        {
            "jx": 0.0,
            "jy": 0.0,
            "gx": 0.5 * kx,
            "gy": 0.5 * ky,
            "alpha": alpha1,
            "ax": a1[0],
            "ay": a1[1],
        },
        {
            "jx": kx,
            "jy": ky,
            "gx": kx + 0.5 * l2 * torch.cos(phi2),
            "gy": ky + 0.5 * l2 * torch.sin(phi2),
            "alpha": alpha2,
            "ax": a2[0],
            "ay": a2[1],
        },
        {
            "jx": px,
            "jy": py,
            "gx": px + foot_com * torch.cos(foot.theta),
            "gy": py + foot_com * torch.sin(foot.theta),
            "alpha": foot.domega,
            "ax": a3[0],
            "ay": a3[1],
        },
    )
    masses = (p["leg.thigh_mass"], p["leg.shank_mass"], p["leg.foot_mass"])
    internal = chain_moments(
        [{**g, "m": m, "I": i, **dry} for g, m, i in zip(geometry, masses, inertias, strict=True)]
    )
    external = chain_moments(
        [
            {**geometry[0], **massless, **dry},
            {**geometry[1], **massless, **dry},
            {**geometry[2], **massless, **water(n_foot, q_foot, foot.theta)},
        ]
    )
    hydrodynamic = chain_moments(
        [
            {**geometry[0], **massless, **water(n_thigh, q_thigh, phi1)},
            {**geometry[1], **massless, **water(n_shank, q_shank, phi2)},
            {**geometry[2], **massless, **dry},
        ]
    )
    rates = (2.0 * w1, 2.0 * (w2 - w1), 2.0 * (foot.omega - w2))  # both legs
    share = [
        sum(r * m for r, m in zip(rates, part, strict=True))
        for part in (internal, external, hydrodynamic)
    ]
    hip, knee, ankle = (
        r * (i + e + h) for r, i, e, h in zip(rates, internal, external, hydrodynamic, strict=True)
    )
    extension = torch.sqrt(px * px + py * py) / (l1 + l2)
    return JointPowers(hip, knee, ankle, *share, extension)


def simpson(samples, h):
    """Simpson's rule over equally spaced samples (steps + 1, ...), steps even (§5.4)."""
    weights = torch.ones(samples.shape[0], dtype=samples.dtype, device=samples.device)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return h / 3.0 * torch.tensordot(weights, samples, dims=1)


# ---------------------------------------------------------------------------------------
# The model


class TorchStrokeResult(dict):
    """Summaries of `TorchFrogModel.simulate` by name, as items or attributes (batch shape),
    plus `t` (steps + 1,) and the sampled `velocity` (batch shape + (steps + 1,))."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"TorchStrokeResult has no field {name!r}") from None


class TorchFrogModel:
    """The model of docs/model.md with one configuration, in PyTorch.

    `params` maps each key of PARAMETERS to a 0-d tensor (device, dtype of the model); mark
    any of them requires_grad to differentiate the results with respect to it. The readings
    `widths`, `eq1_feet`, `work` and `leg.segment_inertia` of the config are honoured.
    """

    def __init__(self, config: Config, device="cpu", dtype=torch.float64):
        if config.readings.velocity_reference != "com":
            raise ValueError(
                "the torch model reports the COM velocity only "
                f"(readings.velocity_reference is {config.readings.velocity_reference!r})"
            )
        self.config = config
        self.device, self.dtype = torch.device(device), dtype
        values = config.to_dict()
        self.params = {
            key: torch.tensor(
                float(values[key.split(".")[0]][key.split(".")[1]]), device=self.device, dtype=dtype
            )
            for key in PARAMETERS
        }
        self.work_reading = config.readings.work  # absolute | net (§5.5)
        self.paper_inertia = config.leg.segment_inertia == "paper"
        self.steps = config.numerics.steps

    def to(self, device=None, dtype=None) -> TorchFrogModel:
        """This model on another device or dtype (a copy; parameters detached)."""
        out = TorchFrogModel(self.config, device or self.device, dtype or self.dtype)
        out.params = {k: v.detach().to(out.device, out.dtype) for k, v in self.params.items()}
        return out

    def equation_params(self) -> dict:
        """`params` plus what the readings make of them: the foot widths Eq. 1-2 take
        (eq.a, eq.b) and the feet Eq. 1 is multiplied by (eq.drag_feet)."""
        p = dict(self.params)
        width = 2.0 if self.config.readings.widths == "full" else 1.0  # widths Eq. 1-2 take
        p["eq.a"], p["eq.b"] = width * p["foot.base_half_width"], width * p["foot.tip_half_width"]
        p["eq.drag_feet"] = 2.0 if self.config.readings.eq1_feet == "per_foot" else 1.0
        return p

    def _inputs(self, trans, rot, phase, v0):
        tensors = []
        for name, x in zip(("trans", "rot", "phase", "v0"), (trans, rot, phase, v0), strict=True):
            try:
                tensors.append(torch.as_tensor(x, dtype=self.dtype, device=self.device))
            except (TypeError, ValueError, RuntimeError):
                raise ValueError(
                    f"{name} must be a number or a tensor of numbers (got {x!r})"
                ) from None
        try:
            tensors = torch.broadcast_tensors(*tensors)
        except RuntimeError:
            shapes = ", ".join(
                f"{n}{tuple(x.shape)}"
                for n, x in zip(("trans", "rot", "phase", "v0"), tensors, strict=True)
            )
            raise ValueError(f"stroke inputs do not broadcast together: {shapes}") from None
        for name, x in zip(("trans", "rot", "phase", "v0"), tensors, strict=True):
            bad = ~torch.isfinite(x.detach())
            if bad.any():
                raise ValueError(
                    f"{name} must be finite (got {x.detach()[bad].flatten()[0].item()})"
                )
        phase = tensors[2].detach()
        if (phase.abs() > 1.0).any():
            raise ValueError(
                "phase is a fraction of the stroke and must lie in [-1, 1] "
                f"(got {phase[phase.abs() > 1.0].flatten()[0].item()})"
            )
        return tensors

    def simulate(
        self, trans, rot, phase=0.0, v0=0.0, steps: int | None = None
    ) -> TorchStrokeResult:
        """Simulate power strokes (docs/model.md §2-5): `trans` V_t (m/s), `rot` W_r (rad/s),
        `phase` the rotation lag as a fraction of the stroke (phi = pi phase), `v0` the start
        velocity (m/s), numbers or tensors that broadcast; `steps` RK4 steps (even; default
        the config's numerics.steps). Returns FrogModel.simulate's summaries as tensors."""
        steps = self.steps if steps is None else int(steps)
        if steps < 4 or steps % 2:
            raise ValueError(f"steps must be an even integer >= 4 (got {steps})")
        trans, rot, phase, v0 = self._inputs(trans, rot, phase, v0)
        shape = trans.shape
        stroke = (trans.reshape(-1), rot.reshape(-1), math.pi * phase.reshape(-1))
        p = self.equation_params()
        duration = p["stroke.duration"]
        h = duration / steps
        # §4: v(0) = v0; RK4 over the stroke, distance and impulses as quadrature states.
        y = torch.cat(
            (v0.reshape(1, -1), torch.zeros(6, v0.numel(), dtype=self.dtype, device=self.device))
        )
        # The prescribed foot on the half-step grid, shared by RK4's stages.
        t_half = 0.5 * h * torch.arange(2 * steps + 1, dtype=self.dtype, device=self.device)
        foot = prescribed_foot(t_half[:, None], stroke, p)
        states = [y]
        for k in range(steps):
            y = rk4_step(y, h, foot.at(2 * k), foot.at(2 * k + 1), foot.at(2 * k + 2), p)
            states.append(y)
        t = t_half[::2]
        velocity = torch.stack([s[0] for s in states])  # (steps + 1, n)
        samples = foot.at(slice(None, None, 2))
        forces = body_forces(velocity, samples, p)
        out = self._summaries(velocity, forces, states, h, duration)
        out.update(
            self._work(
                t,
                samples,
                velocity,
                forces,
                stroke,
                p,
                h,
                duration,
                out["distance"],
                out["impulse_total"] + out["impulse_body_drag"],
            )
        )
        self._check_reach(out["leg_extension_max"], stroke)
        result = TorchStrokeResult({k: v.reshape(shape) for k, v in out.items()})
        for name, value in result.items():
            if not torch.isfinite(value.detach()).all():
                raise ValueError(
                    f"{name} is not finite for some stroke (a parameter out of range?)"
                )
        result["t"], result["velocity"] = t, velocity.T.reshape(*shape, steps + 1)
        return result

    def _summaries(self, velocity, forces, states, h, duration):
        """§4.3 outputs of the sampled stroke."""
        thrust_parts = forces.thrust
        thrust = sum(thrust_parts)
        drag = thrust_parts.drag_translational + thrust_parts.drag_rotational
        amass = thrust_parts.added_mass_translational + thrust_parts.added_mass_rotational
        peak, peak_time = peak_velocity(velocity, forces.acceleration, h)
        glide = velocity[-1]
        thrust_max, thrust_max_t = sampled_maximum(thrust, h)
        minus_min, thrust_min_t = sampled_maximum(-thrust, h)
        end, half = states[-1], states[len(states) // 2]
        dt, dr, at, ar, bd = end[2], end[3], end[4], end[5], end[6]
        total = dt + dr + at + ar
        first_half = half[2] + half[3] + half[4] + half[5]
        return {
            "peak_velocity": peak,
            "peak_velocity_time": peak_time,
            "glide_velocity": glide,
            "deceleration_pct": torch.where(
                peak > 0.0,
                100.0 * (peak - glide) / torch.where(peak > 0.0, peak, torch.ones_like(peak)),
                torch.zeros_like(peak),
            ),
            "distance": end[1],
            "peak_thrust": thrust_max,
            "peak_thrust_time": thrust_max_t,
            "peak_thrust_time_frac": thrust_max_t / duration,
            "peak_negative_thrust": torch.clamp(minus_min, min=0.0),
            "peak_negative_thrust_time": thrust_min_t,
            "peak_negative_thrust_time_frac": thrust_min_t / duration,
            "peak_drag_thrust": sampled_maximum(drag, h)[0],
            "peak_added_mass_thrust": sampled_maximum(amass, h)[0],
            "impulse_total": total,
            "impulse_translational": dt + at,
            "impulse_rotational": dr + ar,
            "impulse_drag": dt + dr,
            "impulse_added_mass": at + ar,
            "impulse_drag_translational": dt,
            "impulse_drag_rotational": dr,
            "impulse_added_mass_translational": at,
            "impulse_added_mass_rotational": ar,
            "impulse_body_drag": bd,
            "impulse_first_half": first_half,
            "impulse_second_half": total - first_half,
        }

    def _work(self, t, foot, velocity, forces, stroke, p, h, duration, distance, net_impulse):
        """§5.4-5.5: joint work of both legs by Simpson's rule over the samples, COM work and
        efficiency in the configured reading (readings.work)."""
        powers = joint_powers(
            t[:, None], foot, velocity, forces.acceleration, stroke, p, self.paper_inertia
        )
        net = {j: simpson(getattr(powers, j), h) for j in ("hip", "knee", "ankle")}
        absolute = {j: simpson(torch.abs(getattr(powers, j)), h) for j in ("hip", "knee", "ankle")}
        positive = sum(
            simpson(torch.clamp(getattr(powers, j), min=0.0), h) for j in ("hip", "knee", "ankle")
        )
        demand = torch.abs(powers.hip) + torch.abs(powers.knee) + torch.abs(powers.ankle)
        if self.work_reading == "net":
            # Literal reading: mean net force (T + D) over the stroke times distance, and the
            # signed Eq. 10 work.
            com_work = net_impulse / duration * distance
            joint_work = net["hip"] + net["knee"] + net["ankle"]
        else:
            # Revised decision (§5.5): x(t_ps) (1/t_ps) int |F_net| dt, F_net = the effective
            # mass times dv/dt; the joints' work positive and negative alike.
            net_force = sum(forces.thrust) + forces.body_drag
            com_work = distance * simpson(torch.abs(net_force), h) / duration
            joint_work = absolute["hip"] + absolute["knee"] + absolute["ankle"]
        efficiency = torch.where(
            joint_work > 0.0,
            com_work / torch.where(joint_work > 0.0, joint_work, torch.ones_like(joint_work)),
            torch.zeros_like(joint_work),
        )
        return {
            "com_work": com_work,
            "joint_work": joint_work,
            "efficiency": efficiency,
            **{f"joint_work_{j}": absolute[j] for j in ("hip", "knee", "ankle")},
            "joint_work_internal": simpson(powers.internal, h),
            "joint_work_external": simpson(powers.external, h),
            "joint_work_hydrodynamic": simpson(powers.hydrodynamic, h),
            "leg_extension_max": powers.extension.max(0).values,
            "joint_work_net": net["hip"] + net["knee"] + net["ankle"],
            **{f"joint_work_net_{j}": net[j] for j in ("hip", "knee", "ankle")},
            "joint_work_positive": positive,
            "peak_joint_power": demand.max(0).values,
        }

    def _check_reach(self, extension, stroke):
        beyond = ~(extension.detach() < 1.0)
        if beyond.any():
            i = int(torch.nonzero(beyond)[0])
            raise ValueError(
                f"stroke trans={stroke[0][i].item():g} m/s, rot={stroke[1][i].item():g} rad/s, "
                f"phase={stroke[2][i].item() / math.pi:g}: the ankle path leaves the leg's reach "
                f"(largest hip-ankle distance {extension[i].item():.4g} of thigh + shank)"
            )


def load_torch_model(
    config: str | Path | Mapping[str, Any] | Config | None = None, device="cpu", dtype=torch.float64
) -> TorchFrogModel:
    """The torch twin of `frog_env.load_model(config)` (same configuration rules)."""
    return TorchFrogModel(load_config(config), device=device, dtype=dtype)
