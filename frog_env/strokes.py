"""Strokes in, results out: the validation of `simulate`'s inputs and `StrokeResult`, the
named result (re-exported by `frog_env.model`)."""

from __future__ import annotations

import math
import operator
import reprlib
from collections.abc import Mapping

import numpy as np

from .config import ConfigError, Readings, checked_values
from .kernel import fields
from .kernel.dynamics import STROKE_FIELDS, Parameters
from .kernel.fields import SUMMARY_FIELDS
from .physics import kinematics
from .physics.hydrodynamics import thrust_parts
from .physics.leg import LegParameters, cylinder_inertia

_TINY = float(np.finfo(float).tiny)
_NO_PARAMS: dict = {}  # a result's parameters given per stroke, where none are (never written)
WORK_FIELDS = fields.WORK_SUMMARIES
# Time series (batch shape + (steps + 1,)): the kernel's channels and sums of them.
SERIES_FIELDS = {
    **fields.CHANNEL_FIELDS,
    "thrust": ("N", "total thrust of both feet, T = T_drag + T_amass = T_trans + T_rot"),
    "thrust_drag": ("N", "drag thrust, Eq. 1, both feet"),
    "thrust_added_mass": ("N", "added-mass thrust, Eq. 2"),
    "thrust_translational": ("N", "translational drag + dv_n/dt added mass"),
    "thrust_rotational": ("N", "rotational drag + omega added-mass terms"),
}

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


class StrokeResult:
    """Result of `FrogModel.simulate`, with named fields (like scipy's OdeResult).

    Fields, read as attributes or items: the inputs `trans`, `rot`, `phase`, `v0` broadcast
    to the batch shape `shape`; the sample times `t` (steps + 1,), or batch shape + (steps
    + 1,) where the strokes' durations differ; every entry of `SUMMARY_FIELDS` (batch
    shape); unless simulated with ``series=False``, every entry of `SERIES_FIELDS` (batch
    shape + time axis); and the physical parameters given per stroke (`simulate(...,
    params=...)`), by key, as items (`res["foot.length"]`, batch shape).
    """

    INPUTS = ("trans", "rot", "phase", "v0")

    def __init__(
        self,
        inputs: np.ndarray,
        summary: np.ndarray,
        t: np.ndarray,
        shape: tuple,
        series: dict[str, np.ndarray] | None,
        with_work: bool,
        params: dict[str, np.ndarray] | None = None,
    ):
        self._inputs, self._summary = inputs, summary  # (4, n) and (n, len(SUMMARY_FIELDS))
        self.t, self.shape, self._series = t, shape, series or {}
        self.with_work = with_work
        self._params = _NO_PARAMS if params is None else params  # key -> (n,)

    def __getattr__(self, name):
        if name in WORK_FIELDS and not self.with_work:
            raise AttributeError(f"{name} is computed only by simulate(..., work=True)")
        if name in _SUMMARY_INDEX:
            return self._summary[:, _SUMMARY_INDEX[name]].reshape(self.shape)
        if name in _INPUT_INDEX:
            return self._inputs[_INPUT_INDEX[name]].reshape(self.shape)
        if name in self._series:
            return self._series[name]
        if name in self._params:
            return self._params[name].reshape(self.shape)
        raise AttributeError(f"StrokeResult has no field {name!r}")

    def __getitem__(self, name):
        return getattr(self, name)

    def __repr__(self) -> str:
        """How many strokes, their inputs and headline results (a value, or the range over
        the batch), and which fields it holds."""

        def shown(values) -> str:
            low, high = float(np.min(values)), float(np.max(values))
            return f"{low:.4g}" if low == high else f"{low:.4g}..{high:.4g}"

        n = self._inputs.shape[1]
        inputs = ", ".join(f"{name}={shown(self._inputs[j])}" for j, name in enumerate(self.INPUTS))
        headline = ["peak_velocity", "glide_velocity"] + ["efficiency"] * self.with_work
        units = {
            n: "" if SUMMARY_FIELDS[n][0] == "1" else f" {SUMMARY_FIELDS[n][0]}" for n in headline
        }
        results = ", ".join(
            f"{name}={shown(self._summary[:, _SUMMARY_INDEX[name]])}{units[name]}"
            for name in headline
        )
        series = (
            f"{len(self._series)} series of {len(self.t)} samples"
            if self._series
            else "no series (series=False)"
        )
        work = "" if self.with_work else " (work=False: no work fields)"
        return (
            f"StrokeResult({n} stroke{'s' * (n != 1)}, shape {self.shape}; {inputs}; {results}; "
            f"{len(self._summary_names())} summaries{work}, {series})"
        )

    def _summary_names(self):
        return _ALL_SUMMARIES if self.with_work else _SUMMARIES_WITHOUT_WORK

    def keys(self) -> list[str]:
        return ["t", *self.INPUTS, *self._params, *self._summary_names(), *self._series]

    def columns(self) -> dict[str, np.ndarray]:
        """Inputs, the parameters given per stroke and summaries as flat (n,) arrays over the
        batch, by name (no copies)."""
        out = dict(zip(self.INPUTS, self._inputs, strict=True))
        out.update(self._params)
        out.update((name, self._summary[:, _SUMMARY_INDEX[name]]) for name in self._summary_names())
        return out

    def summary(self, index=()) -> dict[str, float]:
        """Inputs, the parameters given per stroke and summaries of one stroke (index into
        the batch shape) as plain floats."""
        if self.shape:
            index = index if isinstance(index, tuple) else (index,)
            flat = int(np.ravel_multi_index(index, self.shape))
        else:
            flat = 0
        row = self._summary[flat].tolist()
        if self.with_work:
            out = dict(zip(_ALL_KEYS, self._inputs[:, flat].tolist() + row, strict=True))
            if not self._params:
                return out
        else:
            values = (*self._inputs[:, flat].tolist(), *_WITHOUT_WORK(row))
            out = dict(zip(_KEYS_WITHOUT_WORK, values, strict=True))
        if not self._params:
            return out
        inputs = {name: out[name] for name in self.INPUTS}  # first, then the given keys
        return {**inputs, **{key: float(c[flat]) for key, c in self._params.items()}, **out}


