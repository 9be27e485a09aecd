"""The public model: configuration + `simulate`, batched over strokes.

    model = frog_env.load_model()             # or load_model("my.yaml") / load_model({...})
    res = model.simulate(trans=0.8, rot=60.0)  # scalars or broadcasting arrays
    res.peak_velocity, res.velocity[..., -1], res.t

Public names (everything other modules may use; the rest is internal):
- `load_model`, `FrogModel` (`simulate`, `simulate_batch`, `simulate_reference`,
  `operating_range`, `with_overrides`, `params`, `leg_params`, `t` (read-only), `steps`,
  `config`), `StrokeResult`, `ReferenceResult`, `SUMMARY_FIELDS`, `WORK_FIELDS`,
  `SERIES_FIELDS`, `OPERATING_RANGE`, `field_reference` (the fields as docs/fields.md shows
  them).
- For callers that validate their own strokes (the vector env): `FrogModel.simulate_batch`
  takes 1-D float64 arrays as they are. Keep them inside `FrogModel.operating_range()`.
- For compiled callers (the env's numba bookkeeping): `glide(v, duration, params)`, a numba
  function callable from other numba code, and `Parameters`, the record it takes
  (`FrogModel.params`). numba types a plain tuple faster than a NamedTuple at a call from
  Python: pass `tuple(model.params)` and rebuild it inside compiled code as
  `Parameters(*values)`.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .compile.jit import njit
from .config import Config, load_config
from .kernel import dynamics, fields, integrator
from .kernel.dynamics import Parameters
from .kernel.fields import SUMMARY_FIELDS
from .kernel.reference import ReferenceResult, reference_stroke
from .physics import kinematics
from .physics import leg as physics_leg
from .physics.leg import LegParameters, cylinder_inertia
from .strokes import SERIES_FIELDS, WORK_FIELDS, StrokeResult, derived_series, stroke_inputs

glide = njit(dynamics.glide)  # (velocity at the end, distance) of a passive glide, elementwise

__all__ = [
    "FrogModel",
    "StrokeResult",
    "ReferenceResult",
    "SUMMARY_FIELDS",
    "WORK_FIELDS",
    "SERIES_FIELDS",
    "Parameters",
    "LegParameters",
    "glide",
    "load_model",
    "OPERATING_RANGE",
    "field_reference",
]

# The validated operating range (docs/numerics.md §8): per RK4 step of h seconds, the foot
# turns at most W_r h, travels at most V_t h, and the body moves v0 h at its start speed
# (and the rotation amplitude stays <= pi). Inside it, at 40 steps or more, peak and glide
# agree with solve_ivp to 1e-5 at the shipped configuration (python
# benchmarks/convergence.py --edges); fewer steps trade accuracy for speed.
OPERATING_RANGE = {
    "trans": (0.0, 4.3e-3, "m/s", "the foot's travel per step"),
    "rot": (0.0, 0.2, "rad/s", "the foot's rotation per step"),
    "v0": (-1.3e-3, 6.7e-3, "m/s", "the body's travel per step at its start speed"),
}


class FrogModel:
    """The anuran swimming model of docs/model.md with one configuration."""

    def __init__(self, config: Config):
        self.config = config
        readings = config.readings
        width = 2.0 if readings.widths == "full" else 1.0  # the widths Eq. 1-2 are given
        self.params = Parameters(
            density=config.fluid.density,
            body_mass=config.body.mass,
            frontal_area=config.body.frontal_area,
            body_drag_coefficient=config.body.drag_coefficient,
            body_added_mass_coefficient=config.body.added_mass_coefficient,
            base_half_width=width * config.foot.base_half_width,
            tip_half_width=width * config.foot.tip_half_width,
            foot_length=config.foot.length,
            foot_drag_coefficient=config.foot.drag_coefficient,
            duration=config.stroke.duration,
            lateral_ratio=config.stroke.lateral_ratio,
            drag_feet=2.0 if readings.eq1_feet == "per_foot" else 1.0,
            body_reference=readings.velocity_reference == "body",
            absolute_work=readings.work == "absolute",
        )
        self.leg_params = _leg_parameters(config)
        self._kernel_params = (tuple(self.params), tuple(self.leg_params))  # fast to dispatch
        self.steps = config.numerics.steps
        self.t = np.linspace(0.0, config.stroke.duration, self.steps + 1)
        self.t.flags.writeable = False  # models are shared (`load_model`, the vector env)
        self._limits = self._operating_limits()
        self._bounds = [self._limits[name][:2] for name in ("trans", "rot", "v0")]

    def with_overrides(self, overrides: Mapping[str, Any]) -> FrogModel:
        """A new model whose configuration is this one's with `overrides` merged over it."""
        return FrogModel(load_config(overrides, base=self.config))

    def simulate(
        self, trans, rot, phase=0.0, v0=0.0, series: bool = True, work: bool = True
    ) -> StrokeResult:
        """Simulate power strokes from their peak foot velocities.

        trans: peak aft foot translational velocity V_t (m/s); rot: peak foot angular
        velocity W_r (rad/s); phase: lag of the rotation peak behind the translation peak,
        as a fraction of the stroke (phi = pi * phase, in [-1, 1]); v0: the body's velocity at
        the start of the stroke (m/s). Scalars or arrays that broadcast together; the result's
        summaries have the broadcast shape, its time series one more (time) axis. With
        ``series=False`` only the summaries are kept (faster for large sweeps and the env);
        ``work=False`` skips the leg's inverse dynamics (docs/model.md §5: joint work, COM work,
        efficiency), which also lifts the requirement that the ankle path stays within reach.
        """
        inputs, shape = stroke_inputs(trans, rot, phase, v0)
        (t_low, t_high), (r_low, r_high), (v_low, v_high) = self._bounds
        if not (  # one stroke of floats inside the range (the env's step), or the full check
            shape == ()
            and type(trans) is float
            and type(rot) is float
            and type(v0) is float
            and t_low <= trans <= t_high
            and r_low <= rot <= r_high
            and v_low <= v0 <= v_high
        ):
            self._check_range(inputs)
        return self._simulate_inputs(inputs, shape, series, work)

    def operating_range(self) -> dict[str, tuple[float, float]]:
        """The validated (low, high) of `trans` (m/s), `rot` (rad/s) and `v0` (m/s) at this
        model's step: `OPERATING_RANGE` over the step, and a rotation amplitude of at most pi
        (docs/numerics.md §8). `simulate` refuses strokes outside it."""
        return {name: limits[:2] for name, limits in self._operating_limits().items()}

    def _operating_limits(self) -> dict[str, tuple[float, float, str, str]]:
        h = self.config.stroke.duration / self.steps
        limits = {}
        for name, (low, high, unit, meaning) in OPERATING_RANGE.items():
            reason = (
                f"{meaning} within [{low:g}, {high:g}] at {self.steps} RK4 steps of "
                f"{h * 1e3:.4g} ms; raise numerics.steps for larger values"
            )
            limits[name] = (low / h, high / h, unit, reason)
        # The foot angle stays within [0, pi] (Eq. 1's plate faces aft) while A_r <= pi;
        # A_r is linear in W_r.
        broadside = np.pi / kinematics.amplitude(1.0, self.config.stroke.duration)
        if broadside < limits["rot"][1]:
            limits["rot"] = (
                0.0,
                broadside,
                "rad/s",
                "the rotation amplitude 2 t_ps W_r / pi "
                "must stay <= pi: the foot angle within [0, pi]",
            )
        return limits

    def _check_range(self, inputs: np.ndarray) -> None:
        """A one-line error naming the first input outside `operating_range`."""
        for row, name in ((0, "trans"), (1, "rot"), (3, "v0")):
            low, high, unit, reason = self._limits[name]
            values = inputs[row]
            outside = (values < low) | (values > high)
            if outside.any():
                raise ValueError(
                    f"{name}={values[outside][0]:g} {unit} is outside the validated operating "
                    f"range [{low:.4g}, {high:.4g}] {unit} ({reason}; docs/numerics.md §8)"
                )

    def simulate_batch(
        self,
        trans: np.ndarray,
        rot: np.ndarray,
        phase: np.ndarray,
        v0: np.ndarray,
        work: bool = True,
    ) -> StrokeResult:
        """`simulate` for callers whose strokes are already valid (the vector env): 1-D
        float64 arrays of one length, finite, |phase| <= 1, inside `operating_range()`.
        The inputs are neither checked nor reshaped (the leg's reach with ``work=True`` and
        the results' finiteness still are), and no time series are kept; the result's batch
        shape is (n,). Read its columns with `StrokeResult.columns()`. Other real dtypes
        and strided views are taken as float64 copies (the compiled kernel reads C-contiguous
        float64 only)."""
        inputs = np.stack((trans, rot, phase, v0)).astype(np.float64, copy=False)
        return self._simulate_inputs(inputs, trans.shape, False, work)

    def _simulate_inputs(
        self, inputs: np.ndarray, shape: tuple, series: bool, work: bool
    ) -> StrokeResult:
        """`simulate` of validated inputs, a (4, n) float array of (trans, rot, phase, v0)."""
        summary, series_out, non_finite = integrator.integrate_strokes(
            inputs[0],
            inputs[1],
            np.pi * inputs[2],
            inputs[3],
            *self._kernel_params,
            self.steps,
            series,
            work,
        )
        if work or self.params.body_reference:
            self._check_reach(inputs)
        if non_finite >= 0:
            self._refuse_non_finite(inputs, non_finite)
        channels = None
        if series:
            channels = derived_series(
                {
                    name: series_out[j].T.reshape(shape + (self.steps + 1,))
                    for j, name in enumerate(fields.CHANNELS)
                    if work or name not in fields.WORK_CHANNELS
                }
            )
        return StrokeResult(inputs, summary, self.t, shape, channels, work)

    @staticmethod
    def _refuse_non_finite(inputs, i) -> None:
        """A one-line error naming stroke i, whose result is not finite."""
        trans, rot, phase, v0 = inputs[:, i]
        raise ValueError(
            f"stroke trans={trans:g} m/s, rot={rot:g} rad/s, phase={phase:g}, v0={v0:g} m/s: "
            f"the integrator's result is not finite (the configuration lies outside the "
            f"validated range; try more numerics.steps; docs/numerics.md §8)"
        )

    def leg_extension(self, trans):
        """Largest hip-ankle distance over the stroke / (thigh + shank). The ankle moves on
        a straight line, so the farthest point is one of its ends."""
        leg, stroke = self.config.leg, self.config.stroke
        travel = self.ankle_travel(np.asarray(trans, dtype=float))
        ends = [
            np.hypot(
                leg.ankle_start_forward - d, leg.ankle_start_lateral + stroke.lateral_ratio * d
            )
            for d in (0.0 * travel, travel)
        ]
        return np.maximum(*ends) / (leg.thigh_length + leg.shank_length)

    def _check_reach(self, inputs):
        beyond = np.flatnonzero(~(self.leg_extension(inputs[0]) < 1.0))
        if beyond.size:
            i = beyond[0]
            leg = self.config.leg
            raise ValueError(
                f"stroke trans={inputs[0, i]:g} m/s, rot={inputs[1, i]:g} rad/s, "
                f"phase={inputs[2, i]:g}: the ankle path leaves the leg's reach "
                f"(thigh + shank = {leg.thigh_length + leg.shank_length:g} m; the ankle "
                f"travels {self.ankle_travel(inputs[0, i]):g} m aft from "
                f"({leg.ankle_start_forward:g}, {leg.ankle_start_lateral:g}) m of the hip). "
                f"Shorten the stroke, lengthen the leg, or simulate with work=False."
            )

    def leg_pose(self, trans: float, rot: float, phase: float, t) -> dict[str, np.ndarray]:
        """Where the left leg is at times `t` (s) of a stroke, relative to its hip (m, body
        frame: x forward, y outward): "knee" and "ankle" (len(t), 2), and "foot_angle"
        theta_f (len(t),, rad from the midline; docs/model.md §2, §5.1). The right leg is
        its mirror image."""
        leg, stroke = self.config.leg, self.config.stroke
        t = np.atleast_1d(np.asarray(t, dtype=float))
        px, py, vx, vy, ax, ay = physics_leg.ankle_path(
            t,
            stroke.duration,
            trans,
            stroke.lateral_ratio,
            leg.ankle_start_forward,
            leg.ankle_start_lateral,
        )
        thigh, *_ = physics_leg.two_link_inverse_kinematics(
            px, py, vx, vy, ax, ay, leg.thigh_length, leg.shank_length
        )
        _, _, theta, _, _ = kinematics.foot_kinematics(
            t, stroke.duration, trans, rot, np.pi * phase
        )
        knee = leg.thigh_length * np.stack([np.cos(thigh), np.sin(thigh)], -1)
        return {"knee": knee, "ankle": np.stack([px, py], -1), "foot_angle": theta}

    def ankle_travel(self, trans):
        """Aft travel of the ankle over the stroke, the foot's (docs/model.md §2.3), m."""
        return kinematics.foot_travel(kinematics.TANH_HALF_PI, self.config.stroke.duration, trans)

    def simulate_reference(
        self, trans: float, rot: float, phase: float = 0.0, v0: float = 0.0, rtol: float = 1e-10
    ) -> ReferenceResult:
        """One stroke by `scipy.integrate.solve_ivp` (DOP853), for checking `simulate`: its
        peak, glide, deceleration, distance and impulses (`ReferenceResult`)."""
        inputs, shape = stroke_inputs(trans, rot, phase, v0)
        if shape != ():
            raise ValueError(
                f"simulate_reference takes one stroke: numbers, not arrays (got shape {shape})"
            )
        self._check_range(inputs)
        (trans,), (rot,), (phase,), (v0,) = inputs
        return reference_stroke(self.params, trans, rot, np.pi * phase, v0, rtol=rtol)


