"""Joint work, COM work and efficiency (docs/model.md §5) against conservation laws."""

import numpy as np
import pytest
from scipy.integrate import quad, simpson

from frog_env.physics import hydrodynamics, kinematics, leg


def _leg_kinematics(model, t, trans):
    """Segment angles and rates from the prescribed ankle path (numpy build of the IK)."""
    cfg = model.config
    path = leg.ankle_path(
        t,
        cfg.stroke.duration,
        trans,
        cfg.stroke.lateral_ratio,
        cfg.leg.ankle_start_forward,
        cfg.leg.ankle_start_lateral,
    )
    return path, leg.two_link_inverse_kinematics(*path, cfg.leg.thigh_length, cfg.leg.shank_length)


def _leg_kinetic_energy(model, res, trans, rot):
    """KE of both legs' segments in the body frame, from positions and rates alone."""
    cfg, lp = model.config, model.leg_params
    (px, py, vx, vy, _, _), (phi1, phi2, w1, w2, *_rest) = _leg_kinematics(model, res.t, trans)
    l1, l2 = cfg.leg.thigh_length, cfg.leg.shank_length
    theta, omega = res.foot_angle, res.foot_rotational_velocity

    def n(phi):
        return np.array([-np.sin(phi), np.cos(phi)])

    v1 = 0.5 * l1 * w1 * n(phi1)
    v_knee = l1 * w1 * n(phi1)
    v2 = v_knee + 0.5 * l2 * w2 * n(phi2)
    v3 = np.array([vx, vy]) + lp.foot_com * omega * n(theta)
    ke = (
        0.5 * lp.thigh_mass * (v1**2).sum(0)
        + 0.5 * lp.thigh_inertia * w1**2
        + 0.5 * lp.shank_mass * (v2**2).sum(0)
        + 0.5 * lp.shank_inertia * w2**2
        + 0.5 * lp.foot_mass * (v3**2).sum(0)
        + 0.5 * lp.foot_inertia * omega**2
    )
    return 2.0 * ke


@pytest.mark.parametrize(
    "trans, rot, phase", [(0.8, 60.0, 0.0), (0.5, 20.0, 0.3), (0.2, 50.0, -0.2)]
)
def test_without_water_joint_work_is_the_change_in_kinetic_energy(model, trans, rot, phase):
    """Work-energy theorem: no fluid (the body stays at rest), so the joints' net (Eq. 10)
    work is the change in the legs' kinetic energy, and their summed power its time
    derivative. The absolute work, sum_j int |P_j| dt, is then at least int |dKE/dt| dt (the
    triangle inequality at each instant), which bounds it from below independently."""
    dry = model.with_overrides({"fluid": {"density": 1e-12}, "numerics": {"steps": 400}})
    res = dry.simulate(trans, rot, phase)
    assert np.abs(res.velocity).max() < 1e-9
    ke = _leg_kinetic_energy(dry, res, trans, rot)
    assert res.joint_work_net == pytest.approx(ke[-1] - ke[0], rel=1e-6, abs=1e-12)
    ke_rate = np.abs(np.gradient(ke, res.t, edge_order=2))
    assert res.joint_work >= simpson(ke_rate, x=res.t) * (1 - 1e-3) > 0
    assert res.joint_work_external == pytest.approx(0, abs=1e-12)
    power = res.joint_power_hip + res.joint_power_knee + res.joint_power_ankle
    np.testing.assert_allclose(
        power[2:-2], np.gradient(ke, res.t)[2:-2], rtol=1e-3, atol=1e-3 * np.abs(power).max()
    )


def test_massless_legs_pass_on_the_power_of_the_feet(model):
    """Massless, frictionless segments: the joints' summed power is the power the foot's
    water load absorbs, at the ankle (N along the foot normal) and about it (Q omega)."""
    light = model.with_overrides(
        {
            "leg": {
                "thigh_mass": 0.0,
                "shank_mass": 0.0,
                "foot_mass": 0.0,
                "segment_drag_coefficient": 0.0,
                "thigh_radius": 1e-9,
                "shank_radius": 1e-9,
            }
        }
    )
    trans, rot, phase = 0.6, 45.0, 0.15
    res = light.simulate(trans, rot, phase)
    cfg = light.config
    (_, _, vx, vy, _, _), _ = _leg_kinematics(light, res.t, trans)
    theta, omega = res.foot_angle, res.foot_rotational_velocity
    v_t, dv_t, _, _, domega = kinematics.foot_kinematics(
        res.t, cfg.stroke.duration, trans, rot, np.pi * phase
    )
    n_foot, q_foot = hydrodynamics.foot_normal_load(
        v_t - res.velocity,
        omega,
        dv_t - res.acceleration,
        domega,
        np.sin(theta),
        cfg.foot.base_half_width,
        cfg.foot.tip_half_width,
        cfg.foot.length,
        cfg.fluid.density,
        cfg.foot.drag_coefficient,
        1.0,
    )
    ankle_normal_velocity = -vx * np.sin(theta) + vy * np.cos(theta)
    water_power = 2.0 * (n_foot * ankle_normal_velocity + q_foot * omega)
    power = res.joint_power_hip + res.joint_power_knee + res.joint_power_ankle
    np.testing.assert_allclose(power, water_power, rtol=1e-9, atol=1e-12)
    assert res.joint_work_internal == 0.0 and res.joint_work_hydrodynamic == pytest.approx(
        0, abs=1e-15
    )
    assert res.joint_work_net == pytest.approx(res.joint_work_external, rel=1e-12)