_SUMMARY_INDEX = fields.SUMMARY._asdict()
_ALL_KEYS = (*StrokeResult.INPUTS, *fields.SUMMARIES)
_ALL_SUMMARIES = tuple(SUMMARY_FIELDS)
_SUMMARIES_WITHOUT_WORK = tuple(n for n in SUMMARY_FIELDS if n not in WORK_FIELDS)
_WITHOUT_WORK = operator.itemgetter(
    *(_SUMMARY_INDEX[n] for n in fields.SUMMARIES if n not in WORK_FIELDS)
)
_KEYS_WITHOUT_WORK = (*StrokeResult.INPUTS, *(n for n in fields.SUMMARIES if n not in WORK_FIELDS))
_INPUT_INDEX = {name: j for j, name in enumerate(StrokeResult.INPUTS)}


def _real_array(name: str, value) -> np.ndarray:
    """`value` as a float array, or a one-line error naming `name`: numbers only (no bools,
    strings, dates or objects such as ints too large for a float), none subnormal."""
    array = None if isinstance(value, (bool, np.bool_)) else np.asarray(value)
    if array is None or array.dtype.kind not in "iuf":
        raise ValueError(
            f"{name} must be a real number or an array of real numbers (got {reprlib.repr(value)})"
        )
    array = array.astype(float)
    subnormal = (array != 0.0) & (np.abs(array) < np.finfo(float).tiny)
    if subnormal.any():
        raise ValueError(
            f"{name} must be 0 or at least {np.finfo(float).tiny:.3g} in magnitude "
            f"(got the subnormal {float(array[subnormal][0])!r})"
        )
    return array


