"""The public model: configuration + `simulate`, batched over strokes.

    model = frog_env.load_model()             # or load_model("my.yaml") / load_model({...})
    res = model.simulate(trans=0.8, rot=60.0)  # scalars or broadcasting arrays
    res.peak_velocity, res.velocity[..., -1], res.t

Public names (everything other modules may use; the rest is internal):
- `load_model`, `FrogModel` (`simulate`, `simulate_batch`, `stroke_parameters`,
  `simulate_reference`, `operating_range`, `with_overrides`, `params`, `leg_params`, `t`
  (read-only), `steps`, `config`), `StrokeResult`, `StrokeParameters`, `ReferenceResult`,
  `SUMMARY_FIELDS`, `WORK_FIELDS`, `SERIES_FIELDS`, `OPERATING_RANGE`, `field_reference`
  (the fields as docs/fields.md shows them).
- Parameters per stroke: `simulate(..., params={"foot.length": array, ...})` for any key of
  `frog_env.config.physical_keys()`, broadcasting with the strokes (docs/numerics.md §10).
- For callers that validate their own strokes (the vector env): `FrogModel.simulate_batch`
  takes 1-D float64 arrays as they are. Keep them inside `FrogModel.operating_range()`.
- For compiled callers (the env's numba bookkeeping): `glide(v, duration, params)`, a numba
  function callable from other numba code, and `Parameters`, the record it takes
  (`FrogModel.params`); `stroke_parameters(p, table, j)`, the `Parameters` of stroke j of a
  `StrokeParameters.table` (`p` itself where the table is None). numba types a plain tuple
  faster than a NamedTuple at a call from Python: pass `tuple(model.params)` and rebuild it
  inside compiled code as `Parameters(*values)`.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .compile.jit import njit
from .config import Config, load_config, physical_values
from .kernel import dynamics, fields, integrator
from .kernel.dynamics import Parameters
from .kernel.fields import SUMMARY_FIELDS
from .kernel.reference import ReferenceResult, reference_stroke
from .physics import kinematics
from .physics import leg as physics_leg
from .physics.leg import LegParameters
from .strokes import (
    OPERATING_RANGE,
    SERIES_FIELDS,
    WORK_FIELDS,
    StrokeParameters,
    StrokeResult,
    broadcast_shape,
    derived_series,
    field_reference,
    index_text,
    kernel_parameters,
    leg_parameters,
    parameter_arrays,
    reach_speed,
    stroke_inputs,
)

glide = njit(dynamics.glide)  # (velocity at the end, distance) of a passive glide, elementwise
# Stroke j's `Parameters` of a `StrokeParameters.table` (None: the model's own), from compiled code.
stroke_parameters = dynamics.stroke_parameters

__all__ = [
    "FrogModel",
    "StrokeResult",
    "ReferenceResult",
    "SUMMARY_FIELDS",
    "WORK_FIELDS",
    "SERIES_FIELDS",
    "Parameters",
    "LegParameters",
    "StrokeParameters",
    "glide",
    "stroke_parameters",
    "load_model",
    "OPERATING_RANGE",
    "field_reference",
]


class FrogModel:
    """The anuran swimming model of docs/model.md with one configuration."""

    def __init__(self, config: Config):
        self.config = config
        self._values = physical_values(config)
        self.params = kernel_parameters(self._values, config.readings)
        self.leg_params = leg_parameters(self._values, config.leg.segment_inertia)
        self._reach_speed = reach_speed(self._values)  # below it, no stroke need be checked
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
        self,
        trans,
        rot,
        phase=0.0,
        v0=0.0,
        series: bool = True,
        work: bool = True,
        params: Mapping[str, Any] | None = None,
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

        params: physical parameters of each stroke, by config key (any number of the fluid,
        body, foot, stroke and leg sections, `config.physical_keys()`), e.g. ``{"foot.length":
        np.linspace(0.02, 0.04, 5)}``: numbers or arrays that broadcast with the strokes (and
        widen the batch); the others are this model's. Or a `StrokeParameters` made by
        `stroke_parameters` (checked once, for strokes called many times). One compiled call
        for the whole batch; each stroke gives what a model made for its own parameters gives
        (to rounding), the derived quantities (the widths Eq. 1-2 take under
        `readings.widths`, the leg's inertias, ...) made from them by the same functions.
        Each value is checked as in a config file, and the operating range and the leg's
        reach hold per stroke (the step is each stroke's duration / `numerics.steps`);
        errors name the key or input and the stroke's index, e.g. ``foot.length[3] must be >
        0 (got -0.01)``. The result's `t` is per stroke (batch shape + time axis) where the
        duration varies, and the given keys are fields of the result (`res["foot.length"]`,
        batch shape). Readings and numerics hold for the whole model: make another
        (`with_overrides`) to vary them (docs/numerics.md §10).
        """
        inputs, shape = stroke_inputs(trans, rot, phase, v0)
        if params is not None:
            inputs, shape, own = self._with_parameters(inputs, shape, params)
            self._check_range(inputs, own)
            return self._simulate_inputs(inputs, shape, series, work, own)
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

    def stroke_parameters(
        self, params: Mapping[str, Any], shape=None, checked: bool = True
    ) -> StrokeParameters:
        """`params` (as `simulate` takes them) checked and made into the kernel's tables, for
        a batch of `shape` (default: the values' own broadcast shape): what
        `simulate_batch` takes, made once for many calls (the vector env's population).
        ``checked=False`` is for callers whose values are known to be valid (drawn within
        checked ranges): they are copied, not checked."""
        if checked:
            arrays = parameter_arrays(params)
        else:
            arrays = {key: np.array(values, dtype=float) for key, values in params.items()}
        own_shape = broadcast_shape({key: a.shape for key, a in arrays.items()}, "params")
        if shape is None:
            shape = own_shape
        shape = tuple(shape)
        broadcast_shape({"params": own_shape, "batch": shape}, "params and the batch", shape)
        return StrokeParameters(
            arrays, shape, self._values, self.config.readings, self.config.leg.segment_inertia
        )

    def _with_parameters(self, inputs, shape, params):
        """The (4, n) inputs broadcast with `params`, the batch's shape, and its
        `StrokeParameters`."""
        made = params if isinstance(params, StrokeParameters) else None
        arrays = parameter_arrays(params) if made is None else made.given
        own_shape = () if made is not None and made.shared else None
        shapes = {
            "strokes": shape,
            **{key: own_shape or a.shape for key, a in arrays.items()},
        }
        if made is not None and not made.shared:
            shapes = {"strokes": shape, "params": made.shape}
        batch = broadcast_shape(shapes, "stroke inputs and params")
        if batch != shape:
            aligned = inputs.reshape((4,) + (1,) * (len(batch) - len(shape)) + shape)
            inputs = np.broadcast_to(aligned, (4, *batch)).reshape(4, -1)
        if made is None:
            made = StrokeParameters(
                arrays, batch, self._values, self.config.readings, self.config.leg.segment_inertia
            )
        elif made.shape != batch:
            if not made.shared:
                raise ValueError(
                    f"params made for a batch of shape {made.shape} cannot serve strokes of "
                    f"shape {batch}"
                )
            made = made.reshaped(batch)
        return inputs, batch, made

    def operating_range(self) -> dict[str, tuple[float, float]]:
        """The validated (low, high) of `trans` (m/s), `rot` (rad/s) and `v0` (m/s) at this
        model's step: `OPERATING_RANGE` over the step, and a rotation amplitude of at most pi
        (docs/numerics.md §8). `simulate` refuses strokes outside it."""
        return {name: limits[:2] for name, limits in self._operating_limits().items()}

    def _operating_limits(self, duration=None) -> dict[str, tuple]:
        """(low, high, unit, reason) of each input at strokes of `duration` (s; a float or an
        array of them: the limits then are arrays; default: this model's)."""
        duration = self.config.stroke.duration if duration is None else duration
        h = duration / self.steps
        limits = {}
        for name, (low, high, unit, meaning) in OPERATING_RANGE.items():
            reason = (
                f"{meaning} within [{low:g}, {high:g}] at {self.steps} RK4 steps of "
                f"{np.max(h) * 1e3:.4g} ms; raise numerics.steps for larger values"
            )
            limits[name] = (low / h, high / h, unit, reason)
        # The foot angle stays within [0, pi] (Eq. 1's plate faces aft) while A_r <= pi;
        # A_r is linear in W_r.
        broadside = np.pi / kinematics.amplitude(1.0, duration)
        if np.any(broadside < limits["rot"][1]):
            limits["rot"] = (
                0.0 * broadside,
                np.minimum(broadside, limits["rot"][1]),
                "rad/s",
                "the rotation amplitude 2 t_ps W_r / pi "
                "must stay <= pi: the foot angle within [0, pi]",
            )
        if np.ndim(duration) == 0:
            limits = {
                name: (float(lo), float(hi), *rest) for name, (lo, hi, *rest) in limits.items()
            }
        return limits

    def _check_range(self, inputs: np.ndarray, own: StrokeParameters | None = None) -> None:
        """A one-line error naming the first input outside `operating_range` (with strokes of
        their own parameters, each stroke's range, and the stroke's index)."""
        limits, duration = self._limits, None
        if own is not None and "stroke.duration" in own.given:
            duration = own.value("stroke.duration")
            limits = self._operating_limits(duration)
        for row, name in ((0, "trans"), (1, "rot"), (3, "v0")):
            low, high, unit, reason = limits[name]
            values = inputs[row]
            outside = (values < low) | (values > high)
            if outside.any():
                i = int(np.argmax(outside))
                where = "" if own is None else index_text(i, own.shape)
                if np.ndim(duration) == 1:  # this stroke's own range and step
                    low, high, unit, reason = self._operating_limits(float(duration[i]))[name]
                raise ValueError(
                    f"{name}{where}={values[i]:g} {unit} is outside the validated operating "
                    f"range [{np.ravel(low)[0]:.4g}, {np.ravel(high)[0]:.4g}] {unit} ({reason}; "
                    f"docs/numerics.md §8)"
                )

    def simulate_batch(
        self,
        trans: np.ndarray,
        rot: np.ndarray,
        phase: np.ndarray,
        v0: np.ndarray,
        work: bool = True,
        params: StrokeParameters | Mapping[str, Any] | None = None,
    ) -> StrokeResult:
        """`simulate` for callers whose strokes are already valid (the vector env): 1-D
        float64 arrays of one length, finite, |phase| <= 1, inside `operating_range()`.
        The inputs are neither checked nor reshaped (the leg's reach with ``work=True`` and
        the results' finiteness still are), and no time series are kept; the result's batch
        shape is (n,). Read its columns with `StrokeResult.columns()`. Other real dtypes
        and strided views are taken as float64 copies (the compiled kernel reads C-contiguous
        float64 only). `params`: the strokes' own parameters, `stroke_parameters(...)` of n
        strokes (made once, checked once) or a mapping as `simulate` takes (checked each
        call, made for n strokes); each stroke's operating range is then the caller's to keep.
        """
        inputs = np.stack((trans, rot, phase, v0)).astype(np.float64, copy=False)
        if params is not None and not isinstance(params, StrokeParameters):
            params = self.stroke_parameters(params, trans.shape)
        return self._simulate_inputs(inputs, trans.shape, False, work, params)

    def _simulate_inputs(
        self,
        inputs: np.ndarray,
        shape: tuple,
        series: bool,
        work: bool,
        own: StrokeParameters | None = None,
    ) -> StrokeResult:
        """`simulate` of validated inputs, a (4, n) float array of (trans, rot, phase, v0),
        with the strokes' own parameters `own`, if any."""
        p_values, lp_values = self._kernel_params
        table = leg_table = None
        if own is not None:
            p_values, lp_values, table, leg_table = own.kernel_arguments
        summary, series_out, non_finite = integrator.integrate_strokes(
            inputs[0],
            inputs[1],
            np.pi * inputs[2],
            inputs[3],
            p_values,
            lp_values,
            self.steps,
            series,
            work,
            table,
            leg_table,
        )
        if work or self.params.body_reference:
            self._check_reach(inputs, own)
        if non_finite >= 0:
            self._refuse_non_finite(inputs, non_finite, own)
        channels = None
        if series:
            channels = derived_series(
                {
                    name: series_out[j].T.reshape(shape + (self.steps + 1,))
                    for j, name in enumerate(fields.CHANNELS)
                    if work or name not in fields.WORK_CHANNELS
                }
            )
        if own is None:
            return StrokeResult(inputs, summary, self.t, shape, channels, work)
        t = self.t
        if "stroke.duration" in own.given:
            duration = np.broadcast_to(own.value("stroke.duration"), (inputs.shape[1],))
            t = np.linspace(0.0, duration, self.steps + 1, axis=-1).reshape(shape + (-1,))
        return StrokeResult(inputs, summary, t, shape, channels, work, own.columns())

    @staticmethod
    def _refuse_non_finite(inputs, i, own=None) -> None:
        """A one-line error naming stroke i, whose result is not finite."""
        (trans, rot, phase, v0), where, values = inputs[:, i], "", ""
        if own is not None:
            where = index_text(i, own.shape)
            values = "".join(f", {key}={column[i]:g}" for key, column in own.columns().items())
        raise ValueError(
            f"stroke{where} trans={trans:g} m/s, rot={rot:g} rad/s, phase={phase:g}, "
            f"v0={v0:g} m/s{values}: the integrator's result is not finite (the configuration "
            f"lies outside the validated range; try more numerics.steps; docs/numerics.md §8)"
        )

    def leg_extension(self, trans, params: StrokeParameters | None = None):
        """Largest hip-ankle distance over the stroke / (thigh + shank), of strokes `trans`
        (with `params`, each stroke's own leg and stroke). The ankle moves on a straight
        line, so the farthest point is one of its ends."""
        value = self._values.__getitem__ if params is None else params.value
        travel = self.ankle_travel(np.asarray(trans, dtype=float), params)
        forward, lateral = value("leg.ankle_start_forward"), value("leg.ankle_start_lateral")
        ends = [
            np.hypot(forward - d, lateral + value("stroke.lateral_ratio") * d)
            for d in (0.0 * travel, travel)
        ]
        return np.maximum(*ends) / (value("leg.thigh_length") + value("leg.shank_length"))

    def _check_reach(self, inputs, own: StrokeParameters | None = None):
        fastest = inputs[0, 0] if inputs.shape[1] == 1 else inputs[0].max(initial=0.0)
        if own is None and fastest < (1.0 - 1e-9) * self._reach_speed:
            return
        beyond = np.flatnonzero(~(self.leg_extension(inputs[0], own) < 1.0))
        if beyond.size:
            i = beyond[0]
            value = self._values.__getitem__ if own is None else own.value

            def at(key):  # the stroke's own value
                return float(np.broadcast_to(value(key), inputs[0].shape)[i])

            reach = at("leg.thigh_length") + at("leg.shank_length")
            travel = float(np.broadcast_to(self.ankle_travel(inputs[0], own), inputs[0].shape)[i])
            where = "" if own is None else index_text(i, own.shape)
            way_out = (
                "read the COM's velocity (readings.velocity_reference: com), which needs no leg"
                if self.params.body_reference
                else "simulate with work=False"
            )
            raise ValueError(
                f"stroke{where} trans={inputs[0, i]:g} m/s, rot={inputs[1, i]:g} rad/s, "
                f"phase={inputs[2, i]:g}: the ankle path leaves the leg's reach "
                f"(thigh + shank = {reach:g} m; the ankle travels {travel:g} m aft from "
                f"({at('leg.ankle_start_forward'):g}, {at('leg.ankle_start_lateral'):g}) m of "
                f"the hip). Shorten the stroke, lengthen the leg, or {way_out}."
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

    def ankle_travel(self, trans, params: StrokeParameters | None = None):
        """Aft travel of the ankle over the stroke, the foot's (docs/model.md §2.3), m (with
        `params`, at each stroke's own duration)."""
        duration = (
            self.config.stroke.duration if params is None else params.value("stroke.duration")
        )
        return kinematics.foot_travel(kinematics.TANH_HALF_PI, duration, trans)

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
        if self.params.body_reference:
            self._check_reach(inputs)
        return reference_stroke(
            self.params, self.leg_params, trans, rot, np.pi * phase, v0, rtol=rtol
        )


def load_model(path: str | Path | Mapping[str, Any] | Config | None = None) -> FrogModel:
    """A model from the shipped defaults, overridden by a YAML file or a mapping. The
    defaults' own model is made once a process and shared by every env: leave its attributes
    as they are, and make another model with `with_overrides` or `FrogModel(config)`."""
    return _shipped_model() if path is None else FrogModel(load_config(path))


@functools.cache
def _shipped_model() -> FrogModel:
    return FrogModel(load_config())
