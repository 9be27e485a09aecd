"""Joint power and work of both legs over one stroke, and the COM work (docs/model.md §5).

Compiled (numba). At every sample of a stroke, the leg's inverse dynamics (`frog_env.physics.leg`,
with the water's loads of `frog_env.physics.hydrodynamics`) gives the moment at each joint, split
internal / external / hydrodynamic; times the joint's rate it is the joint's power, whose
integral over the stroke (Simpson's rule over the samples) is its work.
"""

import numpy as np

from ..compile.jit import njit
from .builds import hydrodynamics, leg
from .dynamics import body_inertia, foot_state, one_foot_drag_coefficient
from .fields import CHANNEL, SUMMARY


@njit(inline="always")
def joint_moments_at(k, h, v, a, trans, rot, tanh_phi, tanh_u, p, lp):
    """Moments of one leg at sample k, body velocity v and acceleration a: ((hip, knee,
    ankle) internal, (...) external, (...) hydrodynamic), the joints' rates (hip, knee,
    ankle), and the leg's extension (§5.1-5.3)."""
    s = foot_state(tanh_u[2 * k], tanh_phi, trans, rot, p)
    px, py, vx, vy, ax, ay = leg.ankle_path(
        k * h, p.duration, trans, p.lateral_ratio, lp.ankle_start_forward, lp.ankle_start_lateral
    )
    phi1, phi2, w1, w2, alpha1, alpha2, extension = leg.two_link_inverse_kinematics(
        px, py, vx, vy, ax, ay, lp.thigh_length, lp.shank_length
    )
    n_foot, q_foot = hydrodynamics.foot_normal_load(
        s.aft_velocity - v,
        s.angular_velocity,
        s.aft_acceleration - a,
        s.angular_acceleration,
        s.sin_angle,
        p.base_half_width,
        p.tip_half_width,
        p.foot_length,
        p.density,
        one_foot_drag_coefficient(p),
        p.rotational_added_mass,
    )
    # Normal velocity and acceleration of each segment's proximal end (hip, knee),
    # absolute: the body's motion along x plus the leg's own.
    s1, c1, s2, c2 = np.sin(phi1), np.cos(phi1), np.sin(phi2), np.cos(phi2)
    l1 = lp.thigh_length
    _, _, knee_vx, knee_vy, knee_ax, knee_ay = leg.segment_motion(l1, c1, s1, w1, alpha1)
    knee_vx, knee_ax = v + knee_vx, a + knee_ax
    n_thigh, q_thigh = hydrodynamics.cylinder_normal_load(
        -v * s1, w1, -a * s1, alpha1, lp.thigh_radius, l1, p.density, lp.segment_drag_coefficient
    )
    n_shank, q_shank = hydrodynamics.cylinder_normal_load(
        -knee_vx * s2 + knee_vy * c2,
        w2,
        -knee_ax * s2 + knee_ay * c2,
        alpha2,
        lp.shank_radius,
        lp.shank_length,
        p.density,
        lp.segment_drag_coefficient,
    )
    segments = (
        lp.thigh_mass,
        lp.shank_mass,
        lp.foot_mass,
        lp.thigh_inertia,
        lp.shank_inertia,
        lp.foot_inertia,
        lp.thigh_length,
        lp.shank_length,
        lp.foot_com,
    )
    parts = leg.joint_moments(
        a,
        (
            phi1,
            phi2,
            s.angle,
            w1,
            w2,
            s.angular_velocity,
            alpha1,
            alpha2,
            s.angular_acceleration,
            px,
            py,
            ax,
            ay,
        ),
        (n_foot, q_foot, n_thigh, q_thigh, n_shank, q_shank),
        segments,
    )
    return parts, leg.joint_rates(w1, w2, s.angular_velocity), extension


@njit(inline="always")
def com_work(net_force_impulse, duration, distance):
    """COM work: the net force's mean over the stroke times the distance travelled (§5.5)."""
    return net_force_impulse / duration * distance


@njit(inline="always")
def efficiency(com_work, joint_work):
    """Efficiency: COM work over joint work, 0 without joint work (§5.5)."""
    return com_work / joint_work if joint_work > 0.0 else 0.0