def stroke_inputs(trans, rot, phase, v0) -> tuple[np.ndarray, tuple]:
    """The inputs as one (4, n) float array and their broadcast shape, validated (the
    operating range is the model's own check, `FrogModel.operating_range`)."""
    values = (trans, rot, phase, v0)
    if all(type(x) is float for x in values):  # one stroke: the env's hot path
        if (
            all(math.isfinite(x) and (x == 0.0 or abs(x) >= _TINY) for x in values)
            and abs(phase) <= 1.0
        ):
            return np.array(values).reshape(4, 1), ()
    arrays = [
        _real_array(name, value) for name, value in zip(StrokeResult.INPUTS, values, strict=True)
    ]
    if len({a.shape for a in arrays}) == 1:
        shape, stacked = arrays[0].shape, np.array([a.ravel() for a in arrays]).reshape(4, -1)
    else:
        try:
            broadcast = np.broadcast_arrays(*arrays)
        except ValueError:
            shapes = ", ".join(
                f"{n}{a.shape}" for n, a in zip(StrokeResult.INPUTS, arrays, strict=True)
            )
            raise ValueError(f"stroke inputs do not broadcast together: {shapes}") from None
        shape, stacked = broadcast[0].shape, np.stack([a.ravel() for a in broadcast])
    finite = np.isfinite(stacked)
    if not finite.all():
        row = int(np.argmin(finite.all(axis=1)))
        bad = stacked[row][~finite[row]][0]
        raise ValueError(f"{StrokeResult.INPUTS[row]} must be finite (got {bad})")
    if np.abs(stacked[2]).max(initial=0.0) > 1.0:
        bad = stacked[2][np.abs(stacked[2]) > 1.0][0]
        raise ValueError(f"phase is a fraction of the stroke and must lie in [-1, 1] (got {bad})")
    return stacked, shape


def derived_series(ch: dict) -> dict:
    """The kernel's channels with the thrust sums of `SERIES_FIELDS` added."""
    dt, dr = ch["thrust_drag_translational"], ch["thrust_drag_rotational"]
    at, ar = ch["thrust_added_mass_translational"], ch["thrust_added_mass_rotational"]
    out = dict(ch)
    names = (
        "thrust",
        "thrust_drag",
        "thrust_added_mass",
        "thrust_translational",
        "thrust_rotational",
    )
    out.update(zip(names, thrust_parts(dt, dr, at, ar), strict=True))
    return out


def kernel_parameters(values: Mapping, readings: Readings) -> Parameters:
    """The kernel's `Parameters` of physical values (key -> a float, or arrays that
    broadcast) under `readings`: the widths Eq. 1-2 take (`readings.widths`) and the
    readings' switches."""
    width = 2.0 if readings.widths == "full" else 1.0  # the widths Eq. 1-2 are given
    return Parameters(
        density=values["fluid.density"],
        body_mass=values["body.mass"],
        frontal_area=values["body.frontal_area"],
        body_drag_coefficient=values["body.drag_coefficient"],
        body_added_mass_coefficient=values["body.added_mass_coefficient"],
        base_half_width=width * values["foot.base_half_width"],
        tip_half_width=width * values["foot.tip_half_width"],
        foot_length=values["foot.length"],
        foot_drag_coefficient=values["foot.drag_coefficient"],
        duration=values["stroke.duration"],
        lateral_ratio=values["stroke.lateral_ratio"],
        drag_feet=2.0 if readings.eq1_feet == "per_foot" else 1.0,
        rotational_added_mass=2.0 if readings.rotational_added_mass == "strip" else 1.0,
        body_reference=readings.velocity_reference == "body",
        absolute_work=readings.work == "absolute",
    )