def test_parts_and_joints_sum_to_the_total(model):
    res = model.simulate(np.array([0.8, 0.3]), np.array([60.0, 10.0]), 0.2)
    by_joint = res.joint_work_net_hip + res.joint_work_net_knee + res.joint_work_net_ankle
    by_part = res.joint_work_internal + res.joint_work_external + res.joint_work_hydrodynamic
    np.testing.assert_allclose(by_joint, res.joint_work_net, rtol=1e-12)
    np.testing.assert_allclose(by_part, res.joint_work_net, rtol=1e-12)
    absolute = res.joint_work_hip + res.joint_work_knee + res.joint_work_ankle
    np.testing.assert_allclose(absolute, res.joint_work, rtol=1e-12)  # readings.work: absolute
    np.testing.assert_allclose(res.efficiency, res.com_work / res.joint_work)


def _simpson(power, t):
    return simpson(power, x=t, axis=-1)


@pytest.mark.parametrize("reading", ["absolute", "net"])
def test_work_is_its_definition_recomputed_from_the_series(model, reading):
    """Every work summary, recomputed in numpy from the time series by its definition
    (docs/model.md §5.4-5.5; scipy's Simpson rule): COM work from thrust + body drag, joint
    work from the joint powers. Under `net`, com_work, joint_work and efficiency are the
    literal definitions (mean net force x distance, signed sum of the joint works)."""
    rng = np.random.default_rng(5)
    m = model.with_overrides({"readings": {"work": reading}})
    res = m.simulate(
        rng.uniform(0, 0.8, 30),
        rng.uniform(0, 60, 30),
        rng.uniform(-1, 1, 30),
        rng.uniform(0, 0.5, 30),
    )
    t, duration = res.t, m.config.stroke.duration
    powers = {j: res[f"joint_power_{j}"] for j in ("hip", "knee", "ankle")}
    for j, power in powers.items():
        np.testing.assert_allclose(res[f"joint_work_{j}"], _simpson(np.abs(power), t), rtol=1e-9)
        np.testing.assert_allclose(
            res[f"joint_work_net_{j}"], _simpson(power, t), rtol=1e-9, atol=1e-15
        )
    positive = sum(_simpson(np.maximum(power, 0.0), t) for power in powers.values())
    np.testing.assert_allclose(res.joint_work_positive, positive, rtol=1e-9)
    total_abs = sum(np.abs(power) for power in powers.values())
    np.testing.assert_allclose(res.peak_joint_power, total_abs.max(axis=-1), rtol=1e-12)
    if reading == "absolute":
        net_force = np.abs(res.thrust + res.body_drag)
        com = _simpson(net_force, t) / duration * res.distance
        joint = sum(_simpson(np.abs(power), t) for power in powers.values())
    else:
        com = (res.impulse_total + res.impulse_body_drag) / duration * res.distance
        joint = sum(_simpson(power, t) for power in powers.values())
    np.testing.assert_allclose(res.com_work, com, rtol=1e-9)
    np.testing.assert_allclose(res.joint_work, joint, rtol=1e-9)
    np.testing.assert_allclose(res.efficiency, np.where(joint > 0, com / joint, 0.0), rtol=1e-9)


def test_absolute_work_bounds_the_net_work(model):
    """int |P| dt >= |int P dt| for every joint, with equality where a joint's power keeps
    its sign over the stroke (such strokes occur in the sample: the hip often does)."""
    rng = np.random.default_rng(6)
    res = model.simulate(rng.uniform(0, 0.8, 200), rng.uniform(0, 60, 200), rng.uniform(-1, 1, 200))
    kept_sign = 0
    for j in ("hip", "knee", "ankle"):
        absolute, net = res[f"joint_work_{j}"], res[f"joint_work_net_{j}"]
        assert np.all(absolute >= np.abs(net) * (1 - 1e-12))
        power = res[f"joint_power_{j}"]
        # A sample's power within round-off of zero (the knee at rest at t = 0) has no sign.
        noise = 1e-12 * np.abs(power).max(axis=-1, keepdims=True)
        keeps = (power >= -noise).all(axis=-1) | (power <= noise).all(axis=-1)
        np.testing.assert_allclose(absolute[keeps], np.abs(net[keeps]), rtol=1e-12)
        assert np.all(absolute[~keeps] > np.abs(net[~keeps]))
        kept_sign += keeps.sum()
    assert kept_sign > 0
    assert np.all(res.joint_work_positive >= np.maximum(res.joint_work_net, 0) * (1 - 1e-12))


