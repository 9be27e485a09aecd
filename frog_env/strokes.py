"""Strokes in, results out: the validation of `simulate`'s inputs and `StrokeResult`, the
named result (re-exported by `frog_env.model`)."""

from __future__ import annotations

import math
import operator
import reprlib

import numpy as np

from .kernel import fields
from .kernel.fields import SUMMARY_FIELDS
from .physics.hydrodynamics import thrust_parts

_TINY = float(np.finfo(float).tiny)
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


class StrokeResult:
    """Result of `FrogModel.simulate`, with named fields (like scipy's OdeResult).

    Fields, read as attributes or items: the inputs `trans`, `rot`, `phase`, `v0` broadcast
    to the batch shape `shape`; the sample times `t` (steps + 1,); every entry of
    `SUMMARY_FIELDS` (batch shape); and, unless simulated with ``series=False``, every
    entry of `SERIES_FIELDS` (batch shape + time axis).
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
    ):
        self._inputs, self._summary = inputs, summary  # (4, n) and (n, len(SUMMARY_FIELDS))
        self.t, self.shape, self._series = t, shape, series or {}
        self.with_work = with_work

    def __getattr__(self, name):
        if name in WORK_FIELDS and not self.with_work:
            raise AttributeError(f"{name} is computed only by simulate(..., work=True)")
        if name in _SUMMARY_INDEX:
            return self._summary[:, _SUMMARY_INDEX[name]].reshape(self.shape)
        if name in _INPUT_INDEX:
            return self._inputs[_INPUT_INDEX[name]].reshape(self.shape)
        if name in self._series:
            return self._series[name]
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
        return ["t", *self.INPUTS, *self._summary_names(), *self._series]

    def columns(self) -> dict[str, np.ndarray]:
        """Inputs and summaries as flat (n,) arrays over the batch, by name (no copies)."""
        out = dict(zip(self.INPUTS, self._inputs, strict=True))
        out.update((name, self._summary[:, _SUMMARY_INDEX[name]]) for name in self._summary_names())
        return out

    def summary(self, index=()) -> dict[str, float]:
        """Inputs and summaries of one stroke (index into the batch shape) as plain floats."""
        if self.shape:
            index = index if isinstance(index, tuple) else (index,)
            flat = int(np.ravel_multi_index(index, self.shape))
        else:
            flat = 0
        row = self._summary[flat].tolist()
        if self.with_work:
            return dict(zip(_ALL_KEYS, self._inputs[:, flat].tolist() + row, strict=True))
        values = (*self._inputs[:, flat].tolist(), *_WITHOUT_WORK(row))
        return dict(zip(_KEYS_WITHOUT_WORK, values, strict=True))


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