def _leg_parameters(config: Config) -> LegParameters:
    leg, foot = config.leg, config.foot
    paper = leg.segment_inertia == "paper"
    a, b, c = foot.base_half_width, foot.tip_half_width, foot.length
    # The foot is a uniform trapezoidal plate rotating about the ankle, in its own plane.
    area, first, second = c * (a + b) / 2.0, c * c * (a + 2 * b) / 6.0, c**3 * (a + 3 * b) / 12.0
    foot_com = first / area
    return LegParameters(
        thigh_mass=leg.thigh_mass,
        shank_mass=leg.shank_mass,
        foot_mass=leg.foot_mass,
        thigh_inertia=cylinder_inertia(leg.thigh_mass, leg.thigh_length, leg.thigh_radius, paper),
        shank_inertia=cylinder_inertia(leg.shank_mass, leg.shank_length, leg.shank_radius, paper),
        foot_inertia=leg.foot_mass * (second / area - foot_com**2),
        thigh_length=leg.thigh_length,
        shank_length=leg.shank_length,
        foot_com=foot_com,
        thigh_radius=leg.thigh_radius,
        shank_radius=leg.shank_radius,
        segment_drag_coefficient=leg.segment_drag_coefficient,
        ankle_start_forward=leg.ankle_start_forward,
        ankle_start_lateral=leg.ankle_start_lateral,
    )


