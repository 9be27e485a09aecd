"""Forward dynamics of the body: the equation of motion and the forces in it (docs/model.md §4).

Compiled (numba), scalar functions of one instant of one stroke, called by the integrator's
loop over strokes (`frog_env.kernel.integrator`) and by the reference solution
(`FrogModel.simulate_reference`). The force laws are those of `frog_env.physics.hydrodynamics` and
`frog_env.physics.kinematics`, called through their builds (`frog_env.kernel.builds`).
"""

from typing import NamedTuple

import numpy as np

from ..compile.jit import njit
from ..physics.leg import LegParameters
from .builds import hydrodynamics, kinematics
from .vecmath import cos


class Parameters(NamedTuple):
    """The model's physical constants, flat, as the compiled kernel takes them (SI units)."""

    density: float
    body_mass: float
    frontal_area: float
    body_drag_coefficient: float
    body_added_mass_coefficient: float
    base_half_width: float
    tip_half_width: float
    foot_length: float
    foot_drag_coefficient: float
    duration: float
    lateral_ratio: float
    drag_feet: float  # feet counted by Eq. 1's factor: 2 (per foot, docs/model.md §3.4) or 1
    rotational_added_mass: float  # Eq. 2's m61 over its printed value: 1, or 2 (strip, §3.2)
    body_reference: bool  # report the velocity of a point on the body, not of the COM (§4.5)
    absolute_work: bool  # readings.work: absolute (True) or net (§5.5)


# The fields of `Parameters` that each stroke of a batch may have of its own, in order: the
# rows of the kernel's per-stroke table. The rest are readings, one per model.
STROKE_FIELDS = Parameters._fields[:11]


# Not inlined by numba (LLVM inlines them): numba prunes the branch on `table is None` where
# it is an argument of the function compiled, which makes the shared case code of its own.
@njit
def stroke_parameters(p, table, j):
    """Stroke j's `Parameters`: `p` where the strokes share it (`table` is None), else
    column j of `table`, whose rows are `STROKE_FIELDS`, with `p`'s readings."""
    if table is None:
        return p
    return Parameters(
        table[0, j],
        table[1, j],
        table[2, j],
        table[3, j],
        table[4, j],
        table[5, j],
        table[6, j],
        table[7, j],
        table[8, j],
        table[9, j],
        table[10, j],
        p.drag_feet,
        p.rotational_added_mass,
        p.body_reference,
        p.absolute_work,
    )


@njit
def stroke_leg_parameters(lp, table, j):
    """Stroke j's `LegParameters`: `lp` where `table` is None, else column j of `table`
    (rows: the fields of `LegParameters`)."""
    if table is None:
        return lp
    return LegParameters(
        table[0, j],
        table[1, j],
        table[2, j],
        table[3, j],
        table[4, j],
        table[5, j],
        table[6, j],
        table[7, j],
        table[8, j],
        table[9, j],
        table[10, j],
        table[11, j],
        table[12, j],
        table[13, j],
    )


@njit(inline="always")
def step_length(p, steps):
    """The RK4 step h = t_ps / steps (docs/numerics.md §1)."""
    return p.duration / steps


class FootState(NamedTuple):
    """What the forces need of the foot at one instant: everything that depends on time
    only, not on the body's velocity (§2-3)."""

    aft_velocity: float  # v_t
    aft_acceleration: float  # dv_t/dt
    angle: float  # theta_f
    angular_velocity: float  # omega
    angular_acceleration: float  # domega/dt
    sin_angle: float  # sin(theta_f)
    m11: float  # Eq. 2's m11 of one foot
    added_mass_rotational: float  # Eq. 2's omega terms, both feet


class Forces(NamedTuple):
    """Every force on the frog at one instant (N; thrusts of both feet) and dv/dt."""

    acceleration: float  # dv/dt
    drag_translational: float
    drag_rotational: float
    added_mass_translational: float
    added_mass_rotational: float
    body_drag: float


