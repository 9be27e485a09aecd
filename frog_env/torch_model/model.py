"""The swimming model of docs/model.md in plain PyTorch: `TorchFrogModel.simulate`.

An independent twin of the compiled kernel (`frog_env.kernel`): float64 tensors, every
operation differentiable, batched over any broadcastable stroke inputs and per-stroke
parameters. The equations are in the modules named after the sections of docs/model.md
(kinematics §2, hydrodynamics §3, dynamics §4, peaks §4.3, leg §5); this module holds the
configuration, the readings and the summaries. Shapes: strokes are flattened to a batch
axis (n,); time samples add a leading axis, (steps + 1, n).

    model = load_torch_model()
    model.params["foot.length"].requires_grad_()
    res = model.simulate(0.8, 60.0)
    res.peak_velocity.backward()       # d peak / d foot length in model.params[...].grad
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from frog_env.config import Config, ConfigError, load_config

from .dynamics import body_forces, integrate, prescribed_foot
from .leg import ankle_position, joint_powers, leg_extension, legs_forward_momentum, simpson
from .peaks import peak_velocity, sampled_maximum

# The config values the equations take, by their config key (SI units). Each is a 0-d
# tensor in `TorchFrogModel.params`, which a user may mark requires_grad, and each may be
# given per stroke to `simulate(params=...)`.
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
INPUTS = ("trans", "rot", "phase", "v0")


class TorchStrokeResult(dict):
    """Summaries of `TorchFrogModel.simulate` by name, as items or attributes (batch shape),
    plus `t` (steps + 1,), or (batch shape + (steps + 1,)) with a per-stroke duration, and
    the sampled `velocity` (batch shape + (steps + 1,))."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"TorchStrokeResult has no field {name!r}") from None