def load_model(path: str | Path | Mapping[str, Any] | Config | None = None) -> FrogModel:
    """A model from the shipped defaults, overridden by a YAML file or a mapping. The
    defaults' own model is made once a process and shared by every env: leave its attributes
    as they are, and make another model with `with_overrides` or `FrogModel(config)`."""
    return _shipped_model() if path is None else FrogModel(load_config(path))


@functools.cache
def _shipped_model() -> FrogModel:
    return FrogModel(load_config())


def field_reference() -> str:
    """Every result field with its unit and meaning, as Markdown: docs/fields.md is this
    text (`frogswim configs --fields`; tests/test_config.py keeps the two equal)."""
    lines = [
        "# Result fields",
        "",
        "Generated by `frogswim configs --fields` from `frog_env.model.SUMMARY_FIELDS` and",
        "`SERIES_FIELDS`. Every summary is also a column of `frogswim sweep`'s `sweep.csv`",
        "and a key of `frogswim stroke --json`.",
        "",
    ]
    for title, group in (
        ("Per stroke (`SUMMARY_FIELDS`)", SUMMARY_FIELDS),
        ("Per sample (`SERIES_FIELDS`, with `series=True`)", SERIES_FIELDS),
    ):
        lines += [f"## {title}", "", "| field | unit | meaning |", "| --- | --- | --- |"]
        lines += [f"| `{name}` | {unit} | {meaning} |" for name, (unit, meaning) in group.items()]
        lines.append("")
    return "\n".join(lines)