@njit
def write_stroke_work(
    out, series, i, keep_series, h, trans, rot, tanh_phi, tanh_u, velocity, acceleration, p, lp
):
    """Joint work of both legs by Simpson's rule over the samples, and the COM work, into
    the summary row `out` (whose other summaries are written; §5.4-5.5): `com_work`,
    `joint_work` and `efficiency` of the reading `p.absolute_work`, and every component. The
    joint powers go into stroke i of `series` when kept."""
    steps = velocity.shape[0] - 1
    net_hip = net_knee = net_ankle = work_int = work_ext = work_hyd = 0.0
    abs_hip = abs_knee = abs_ankle = positive = net_force_abs = 0.0
    extension_max = peak_power = 0.0
    inertia = body_inertia(p)
    for k in range(steps + 1):
        weight = h / 3.0 * (1.0 if k == 0 or k == steps else (4.0 if k % 2 == 1 else 2.0))
        parts, rates, extension = joint_moments_at(
            k, h, velocity[k], acceleration[k], trans, rot, tanh_phi, tanh_u, p, lp
        )
        extension_max = max(extension_max, extension)
        (
            (int_hip, int_knee, int_ankle),
            (ext_hip, ext_knee, ext_ankle),
            (hyd_hip, hyd_knee, hyd_ankle),
        ) = parts
        # Both legs: twice one leg's power.
        r_hip, r_knee, r_ankle = 2.0 * rates[0], 2.0 * rates[1], 2.0 * rates[2]
        p_hip = r_hip * (int_hip + ext_hip + hyd_hip)
        p_knee = r_knee * (int_knee + ext_knee + hyd_knee)
        p_ankle = r_ankle * (int_ankle + ext_ankle + hyd_ankle)
        work_int += weight * (r_hip * int_hip + r_knee * int_knee + r_ankle * int_ankle)
        work_ext += weight * (r_hip * ext_hip + r_knee * ext_knee + r_ankle * ext_ankle)
        work_hyd += weight * (r_hip * hyd_hip + r_knee * hyd_knee + r_ankle * hyd_ankle)
        net_hip, net_knee = net_hip + weight * p_hip, net_knee + weight * p_knee
        net_ankle = net_ankle + weight * p_ankle
        abs_hip, abs_knee = abs_hip + weight * abs(p_hip), abs_knee + weight * abs(p_knee)
        abs_ankle = abs_ankle + weight * abs(p_ankle)
        positive += weight * (max(p_hip, 0.0) + max(p_knee, 0.0) + max(p_ankle, 0.0))
        peak_power = max(peak_power, abs(p_hip) + abs(p_knee) + abs(p_ankle))
        # F_net = T + D = m (1 + C_amass) dv/dt, the equation of motion (§4.2).
        net_force_abs += weight * abs(inertia * acceleration[k])
        if keep_series:
            series[CHANNEL.joint_power_hip, k, i] = p_hip
            series[CHANNEL.joint_power_knee, k, i] = p_knee
            series[CHANNEL.joint_power_ankle, k, i] = p_ankle
    joint_work_net = net_hip + net_knee + net_ankle
    joint_work_abs = abs_hip + abs_knee + abs_ankle
    distance = out[SUMMARY.distance]
    if p.absolute_work:  # §5.5 absolute: mean |F_net| x distance over the work of every joint
        com = com_work(net_force_abs, p.duration, distance)
        joint = joint_work_abs
    else:  # §5.5 net: mean net force x distance over the signed Eq. 10 work
        net_impulse = out[SUMMARY.impulse_total] + out[SUMMARY.impulse_body_drag]
        com = com_work(net_impulse, p.duration, distance)
        joint = joint_work_net
    out[SUMMARY.com_work], out[SUMMARY.joint_work] = com, joint
    out[SUMMARY.efficiency] = efficiency(com, joint)
    out[SUMMARY.joint_work_hip], out[SUMMARY.joint_work_knee] = abs_hip, abs_knee
    out[SUMMARY.joint_work_ankle] = abs_ankle
    out[SUMMARY.joint_work_net_hip], out[SUMMARY.joint_work_net_knee] = net_hip, net_knee
    out[SUMMARY.joint_work_net_ankle], out[SUMMARY.joint_work_net] = net_ankle, joint_work_net
    out[SUMMARY.joint_work_positive] = positive
    out[SUMMARY.joint_work_internal], out[SUMMARY.joint_work_external] = work_int, work_ext
    out[SUMMARY.joint_work_hydrodynamic] = work_hyd
    out[SUMMARY.peak_joint_power] = peak_power
    out[SUMMARY.leg_extension_max] = extension_max
