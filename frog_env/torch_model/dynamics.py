"""§4 of docs/model.md, the forward model, in torch: the foot's prescribed state, the forces
on the body, the equation of motion solved for dv/dt, and RK4 over the stroke.

Shapes: strokes flattened to (n,); time samples add a leading axis, (samples, n).
"""

from __future__ import annotations

from typing import NamedTuple

import torch

from .hydrodynamics import added_mass_tensor, body_drag, drag_thrust_one_foot
from .kinematics import foot_motion


class FootThrust(NamedTuple):
    drag_translational: torch.Tensor  # both feet, N
    drag_rotational: torch.Tensor
    added_mass_translational: torch.Tensor
    added_mass_rotational: torch.Tensor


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
    inertia: torch.Tensor  # m (1 + C_amass) + 2 m11: the body's and the feet's (§4.2)
    thrust_at_rest: torch.Tensor  # 2 m11 dv_t/dt + T_amass,rot: Eq. 2 at dv/dt = 0, N

    def at(self, index) -> FootState:
        return FootState(*(x[index] for x in self))


def prescribed_foot(t, stroke, p) -> FootState:
    """The foot's motion (§2.3-2.5) and the added-mass terms that follow from it alone (Eq. 2)."""
    motion = foot_motion(t, p["stroke.duration"], *stroke)
    m11, m22, m61 = added_mass_tensor(
        motion.theta, p["eq.a"], p["eq.b"], p["foot.length"], p["fluid.density"], p["eq.m61"]
    )
    v_l = p["stroke.lateral_ratio"] * motion.v_t  # §2.5 decision: v_l = lambda v_t
    amass_rot = 2.0 * (v_l * motion.omega * m22 + motion.domega * m61)  # Eq. 2, omega terms
    inertia = p["body.mass"] * (1.0 + p["body.added_mass_coefficient"]) + 2.0 * m11
    at_rest = 2.0 * m11 * motion.dv_t + amass_rot
    return FootState(*motion, torch.sin(motion.theta), m11, amass_rot, inertia, at_rest)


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
    dv = (drag_t + drag_r + foot.thrust_at_rest + drag) / foot.inertia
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


def integrate(v0, h, foot: FootState, p, steps: int):
    """RK4 over `steps` steps of h from v(0) = v0 (n,), the foot given on the half-step grid
    (2 steps + 1, n): the states (v, x, the five impulses), (steps + 1, 7, n)."""
    y = torch.cat((v0.reshape(1, -1), torch.zeros(6, v0.numel(), dtype=v0.dtype, device=v0.device)))
    instants = [FootState(*fields) for fields in zip(*(x.unbind(0) for x in foot), strict=True)]
    states = [y]
    for k in range(steps):
        y = rk4_step(y, h, *instants[2 * k : 2 * k + 3], p)
        states.append(y)
    return torch.stack(states)
