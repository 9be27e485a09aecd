"""§5 of docs/model.md, the inverse dynamics of the leg, in torch: the ankle's path, the
two-link leg's angles and rates, the chain's Newton-Euler moments, the joints' powers and
the legs' forward momentum (§4.5). Planar, in the body frame (x forward, y outward, origin
at the hip); each function is for one leg, the powers and momentum count both.

Shapes: time samples (samples, 1) or (samples, n) against strokes (n,).
"""

from __future__ import annotations

from typing import NamedTuple

import torch

from .dynamics import FootState
from .hydrodynamics import foot_normal_load, segment_normal_load
from .kinematics import ankle_travel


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


def point_velocity(r, phi, w):
    """Velocity of the point at r along a segment of angle phi turning at rate w, relative
    to the segment's base."""
    return -r * w * torch.sin(phi), r * w * torch.cos(phi)


def point_acceleration(base_x, base_y, r, phi, w, alpha):
    """Acceleration of the point at r along a segment of angle phi, rate w, acceleration
    alpha, whose base accelerates by (base_x, base_y)."""
    return (
        base_x - r * (alpha * torch.sin(phi) + w * w * torch.cos(phi)),
        base_y + r * (alpha * torch.cos(phi) - w * w * torch.sin(phi)),
    )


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


class LegMotion(NamedTuple):
    """The leg's pose and motion relative to the hip at the samples (§5.1)."""

    px: torch.Tensor  # ankle position, m
    py: torch.Tensor
    ax: torch.Tensor  # ankle acceleration, m/s^2
    ay: torch.Tensor
    phi1: torch.Tensor  # thigh and shank angles, rad
    phi2: torch.Tensor
    w1: torch.Tensor  # their rates, rad/s
    w2: torch.Tensor
    alpha1: torch.Tensor  # their accelerations, rad/s^2
    alpha2: torch.Tensor


def ankle_position(t, trans, p):
    """The ankle relative to the hip (§5.1 decision: aft with the foot, outward by lambda
    times as much)."""
    travel = ankle_travel(t, p["stroke.duration"], trans)
    lam = p["stroke.lateral_ratio"]
    return p["leg.ankle_start_forward"] - travel, p["leg.ankle_start_lateral"] + lam * travel


def leg_extension(px, py, p):
    """Hip-ankle distance over the leg's reach, thigh + shank (the chain is singular at 1)."""
    return torch.sqrt(px * px + py * py) / (p["leg.thigh_length"] + p["leg.shank_length"])


def leg_motion(t, foot: FootState, trans, p) -> LegMotion:
    """The ankle path and the two-link angles, rates and accelerations that follow it."""
    lam = p["stroke.lateral_ratio"]
    l1, l2 = p["leg.thigh_length"], p["leg.shank_length"]
    px, py = ankle_position(t, trans, p)
    vx, vy = -foot.v_t, lam * foot.v_t
    ax, ay = -foot.dv_t, lam * foot.dv_t
    phi1, phi2 = two_link_angles(px, py, l1, l2)
    w1, w2 = two_link_rates(phi1, phi2, vx, vy, l1, l2)
    # Angular accelerations: J alpha = ankle acceleration - the links' centripetal terms.
    cx, cy = point_acceleration(0.0, 0.0, l1, phi1, w1, 0.0)
    cx, cy = point_acceleration(cx, cy, l2, phi2, w2, 0.0)
    alpha1, alpha2 = two_link_rates(phi1, phi2, ax - cx, ay - cy, l1, l2)
    return LegMotion(px, py, ax, ay, phi1, phi2, w1, w2, alpha1, alpha2)


