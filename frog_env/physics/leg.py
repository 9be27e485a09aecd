"""Inverse dynamics of the hind leg: joint angles, moments and rates (docs/model.md §5).

Planar, in the body frame (x forward, y outward from the midline, origin at the hip; the
body translates along x and does not turn). The leg is a chain hip -> thigh -> knee ->
shank -> ankle -> foot. Segment angles are measured like the foot angle theta_f, from the
+x axis towards +y, so the foot's axis is (cos theta_f, sin theta_f) and 90 deg is broadside.
Both legs are mirror images; each function here is for one leg.

Elementwise (scalars or broadcasting arrays, arithmetic and numpy ufuncs only), so that
`frog_env.kernel.builds` can compile the same code with numba.
"""

from typing import NamedTuple

import numpy as np

from . import kinematics


class LegParameters(NamedTuple):
    """One leg, as the compiled kernel takes it (SI units; inertias about each centre)."""

    thigh_mass: float
    shank_mass: float
    foot_mass: float
    thigh_inertia: float
    shank_inertia: float
    foot_inertia: float
    thigh_length: float
    shank_length: float
    foot_com: float  # distance of the foot's centre of mass from the ankle
    thigh_radius: float
    shank_radius: float
    segment_drag_coefficient: float
    ankle_start_forward: float
    ankle_start_lateral: float


def ankle_path(t, duration, trans, lateral_ratio, start_forward, start_lateral):
    """Ankle position, velocity, acceleration relative to the hip (§5.1 decision).

    The ankle follows the foot's translation: aft by the foot's travel so far (§2.3),
    outward by lateral_ratio times it. Returns (px, py, vx, vy, ax, ay).
    """
    tanh_u = np.tanh(kinematics.stroke_clock(t, duration))
    return ankle_path_tanh(tanh_u, duration, trans, lateral_ratio, start_forward, start_lateral)


def ankle_path_tanh(tanh_u, duration, trans, lateral_ratio, start_forward, start_lateral):
    """`ankle_path` at the instant where tanh(u) = `tanh_u` (the compiled kernel's clock)."""
    travel = kinematics.foot_travel(tanh_u, duration, trans)
    v_t, dv_t = kinematics.foot_translation(tanh_u, duration, trans)
    return (
        start_forward - travel,
        start_lateral + kinematics.lateral_velocity(travel, lateral_ratio),
        -v_t,
        kinematics.lateral_velocity(v_t, lateral_ratio),
        -dv_t,
        kinematics.lateral_velocity(dv_t, lateral_ratio),
    )