class TorchFrogModel:
    """The model of docs/model.md with one configuration, in PyTorch.

    `params` maps each key of PARAMETERS to a 0-d tensor (device, dtype of the model); mark
    any of them requires_grad to differentiate the results with respect to it. Every
    reading of the config is honoured: `readings.widths`, `eq1_feet`, `rotational_added_mass`,
    `work`, `velocity_reference` and `leg.segment_inertia`.
    """

    def __init__(self, config: Config, device="cpu", dtype=torch.float64):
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
        self.body_reference = config.readings.velocity_reference == "body"  # §4.5
        self.paper_inertia = config.leg.segment_inertia == "paper"
        self.steps = config.numerics.steps

    def to(self, device=None, dtype=None) -> TorchFrogModel:
        """This model on another device or dtype (a copy; parameters detached)."""
        out = TorchFrogModel(self.config, device or self.device, dtype or self.dtype)
        out.params = {k: v.detach().to(out.device, out.dtype) for k, v in self.params.items()}
        return out

    def equation_params(self, per_stroke: Mapping[str, torch.Tensor] | None = None) -> dict:
        """`params`, with `per_stroke` values over them, plus what the readings make of
        them: the foot widths Eq. 1-2 take (eq.a, eq.b), the feet Eq. 1 is multiplied by
        (eq.drag_feet) and Eq. 2's m61 over its printed value (eq.m61)."""
        p = {**self.params, **(per_stroke or {})}
        width = 2.0 if self.config.readings.widths == "full" else 1.0  # widths Eq. 1-2 take
        p["eq.a"], p["eq.b"] = width * p["foot.base_half_width"], width * p["foot.tip_half_width"]
        p["eq.drag_feet"] = 2.0 if self.config.readings.eq1_feet == "per_foot" else 1.0
        p["eq.m61"] = 2.0 if self.config.readings.rotational_added_mass == "strip" else 1.0
        return p

    def _tensor(self, name, x):
        try:
            return torch.as_tensor(x, dtype=self.dtype, device=self.device)
        except (TypeError, ValueError, RuntimeError):
            raise ValueError(
                f"{name} must be a number or a tensor of numbers (got {x!r})"
            ) from None

    def _inputs(self, trans, rot, phase, v0, params):
        """The stroke inputs and per-stroke parameters as tensors of one broadcast shape,
        checked: finite, |phase| <= 1, each parameter by its config rule."""
        params = dict(params or {})
        unknown = sorted(set(params) - set(PARAMETERS))
        if unknown:
            raise ValueError(
                f"params: {unknown[0]!r} is not a parameter of the equations "
                f"(PARAMETERS: {', '.join(PARAMETERS)})"
            )
        names = INPUTS + tuple(params)
        values = (trans, rot, phase, v0, *params.values())
        tensors = [self._tensor(n, x) for n, x in zip(names, values, strict=True)]
        try:
            tensors = torch.broadcast_tensors(*tensors)
        except RuntimeError:
            shapes = ", ".join(f"{n}{tuple(x.shape)}" for n, x in zip(names, tensors, strict=True))
            raise ValueError(f"stroke inputs do not broadcast together: {shapes}") from None
        for name, x in zip(INPUTS, tensors, strict=False):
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
        for key, x in zip(params, tensors[4:], strict=True):
            self._check_parameter(key, x.detach().reshape(-1))
        return tensors[:4], dict(zip(params, tensors[4:], strict=True))

    def _check_parameter(self, key, values):
        """A ValueError naming the key, the first stroke and the config's own message where
        a per-stroke value breaks the config's rule for the key."""
        section, name = key.split(".")
        rule = next(
            f.metadata["rule"]
            for f in dataclasses.fields(getattr(self.config, section))
            if f.name == name
        )
        bad = ~(torch.isfinite(values) & torch.as_tensor(rule(values), device=values.device))
        if bad.any():
            i = int(torch.nonzero(bad)[0])
            try:
                load_config({section: {name: values[i].item()}}, base=self.config)
                reason = f"{key} must be finite (got {values[i].item()})"
            except ConfigError as exc:
                reason = str(exc)
            raise ValueError(f"params: {reason} at stroke {i}")

    def simulate(
        self,
        trans,
        rot,
        phase=0.0,
        v0=0.0,
        steps: int | None = None,
        work: bool = True,
        params: Mapping[str, Any] | None = None,
    ) -> TorchStrokeResult:
        """Simulate power strokes (docs/model.md §2-5): `trans` V_t (m/s), `rot` W_r (rad/s),
        `phase` the rotation lag as a fraction of the stroke (phi = pi phase), `v0` the start
        velocity (m/s), numbers or tensors that broadcast; `steps` RK4 steps (even; default
        the config's numerics.steps); `work=False` skips the leg's inverse dynamics (§5:
        no work fields, and the leg's reach is not checked); `params` maps keys of
        PARAMETERS to per-stroke values (numbers or tensors broadcasting with the strokes)
        that replace `self.params` for those strokes. Returns FrogModel.simulate's summaries
        as tensors."""
        steps = self.steps if steps is None else int(steps)
        if steps < 4 or steps % 2:
            raise ValueError(f"steps must be an even integer >= 4 (got {steps})")
        (trans, rot, phase, v0), per_stroke = self._inputs(trans, rot, phase, v0, params)
        shape = trans.shape
        stroke = (trans.reshape(-1), rot.reshape(-1), math.pi * phase.reshape(-1))
        p = self.equation_params({k: v.reshape(-1) for k, v in per_stroke.items()})
        duration = p["stroke.duration"]
        h = duration / steps
        # The prescribed foot on the half-step grid, shared by RK4's stages (§4).
        grid = torch.arange(2 * steps + 1, dtype=self.dtype, device=self.device)[:, None]
        foot = prescribed_foot(0.5 * h * grid, stroke, p)
        states = integrate(v0.reshape(-1), h, foot, p, steps)
        t = 0.5 * h * grid[::2]  # (steps + 1, 1), or (steps + 1, n) with a per-stroke duration
        velocity = states[:, 0]  # (steps + 1, n)
        samples = foot.at(slice(None, None, 2))
        forces = body_forces(velocity, samples, p)
        reported, reported_acceleration = velocity, forces.acceleration
        if self.body_reference:  # §4.5: the velocity of a point on the body, v - P_legs / m
            momentum, rate = legs_forward_momentum(t, samples, stroke[0], p)
            reported = velocity - momentum / p["body.mass"]
            reported_acceleration = forces.acceleration - rate / p["body.mass"]
        out = self._summaries(reported, reported_acceleration, forces, states, h, duration)
        if work:
            out.update(self._work(t, samples, velocity, forces, stroke[0], p, h, duration, out))
            self._check_reach(out["leg_extension_max"], stroke)
        elif self.body_reference:  # the legs' momentum needs the leg within reach
            extension = leg_extension(*ankle_position(t, stroke[0], p), p)
            self._check_reach(extension.max(0).values, stroke)
        result = TorchStrokeResult({k: v.reshape(shape) for k, v in out.items()})
        for name, value in result.items():
            if not torch.isfinite(value.detach()).all():
                raise ValueError(
                    f"{name} is not finite for some stroke (a parameter out of range?)"
                )
        result["t"] = t[:, 0] if t.shape[1] == 1 else t.T.reshape(*shape, steps + 1)
        result["velocity"] = velocity.T.reshape(*shape, steps + 1)
        return result

    def _summaries(self, velocity, acceleration, forces, states, h, duration):
        """§4.3 outputs of the sampled stroke; `velocity`, `acceleration` are the reported
        velocity's (§4.5), the forces and states the COM's."""
        thrust_parts = forces.thrust
        thrust = sum(thrust_parts)
        drag = thrust_parts.drag_translational + thrust_parts.drag_rotational
        amass = thrust_parts.added_mass_translational + thrust_parts.added_mass_rotational
        peak, peak_time = peak_velocity(velocity, acceleration, h)
        glide = velocity[-1]
        thrust_max, thrust_max_t = sampled_maximum(thrust, h)
        minus_min, thrust_min_t = sampled_maximum(-thrust, h)
        end, half = states[-1], states[(states.shape[0] - 1) // 2]
        dt, dr, at, ar, bd = end[2], end[3], end[4], end[5], end[6]
        total = dt + dr + at + ar
        first_half = half[2] + half[3] + half[4] + half[5]
        return {
            "peak_velocity": peak,
            "peak_velocity_time": peak_time,
            "glide_velocity": glide,
            "end_velocity": end[0],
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
            "peak_negative_drag_thrust": torch.clamp(sampled_maximum(-drag, h)[0], min=0.0),
            "peak_negative_added_mass_thrust": torch.clamp(sampled_maximum(-amass, h)[0], min=0.0),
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

    def _work(self, t, foot, velocity, forces, trans, p, h, duration, summaries):
        """§5.4-5.5: joint work of both legs by Simpson's rule over the samples, COM work and
        efficiency in the configured reading (readings.work)."""
        powers = joint_powers(t, foot, velocity, forces.acceleration, trans, p, self.paper_inertia)
        joints = ("hip", "knee", "ankle")
        net = {j: simpson(getattr(powers, j), h) for j in joints}
        absolute = {j: simpson(torch.abs(getattr(powers, j)), h) for j in joints}
        positive = sum(simpson(torch.clamp(getattr(powers, j), min=0.0), h) for j in joints)
        demand = torch.abs(powers.hip) + torch.abs(powers.knee) + torch.abs(powers.ankle)
        distance = summaries["distance"]
        if self.work_reading == "net":
            # Literal reading: mean net force (T + D) over the stroke times distance, and the
            # signed Eq. 10 work.
            net_impulse = summaries["impulse_total"] + summaries["impulse_body_drag"]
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
            **{f"joint_work_{j}": absolute[j] for j in joints},
            "joint_work_internal": simpson(powers.internal, h),
            "joint_work_external": simpson(powers.external, h),
            "joint_work_hydrodynamic": simpson(powers.hydrodynamic, h),
            "leg_extension_max": powers.extension.max(0).values,
            "joint_work_net": net["hip"] + net["knee"] + net["ankle"],
            **{f"joint_work_net_{j}": net[j] for j in joints},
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