def reach_speed(values: Mapping) -> float:
    """The foot speed V_t above which the ankle's path leaves the leg's reach, of a model's
    own physical values. The ankle moves on a straight line from its start (f, l) relative to
    the hip, (f - d, l + lambda d) after a travel d, whose distance from the hip is convex in
    d: it reaches thigh + shank R at the one positive root of (f - d)^2 + (l + lambda d)^2 =
    R^2, and the travel is proportional to V_t (§2.3). 0 where the start is out of reach."""
    f, lateral = values["leg.ankle_start_forward"], values["leg.ankle_start_lateral"]
    ratio, reach = (
        values["stroke.lateral_ratio"],
        values["leg.thigh_length"] + values["leg.shank_length"],
    )
    a, half_b, c = (
        1.0 + ratio * ratio,
        ratio * lateral - f,
        f * f + lateral * lateral - reach * reach,
    )
    if c >= 0.0:
        return 0.0
    travel = (-half_b + math.sqrt(half_b * half_b - a * c)) / a
    return travel / kinematics.foot_travel(kinematics.TANH_HALF_PI, values["stroke.duration"], 1.0)


def leg_parameters(values: Mapping, segment_inertia: str) -> LegParameters:
    """The kernel's `LegParameters` of physical values (floats or broadcasting arrays): the
    segments' inertias from their masses and sizes (`leg.segment_inertia`), the foot's
    centre of mass and inertia from its shape (a uniform trapezoidal plate about the ankle,
    in its own plane)."""
    paper = segment_inertia == "paper"
    a, b, c = values["foot.base_half_width"], values["foot.tip_half_width"], values["foot.length"]
    area, first, second = c * (a + b) / 2.0, c * c * (a + 2 * b) / 6.0, c**3 * (a + 3 * b) / 12.0
    foot_com = first / area
    thigh = (values["leg.thigh_mass"], values["leg.thigh_length"], values["leg.thigh_radius"])
    shank = (values["leg.shank_mass"], values["leg.shank_length"], values["leg.shank_radius"])
    return LegParameters(
        thigh_mass=thigh[0],
        shank_mass=shank[0],
        foot_mass=values["leg.foot_mass"],
        thigh_inertia=cylinder_inertia(*thigh, paper),
        shank_inertia=cylinder_inertia(*shank, paper),
        foot_inertia=values["leg.foot_mass"] * (second / area - foot_com**2),
        thigh_length=thigh[1],
        shank_length=shank[1],
        foot_com=foot_com,
        thigh_radius=thigh[2],
        shank_radius=shank[2],
        segment_drag_coefficient=values["leg.segment_drag_coefficient"],
        ankle_start_forward=values["leg.ankle_start_forward"],
        ankle_start_lateral=values["leg.ankle_start_lateral"],
    )


def _rows(record, n: int) -> np.ndarray:
    """The fields of `record` (floats or (n,) arrays) as the rows of a (fields, n) table."""
    table = np.empty((len(record), n))
    for row, value in zip(table, record, strict=True):
        row[:] = value
    return table


def index_text(flat: int, shape: tuple) -> str:
    """Stroke `flat` of a batch of `shape` as an index, `[3]` or `[1, 2]` ('' for one)."""
    index = np.unravel_index(flat, shape) if shape else ()
    return f"[{', '.join(str(int(i)) for i in index)}]" if index else ""