@njit(inline="always")  # inlined into the integrator's loop over strokes, so that it vectorizes
def foot_state(tanh_u, tanh_phi, trans, rot, p):
    """The foot's `FootState` at the instant where tanh(u) = `tanh_u` (§2.1)."""
    v_t, dv_t, theta, omega, domega = kinematics.foot_kinematics_tanh(
        tanh_u, tanh_phi, p.duration, trans, rot
    )
    sin_theta = cos(0.5 * np.pi - theta)
    i0, i1, _ = hydrodynamics.foot_width_moments(p.base_half_width, p.tip_half_width, p.foot_length)
    m11, m22, m61 = hydrodynamics.added_mass_coefficients(
        sin_theta, i0, i1, p.density, p.rotational_added_mass
    )
    v_l = kinematics.lateral_velocity(v_t, p.lateral_ratio)
    rotational = hydrodynamics.added_mass_thrust_rotational(v_l, omega, domega, m22, m61)
    return FootState(v_t, dv_t, theta, omega, domega, sin_theta, m11, rotational)


@njit(inline="always")
def one_foot_drag_coefficient(p):
    """Eq. 1's drag coefficient for one foot: C_D when Eq. 1 is per foot, C_D / 2 when it
    counts both feet already (§3.4)."""
    return p.foot_drag_coefficient * p.drag_feet / 2.0


@njit(inline="always")
def body_inertia(p):
    """The body's mass with its own added mass, m (1 + C_amass) (§4.2)."""
    return p.body_mass * (1.0 + p.body_added_mass_coefficient)


@njit(inline="always")
def body_acceleration(thrust_at_rest, feet_added_mass, drag, p):
    """dv/dt from the equation of motion m (1 + C_amass) dv/dt = T + D (§4.2), where the
    thrust T = thrust_at_rest - feet_added_mass dv/dt holds the body's acceleration through
    Eq. 2's dv_n/dt = dv_t/dt - dv/dt: linear in dv/dt, solved exactly, not lagged."""
    # A reciprocal of the foot's state alone: RK4's two mid-step stages share it.
    return (thrust_at_rest + drag) * (1.0 / (body_inertia(p) + feet_added_mass))


@njit(inline="always")
def forces(v, s, p):
    """The `Forces` at body velocity v with the foot in state `s` (a `FootState`), §3-4."""
    drag_t, drag_r = hydrodynamics.blade_element_drag(
        s.aft_velocity - v,
        s.angular_velocity,
        s.sin_angle,
        p.base_half_width,
        p.tip_half_width,
        p.foot_length,
        p.density,
        one_foot_drag_coefficient(p),
    )
    drag_t, drag_r = 2.0 * drag_t, 2.0 * drag_r  # two feet
    drag_body = hydrodynamics.body_drag(v, p.density, p.frontal_area, p.body_drag_coefficient)
    # Eq. 2's first term at dv/dt = 0, and its rate of change with -dv/dt.
    amass_at_rest = hydrodynamics.added_mass_thrust_translational(s.aft_acceleration, s.m11)
    feet_added_mass = hydrodynamics.added_mass_thrust_translational(1.0, s.m11)
    dv = body_acceleration(
        drag_t + drag_r + amass_at_rest + s.added_mass_rotational, feet_added_mass, drag_body, p
    )
    amass_t = hydrodynamics.added_mass_thrust_translational(s.aft_acceleration - dv, s.m11)
    return Forces(dv, drag_t, drag_r, amass_t, s.added_mass_rotational, drag_body)


def glide(v, duration, p):
    """Passive glide under body drag alone, feet tucked (§4.4: the equation of motion with
    T = 0), in closed form: with D = -k v|v|, v(t) = v / (1 + k |v| t / m_eff) and the
    distance m_eff / k sign(v) ln(1 + k |v| t / m_eff). Elementwise; `p` a `Parameters`.
    Returns (velocity at the end, distance). Plain Python over compiled parts, so that
    compiled callers build it (`frog_env.model.glide` is its build)."""
    m_eff = body_inertia(p)
    k = -hydrodynamics.body_drag(1.0, p.density, p.frontal_area, p.body_drag_coefficient)
    growth = k * np.abs(v) * duration / m_eff
    if k == 0.0:
        return v + 0.0 * growth, v * duration
    return v / (1.0 + growth), m_eff / k * np.sign(v) * np.log1p(growth)