def test_efficiency_is_finite_and_below_one_over_the_whole_box(model):
    """Absolute reading: a dense random sample of trans x rot x phase (phase over its whole
    range; from rest, as the paper's sweeps: a stroke started at speed is credited the
    distance its start speed carries it), and strokes within 1e-6 of zero amplitude, where
    the efficiency tends to its limit; 0 for the stroke without foot motion."""
    rng = np.random.default_rng(8)
    n = 20_000
    s = model.config.stroke
    res = model.simulate(
        rng.uniform(0, s.max_translational_velocity, n),
        rng.uniform(0, s.max_rotational_velocity, n),
        rng.uniform(-1, 1, n),
        series=False,
    )
    assert np.all(np.isfinite(res.efficiency)) and np.all(np.abs(res.efficiency) < 1.0)
    direction = (np.array([0.5, 0.0, 1.0, 0.2]), np.array([1.0, 0.5, 0.0, 1.0]))
    phase = np.array([0.0, 0.3, 0.0, -0.9])
    limits = []
    for scale in (1e-6, 1e-7, 1e-9):
        tiny = model.simulate(
            direction[0] * scale * s.max_translational_velocity,
            direction[1] * scale * s.max_rotational_velocity,
            phase,
            series=False,
        )
        assert np.all(np.isfinite(tiny.efficiency)) and np.all(np.abs(tiny.efficiency) < 1.0)
        assert np.all(tiny.joint_work > 0)
        limits.append(tiny.efficiency)
    np.testing.assert_allclose(limits[0], limits[2], rtol=1e-4)  # converged to the limit
    assert model.simulate(0.0, 0.0).efficiency == 0.0


@pytest.mark.parametrize("m61_scale", [1.0, 2.0])
def test_foot_load_is_the_thrust_seen_along_the_foot(model, m61_scale):
    """The aft component N sin(theta) of the foot's normal load is its Eq. 1 + Eq. 2 thrust,
    with m61 as printed (1) or by strip theory (2: each strip's 2-D added mass rho pi w^2
    times its normal acceleration sin(theta) dv_n/dt + r domega/dt, integrated by quad)."""
    cfg = model.config
    a, b, c, rho, cd = (
        cfg.foot.base_half_width,
        cfg.foot.tip_half_width,
        cfg.foot.length,
        cfg.fluid.density,
        cfg.foot.drag_coefficient,
    )
    rng = np.random.default_rng(3)
    v_n, omega, dv_n, domega, theta = (
        rng.uniform(-1, 1, 50),
        rng.uniform(-60, 60, 50),
        rng.uniform(-50, 50, 50),
        rng.uniform(-5e3, 5e3, 50),
        rng.uniform(0.2, 3.0, 50),
    )
    n_foot, _ = hydrodynamics.foot_normal_load(
        v_n, omega, dv_n, domega, np.sin(theta), a, b, c, rho, cd, m61_scale
    )
    drag = sum(hydrodynamics.blade_element_drag(v_n, omega, np.sin(theta), a, b, c, rho, cd))
    # Eq. 2 of one foot: dv_n/dt m11 + domega/dt m61, I0 and I1 of the trapezoid by quadrature.
    i0 = quad(lambda r: (a + (b - a) * r / c) ** 2, 0, c)[0]
    i1 = quad(lambda r: r * (a + (b - a) * r / c) ** 2, 0, c)[0]
    m61 = (
        rho * np.pi / 2 * np.sin(theta) * i1
        if m61_scale == 1.0
        else rho * np.pi * np.sin(theta) * i1
    )
    amass = rho * np.pi * np.sin(theta) ** 2 * i0 * dv_n + m61 * domega
    np.testing.assert_allclose(n_foot * np.sin(theta), drag + amass, rtol=1e-10)


@pytest.mark.parametrize("reading", ["absolute", "net"])
def test_still_leg_does_no_work_and_efficiency_is_zero(model, reading):
    res = model.with_overrides({"readings": {"work": reading}}).simulate(0.0, 0.0, v0=0.5)
    assert res.joint_work == 0.0 and res.joint_work_net == 0.0 and res.efficiency == 0.0
    assert res.peak_joint_power == 0.0
    # The body only decelerates while gliding forward: the net force is backward throughout.
    assert (res.com_work > 0) if reading == "absolute" else (res.com_work < 0)