class StrokeParameters:
    """The physical parameters of each stroke of a batch, validated, and the kernel's
    tables of them (made by `FrogModel.stroke_parameters`; `simulate_batch` takes them).

    `given`: the keys given, each a float array that broadcasts to the batch `shape`;
    `value(key)`: a key's value, given or the model's; `shared`: whether every stroke has the
    same (the kernel then takes them as the model's own, `p_values` and `lp_values`, and no
    tables); `len()`: the strokes. Index it (`params[indices]`) for a subset of a 1-D batch.
    """

    def __init__(self, given: Mapping, shape: tuple, model_values: Mapping, readings, inertia):
        self.given, self.shape, self._model_values = dict(given), shape, model_values
        self._readings, self._inertia = readings, inertia
        self.shared = all(v.size == 1 for v in self.given.values())
        n = math.prod(shape)
        if self.shared:  # one set of values: the kernel's shared case
            values = {**model_values, **{k: float(v.ravel()[0]) for k, v in self.given.items()}}
        else:
            values = {**model_values, **{k: _flat(v, shape) for k, v in self.given.items()}}
        p = kernel_parameters(values, readings)
        lp = leg_parameters(values, inertia)
        self._values = values
        if self.shared:
            self.p_values, self.lp_values = tuple(p), tuple(lp)
            self.table = self.leg_table = None
        else:
            self.p_values = tuple(kernel_parameters(model_values, readings))
            self.lp_values = tuple(leg_parameters(model_values, inertia))
            self.table, self.leg_table = _rows(p[: len(STROKE_FIELDS)], n), _rows(lp, n)

    @property
    def kernel_arguments(self) -> tuple:
        """(p_values, lp_values, table, leg_table) as `integrate_strokes` takes them."""
        return self.p_values, self.lp_values, self.table, self.leg_table

    def __len__(self) -> int:
        return math.prod(self.shape)

    def value(self, key: str):
        """`key`'s value: a float if every stroke has it, else an (n,) array over the batch."""
        return self._values[key]

    def columns(self) -> dict[str, np.ndarray]:
        """The given keys as flat (n,) arrays over the batch."""
        return {key: _flat(v, self.shape) for key, v in self.given.items()}

    def reshaped(self, shape: tuple) -> StrokeParameters:
        """These shared parameters for a batch of `shape`."""
        if not self.shared:
            raise ValueError("only parameters every stroke shares serve a batch of another shape")
        other = object.__new__(StrokeParameters)
        other.__dict__.update(self.__dict__)
        other.shape = tuple(shape)
        return other

    def __getitem__(self, index) -> StrokeParameters:
        """The parameters of the strokes `index` (an index array, a mask or a slice) of a
        1-D batch."""
        if isinstance(index, slice) and index == slice(None):
            return self
        if len(self.shape) != 1:
            raise ValueError(f"only a 1-D batch is indexed (this one has shape {self.shape})")
        picked = np.arange(self.shape[0])[index]
        subset = object.__new__(StrokeParameters)
        subset.__dict__.update(self.__dict__)
        subset.shape = picked.shape
        subset.given = {k: _flat(v, self.shape)[picked] for k, v in self.given.items()}
        subset._values = {
            k: v[picked] if isinstance(v, np.ndarray) else v for k, v in self._values.items()
        }
        if not self.shared:  # fancy indexing copies: C-contiguous, as the kernel reads
            subset.table, subset.leg_table = self.table[:, picked], self.leg_table[:, picked]
        return subset


def _flat(value: np.ndarray, shape: tuple) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(value, shape).ravel())


def parameter_arrays(params: Mapping) -> dict[str, np.ndarray]:
    """`params` (physical key -> number or array), each checked (`config.checked_values`)."""
    if not isinstance(params, Mapping):
        raise ConfigError(
            f"params must be a mapping of physical keys to values (got {reprlib.repr(params)})"
        )
    return {str(key): checked_values(str(key), value) for key, value in params.items()}


def broadcast_shape(shapes: dict[str, tuple], what: str, target: tuple | None = None) -> tuple:
    """The shape `shapes` broadcast to (to `target` where given), or a one-line error."""
    try:
        shape = np.broadcast_shapes(*shapes.values())
        if target is not None and np.broadcast_shapes(shape, target) != target:
            raise ValueError
    except ValueError:
        listed = ", ".join(f"{name}{shape}" for name, shape in shapes.items())
        raise ValueError(f"{what} do not broadcast together: {listed}") from None
    return shape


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