def two_link_axes(px, py, thigh_length, shank_length):
    """The axes of thigh and shank, (cos phi1, sin phi1, cos phi2, sin phi2), and the knee
    angle's (cos, sin) that put the ankle at (px, py), the knee on the outer side (§5.1).

    By the triangle hip-knee-ankle alone, no trigonometric call (a compiled loop over
    strokes then vectorizes): the thigh is the hip-ankle direction turned back by the
    triangle's angle at the hip, of cosine (l1 + l2 cos knee) / d and sine l2 sin knee / d,
    d the hip-ankle distance; the shank turns on by the knee angle, in [0, pi].
    """
    l1, l2 = thigh_length, shank_length
    dist2 = px * px + py * py
    cos_knee = np.minimum(np.maximum((dist2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0), 1.0)
    sin_knee = np.sqrt(1.0 - cos_knee * cos_knee)
    inverse_d = 1.0 / np.sqrt(dist2)
    cos_hip, sin_hip = (l1 + l2 * cos_knee) * inverse_d, l2 * sin_knee * inverse_d
    ux, uy = px * inverse_d, py * inverse_d
    c1, s1 = ux * cos_hip + uy * sin_hip, uy * cos_hip - ux * sin_hip
    return c1, s1, c1 * cos_knee - s1 * sin_knee, s1 * cos_knee + c1 * sin_knee, cos_knee, sin_knee


def two_link_rates(c1, s1, c2, s2, sin_knee, vx, vy, ax, ay, thigh_length, shank_length):
    """Thigh and shank angular velocities and accelerations (w1, w2, alpha1, alpha2) that
    give the ankle velocity (vx, vy) and acceleration (ax, ay), from the exact Jacobian."""
    l1, l2 = thigh_length, shank_length
    # The inverse of the Jacobian d(px, py)/d(phi1, phi2) has 1 / det in every term: one
    # division, not four (each costs a compiled loop over strokes as much as a few products).
    inverse_det = 1.0 / (l1 * l2 * sin_knee)
    w1 = l2 * (c2 * vx + s2 * vy) * inverse_det
    w2 = -l1 * (c1 * vx + s1 * vy) * inverse_det
    # p'' = J alpha - (l1 w1^2 e1 + l2 w2^2 e2): solve for alpha with the same inverse.
    bx = ax + l1 * w1 * w1 * c1 + l2 * w2 * w2 * c2
    by = ay + l1 * w1 * w1 * s1 + l2 * w2 * w2 * s2
    return w1, w2, l2 * (c2 * bx + s2 * by) * inverse_det, -l1 * (c1 * bx + s1 * by) * inverse_det


def two_link_inverse_kinematics(px, py, vx, vy, ax, ay, thigh_length, shank_length):
    """Thigh and shank angles, angular velocities and accelerations that put the ankle at
    (px, py) with velocity (vx, vy) and acceleration (ax, ay) (§5.1 decision).

    Of the two solutions the knee is taken on the outer side (a frog's knee points out).
    Returns (phi1, phi2, w1, w2, alpha1, alpha2, extension); `extension` is the hip-ankle
    distance over the leg's reach, thigh + shank: the chain is singular at 1 and the
    solution is only valid below it.
    """
    l1, l2 = thigh_length, shank_length
    c1, s1, c2, s2, cos_knee, sin_knee = two_link_axes(px, py, l1, l2)
    phi1 = np.arctan2(s1, c1)
    phi2 = phi1 + np.arccos(cos_knee)
    w1, w2, alpha1, alpha2 = two_link_rates(c1, s1, c2, s2, sin_knee, vx, vy, ax, ay, l1, l2)
    return phi1, phi2, w1, w2, alpha1, alpha2, np.sqrt(px * px + py * py) / (l1 + l2)


def cylinder_inertia(mass, length, radius, paper_formula):
    """Moment of inertia of a solid cylinder about a transverse axis through its centre:
    m (l^2/12 + r^2/4) (§5.2 decision), or Richards (2008) Appendix B's
    m (l^2/16 + r^2/12) when `paper_formula` (its parallel-axis term is added by the chain)."""
    if paper_formula:
        return mass * (length * length / 16.0 + radius * radius / 12.0)
    return mass * (length * length / 12.0 + radius * radius / 4.0)


def segment_motion(r, cos_phi, sin_phi, w, alpha):
    """(x, y, vx, vy, ax, ay) of the point at distance r along a segment at angle phi, turning
    at rate w and acceleration alpha, relative to the segment's proximal end (§5.1)."""
    return (
        r * cos_phi,
        r * sin_phi,
        -r * w * sin_phi,
        r * w * cos_phi,
        r * (-alpha * sin_phi - w * w * cos_phi),
        r * (alpha * cos_phi - w * w * sin_phi),
    )


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def joint_moments(body_acceleration, kin, loads, leg):
    """Moments at hip, knee and ankle of one leg, split (internal, external, hydrodynamic).

    Planar Newton-Euler of the chain in closed form: the moment the proximal side applies at
    joint j balances, about j, the rate of change of angular momentum of every segment
    distal to j (I_i alpha_i + (G_i - p_j) x m_i a_i, absolute accelerations, the body's
    included) less the moments of the water's loads on them (Eq. 6, §5.2 decision):
    internal = segment inertia; external = the foot's blade-element load at the ankle;
    hydrodynamic = drag and added mass of thigh and shank.

    kin: (phi1, phi2, theta, w1, w2, omega, alpha1, alpha2, domega, px, py, ax, ay), the
    segment angles and rates (foot: theta_f, omega, domega) and the ankle's position and
    acceleration relative to the hip. loads: (N_foot, Q_foot, N_thigh, Q_thigh, N_shank,
    Q_shank) as returned by `foot_normal_load` and `cylinder_normal_load`. leg: (m1, m2, m3,
    I1, I2, I3, l1, l2, foot_com), masses and central inertias of thigh, shank and foot, and
    the foot's centre of mass along its axis.
    Returns ((hip, knee, ankle) internal, (...) external, (...) hydrodynamic).
    """
    phi1, phi2, theta, w1, w2, omega, alpha1, alpha2, domega, px, py, apx, apy = kin
    n_foot, q_foot, n_thigh, q_thigh, n_shank, q_shank = loads
    m1, m2, m3, inertia1, inertia2, inertia3, l1, l2, r3 = leg
    c1, s1, c2, s2, c3, s3 = (
        np.cos(phi1),
        np.sin(phi1),
        np.cos(phi2),
        np.sin(phi2),
        np.cos(theta),
        np.sin(theta),
    )
    # The knee and each centre of mass; accelerations absolute (the body's along x).
    kx, ky, _, _, akx, aky = segment_motion(l1, c1, s1, w1, alpha1)
    akx = body_acceleration + akx
    g1x, g1y, _, _, a1x, a1y = segment_motion(0.5 * l1, c1, s1, w1, alpha1)
    a1x = body_acceleration + a1x
    g2x, g2y, _, _, a2x, a2y = segment_motion(0.5 * l2, c2, s2, w2, alpha2)
    g2x, g2y, a2x, a2y = kx + g2x, ky + g2y, akx + a2x, aky + a2y
    g3x, g3y, _, _, a3x, a3y = segment_motion(r3, c3, s3, omega, domega)
    g3x, g3y, a3x, a3y = px + g3x, py + g3y, body_acceleration + apx + a3x, apy + a3y

    def inertial(i, ox, oy):  # rate of change of angular momentum of segment i about (ox, oy)
        if i == 1:
            return inertia1 * alpha1 + m1 * _cross(g1x - ox, g1y - oy, a1x, a1y)
        if i == 2:
            return inertia2 * alpha2 + m2 * _cross(g2x - ox, g2y - oy, a2x, a2y)
        return inertia3 * domega + m3 * _cross(g3x - ox, g3y - oy, a3x, a3y)

    # The water's force on a segment is -N along its normal (-sin phi, cos phi), applied at
    # its proximal joint together with the moment -Q; its moment about (ox, oy) is:
    def water(n, q, phi_cos, phi_sin, jx, jy, ox, oy):
        return -q + _cross(jx - ox, jy - oy, n * phi_sin, -n * phi_cos)

    internal_ankle = inertial(3, px, py)
    internal_knee = inertial(3, kx, ky) + inertial(2, kx, ky)
    internal_hip = inertial(3, 0.0, 0.0) + inertial(2, 0.0, 0.0) + inertial(1, 0.0, 0.0)
    # The moments balance the water's: M_joint + M_water = dL/dt.
    external_ankle = -water(n_foot, q_foot, c3, s3, px, py, px, py)
    external_knee = -water(n_foot, q_foot, c3, s3, px, py, kx, ky)
    external_hip = -water(n_foot, q_foot, c3, s3, px, py, 0.0, 0.0)
    hydro_knee = -water(n_shank, q_shank, c2, s2, kx, ky, kx, ky)
    hydro_hip = -water(n_shank, q_shank, c2, s2, kx, ky, 0.0, 0.0) - water(
        n_thigh, q_thigh, c1, s1, 0.0, 0.0, 0.0, 0.0
    )
    hydro_ankle = 0.0 * hydro_knee  # no segment distal to the ankle but the foot (same shape)
    return (
        (internal_hip, internal_knee, internal_ankle),
        (external_hip, external_knee, external_ankle),
        (hydro_hip, hydro_knee, hydro_ankle),
    )


def joint_rates(w1, w2, omega):
    """Angular rates of hip, knee and ankle of one leg: each joint's distal segment's rate
    less its proximal one's (the body does not turn) (§5.4)."""
    return w1, w2 - w1, omega - w2


def legs_forward_momentum(tanh_u, duration, trans, lateral_ratio, foot, lp):
    """Forward momentum of both legs relative to the body and its rate (kg m/s, N), from the
    segments' centres of mass, at the instant where tanh(u) = `tanh_u`, the foot at
    `foot` = (cos theta_f, sin theta_f, omega, domega) (§4.5: the legs swing aft as the body
    surges). Arithmetic and square roots only, for the compiled loop over strokes."""
    px, py, vx, vy, ax, ay = ankle_path_tanh(
        tanh_u, duration, trans, lateral_ratio, lp.ankle_start_forward, lp.ankle_start_lateral
    )
    l1, l2, r3 = lp.thigh_length, lp.shank_length, lp.foot_com
    c1, s1, c2, s2, _, sin_knee = two_link_axes(px, py, l1, l2)
    w1, w2, alpha1, alpha2 = two_link_rates(c1, s1, c2, s2, sin_knee, vx, vy, ax, ay, l1, l2)
    cos_theta, sin_theta, omega, domega = foot
    _, _, knee_v, _, knee_a, _ = segment_motion(l1, c1, s1, w1, alpha1)
    _, _, v_thigh, _, a_thigh, _ = segment_motion(0.5 * l1, c1, s1, w1, alpha1)
    _, _, v_shank, _, a_shank, _ = segment_motion(0.5 * l2, c2, s2, w2, alpha2)
    v_shank, a_shank = knee_v + v_shank, knee_a + a_shank
    _, _, v_foot, _, a_foot, _ = segment_motion(r3, cos_theta, sin_theta, omega, domega)
    v_foot, a_foot = vx + v_foot, ax + a_foot
    momentum = lp.thigh_mass * v_thigh + lp.shank_mass * v_shank + lp.foot_mass * v_foot
    rate = lp.thigh_mass * a_thigh + lp.shank_mass * a_shank + lp.foot_mass * a_foot
    return 2.0 * momentum, 2.0 * rate
