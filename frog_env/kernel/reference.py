"""One stroke by `scipy.integrate.solve_ivp` (DOP853): the accuracy reference of the
integrator (docs/numerics.md §4).

The right-hand side calls the same compiled equations as the kernel (`dynamics.foot_state`,
`dynamics.forces`), so this checks the fixed-step integrator, the quadratures and the peak
finder, not the physics. scipy is imported when a reference is asked for, not with frog_env.
"""

from dataclasses import asdict, dataclass

import numpy as np

from ..physics.hydrodynamics import thrust_parts
from .builds import kinematics, leg
from .dynamics import foot_state, forces
from .outputs import deceleration_pct


@dataclass(frozen=True)
class ReferenceResult:
    """A stroke's summaries by solve_ivp, with the meaning of `SUMMARY_FIELDS`; read as
    attributes or items (`ref.distance`, `ref["distance"]`)."""

    peak_velocity: float
    peak_velocity_time: float
    glide_velocity: float
    end_velocity: float
    deceleration_pct: float
    distance: float
    impulse_total: float
    impulse_drag_translational: float
    impulse_drag_rotational: float
    impulse_added_mass_translational: float
    impulse_added_mass_rotational: float
    impulse_body_drag: float

    def __getitem__(self, name):
        return getattr(self, name)

    def keys(self):
        return asdict(self).keys()


def reference_stroke(p, lp, trans, rot, phi, v0, rtol=1e-10, atol=1e-13) -> ReferenceResult:
    """One stroke, `p` a `dynamics.Parameters`, `lp` a `leg.LegParameters`, phi = pi * phase.
    States: v, the distance and the impulses of the five force components. Interior maxima
    of the reported velocity (the COM's, or under `p.body_reference` the body point's,
    v - P_legs / m) are located by an event on its rate crossing zero (falling); the ends of
    the stroke are candidates too."""
    from scipy.integrate import solve_ivp

    tanh_phi = np.tanh(phi)

    def foot(t):
        return foot_state(np.tanh(kinematics.stroke_clock(t, p.duration)), tanh_phi, trans, rot, p)

    def legs_share(t):
        """The legs' momentum and its rate over the body mass: 0 at the COM reading."""
        if not p.body_reference:
            return 0.0, 0.0
        s = foot(t)
        momentum, rate = leg.legs_forward_momentum(
            np.tanh(kinematics.stroke_clock(t, p.duration)),
            p.duration,
            trans,
            p.lateral_ratio,
            (np.cos(s.angle), s.sin_angle, s.angular_velocity, s.angular_acceleration),
            lp,
        )
        return momentum / p.body_mass, rate / p.body_mass

    def rhs(t, y):
        f = forces(y[0], foot(t), p)
        return (
            f.acceleration,
            y[0],
            f.drag_translational,
            f.drag_rotational,
            f.added_mass_translational,
            f.added_mass_rotational,
            f.body_drag,
        )

    def falling_acceleration(t, y):
        return rhs(t, y)[0] - legs_share(t)[1]

    falling_acceleration.direction = -1.0
    sol = solve_ivp(
        rhs,
        (0.0, p.duration),
        [float(v0)] + [0.0] * 6,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        events=falling_acceleration,
    )
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    end = sol.y[:, -1]
    times = np.concatenate([[0.0, p.duration], sol.t_events[0]])
    com = np.concatenate([[v0, end[0]], sol.y_events[0].reshape(-1, 7)[:, 0]])
    values = com - np.array([legs_share(t)[0] for t in times])
    best = int(np.argmax(values))
    peak, glide = float(values[best]), float(values[1])
    return ReferenceResult(
        peak_velocity=peak,
        peak_velocity_time=float(times[best]),
        glide_velocity=glide,
        end_velocity=float(end[0]),
        deceleration_pct=float(deceleration_pct(peak, glide)),
        distance=float(end[1]),
        impulse_total=float(thrust_parts(*end[2:6])[0]),
        impulse_drag_translational=float(end[2]),
        impulse_drag_rotational=float(end[3]),
        impulse_added_mass_translational=float(end[4]),
        impulse_added_mass_rotational=float(end[5]),
        impulse_body_drag=float(end[6]),
    )