def joint_powers(t, foot: FootState, v, acceleration, trans, p, paper_inertia) -> JointPowers:
    """Power at hip, knee and ankle of both legs at times t, with body velocity v and
    acceleration dv/dt and the foot's state `foot` (§5.2, §5.4): M_j from the chain's
    Newton-Euler inverse dynamics, M = M_internal + M_external + M_hydrodynamic, times the
    joint's rate (the distal segment's angular velocity less the proximal one's)."""
    leg = leg_motion(t, foot, trans, p)
    phi1, phi2, w1, w2, alpha1, alpha2 = leg[4:]
    l1, l2, rho = p["leg.thigh_length"], p["leg.shank_length"], p["fluid.density"]
    kx, ky = l1 * torch.cos(phi1), l1 * torch.sin(phi1)
    # Absolute accelerations (the body's a along x included) of knee and centres of mass.
    knee_ax, knee_ay = point_acceleration(acceleration, 0.0, l1, phi1, w1, alpha1)
    a1 = point_acceleration(acceleration, 0.0, 0.5 * l1, phi1, w1, alpha1)
    a2 = point_acceleration(knee_ax, knee_ay, 0.5 * l2, phi2, w2, alpha2)
    foot_com, foot_inertia = trapezoid_plate(
        p["leg.foot_mass"], p["foot.base_half_width"], p["foot.tip_half_width"], p["foot.length"]
    )
    a3 = point_acceleration(
        acceleration + leg.ax, leg.ay, foot_com, foot.theta, foot.omega, foot.domega
    )
    # Water loads normal to each segment (§5.3), the segments' normal n = (-sin phi, cos phi).
    n_foot, q_foot = foot_normal_load(
        foot.v_t - v,
        foot.dv_t - acceleration,
        foot.sin_theta,
        foot.omega,
        foot.domega,
        p["eq.a"],
        p["eq.b"],
        p["foot.length"],
        rho,
        p["foot.drag_coefficient"] * p["eq.drag_feet"] / 2.0,
        p["eq.m61"],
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
        {"jx": 0.0, "jy": 0.0, "gx": 0.5 * kx, "gy": 0.5 * ky, "alpha": alpha1},
        {
            "jx": kx,
            "jy": ky,
            "gx": kx + 0.5 * l2 * torch.cos(phi2),
            "gy": ky + 0.5 * l2 * torch.sin(phi2),
            "alpha": alpha2,
        },
        {
            "jx": leg.px,
            "jy": leg.py,
            "gx": leg.px + foot_com * torch.cos(foot.theta),
            "gy": leg.py + foot_com * torch.sin(foot.theta),
            "alpha": foot.domega,
        },
    )
    geometry = [{**g, "ax": a[0], "ay": a[1]} for g, a in zip(geometry, (a1, a2, a3), strict=True)]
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
    return JointPowers(hip, knee, ankle, *share, leg_extension(leg.px, leg.py, p))


def legs_forward_momentum(t, foot: FootState, trans, p):
    """(P_legs, dP_legs/dt): the forward momentum of both legs relative to the body and its
    rate (kg m/s, N), from the centres of mass of thigh, shank and foot (§4.5)."""
    leg = leg_motion(t, foot, trans, p)
    phi1, phi2, w1, w2, alpha1, alpha2 = leg[4:]
    l1, l2 = p["leg.thigh_length"], p["leg.shank_length"]
    foot_com, _ = trapezoid_plate(
        p["leg.foot_mass"], p["foot.base_half_width"], p["foot.tip_half_width"], p["foot.length"]
    )
    knee_vx, _ = point_velocity(l1, phi1, w1)
    knee_ax, _ = point_acceleration(0.0, 0.0, l1, phi1, w1, alpha1)
    velocities = (
        point_velocity(0.5 * l1, phi1, w1)[0],
        knee_vx + point_velocity(0.5 * l2, phi2, w2)[0],
        -foot.v_t + point_velocity(foot_com, foot.theta, foot.omega)[0],
    )
    accelerations = (
        point_acceleration(0.0, 0.0, 0.5 * l1, phi1, w1, alpha1)[0],
        point_acceleration(knee_ax, 0.0, 0.5 * l2, phi2, w2, alpha2)[0],
        point_acceleration(leg.ax, 0.0, foot_com, foot.theta, foot.omega, foot.domega)[0],
    )
    masses = (p["leg.thigh_mass"], p["leg.shank_mass"], p["leg.foot_mass"])
    momentum = sum(m * v for m, v in zip(masses, velocities, strict=True))
    rate = sum(m * a for m, a in zip(masses, accelerations, strict=True))
    return 2.0 * momentum, 2.0 * rate


def simpson(samples, h):
    """Simpson's rule over equally spaced samples (steps + 1, ...), steps even (§5.4)."""
    weights = torch.ones(samples.shape[0], dtype=samples.dtype, device=samples.device)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return h / 3.0 * torch.tensordot(weights, samples, dims=1)