def test_stroke_beyond_reach_is_an_error_naming_it(com_model):
    far = com_model.with_overrides({"leg": {"ankle_start_forward": -0.04}})
    with pytest.raises(
        ValueError,
        match=r"stroke trans=0.8 m/s, rot=30 rad/s, phase=0: the ankle "
        r"path leaves the leg's reach \(thigh \+ shank = 0.052 m",
    ):
        far.simulate(np.array([0.1, 0.8]), 30.0)
    assert far.simulate(0.8, 30.0, work=False).peak_velocity > 0
    with pytest.raises(AttributeError, match="work=True"):
        _ = far.simulate(0.8, 30.0, work=False).efficiency
    # A body point's velocity needs the leg even without the work: refused, with the way out.
    body = far.with_overrides({"readings": {"velocity_reference": "body"}})
    with pytest.raises(ValueError, match=r"leg's reach .*readings.velocity_reference: com"):
        body.simulate(0.8, 30.0, work=False)


def test_paper_inertia_switch(model):
    paper = model.with_overrides({"leg": {"segment_inertia": "paper"}})
    leg_cfg = model.config.leg
    m, length, r = leg_cfg.thigh_mass, leg_cfg.thigh_length, leg_cfg.thigh_radius
    assert paper.leg_params.thigh_inertia == pytest.approx(m * (length**2 / 16 + r**2 / 12))
    assert model.leg_params.thigh_inertia == pytest.approx(m * (length**2 / 12 + r**2 / 4))
    assert (
        paper.simulate(0.8, 60).joint_work_internal != model.simulate(0.8, 60).joint_work_internal
    )


def test_reach_check_uses_the_path_ends(model):
    """The ankle moves on a line, so its farthest point from the hip is an end: the check's
    closed form equals the largest extension sampled by the kernel's inverse kinematics."""
    trans = np.linspace(0, 0.8, 9)
    res = model.simulate(trans, 30.0, series=False)
    np.testing.assert_allclose(model.leg_extension(trans), res.leg_extension_max, rtol=1e-12)


def test_body_point_reading_moves_faster_than_the_com(model, com_model):
    """While the legs swing aft the body runs ahead of the COM (docs/model.md §4.5 reading)."""
    body = model.with_overrides({"readings": {"velocity_reference": "body"}})
    com, point = com_model.simulate(0.8, 60.0, work=False), body.simulate(0.8, 60.0, work=False)
    assert point.peak_velocity > com.peak_velocity
    # The reading changes what is reported, not the motion: the COM's end velocity is one.
    assert point.end_velocity == pytest.approx(com.glide_velocity, rel=1e-12)
    assert point.distance == pytest.approx(com.distance, rel=1e-12)
    leg = model.config.leg
    legs_fraction = 2 * (leg.thigh_mass + leg.shank_mass + leg.foot_mass) / model.config.body.mass
    # "roughly the legs' mass fraction times their aft velocity" (feet at most 0.8 m/s).
    assert point.peak_velocity - com.peak_velocity < legs_fraction * 0.8


def test_efficiency_map_follows_the_papers_fig_8c(model):
    """The paper on Fig. 8C: efficiency is "almost entirely a function of rotational
    velocity, with maximal efficiency predicted for strokes with maximum rotational velocity
    and ~50% maximum translational velocity" (33 x 33 map at phase 0, from rest)."""
    from frog_env.research import sweeps

    table = sweeps.sweep(model, 33)
    assert sweeps.pls_shares(table, "efficiency")["rotational"] >= 0.9
    at_half_translation = model.simulate(0.4, 60.0, series=False).efficiency
    assert at_half_translation >= 0.95 * table["efficiency"].max()


def test_the_reach_speed_is_where_the_ankle_leaves_the_leg(model):
    """`strokes.reach_speed` (the positive root of a quadratic in the ankle's travel) puts
    the model's own `leg_extension` (the farthest of the path's two ends) at 1, and
    simulate refuses a stroke just above it under the body reading, which needs the leg."""
    from frog_env.config import physical_values
    from frog_env.strokes import reach_speed

    speed = reach_speed(physical_values(model.config))
    below, above = model.leg_extension(np.array([speed * (1 - 1e-9), speed * (1 + 1e-9)]))
    assert below < 1.0 <= above
    assert model.leg_extension(speed) == pytest.approx(1.0, rel=1e-12)
    if model.params.body_reference:
        with pytest.raises(ValueError, match="leaves the leg's reach"):
            model.simulate(speed * (1 + 1e-6), 30.0, series=False, work=False)
