"""`configs/calibration.yaml` as a typed record, checked on load: the box of the fitted
morphology and its reasons, the wider box of the bound, the readings fitted side by side
(each a config override, with extra free parameters of its own) and the shipped fit
(docs/calibration.md). Every error is one line naming the file and the key."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config import ConfigError, load_config, read_yaml, shipped_configs

OBJECTIVES = ("least_squares", "minimax")
TARGET_SETS = ("paper", "all")  # docs/model.md §7's seven, or every published number
SECTIONS = ("shipped", "parameters", "bound_parameters", "readings")


@dataclass(frozen=True)
class Bound:
    """A fitted config key's plausible range and the reason for it."""

    key: str
    low: float
    high: float
    reason: str

    @property
    def bounds(self) -> tuple[float, float]:
        return (self.low, self.high)


@dataclass(frozen=True)
class Reading:
    """A reading of the paper fitted side by side: config overrides and the extra parameters
    it frees (`<name>_parameters` in the file)."""

    name: str
    overrides: dict[str, Any]
    parameters: dict[str, Bound] = field(default_factory=dict)


@dataclass(frozen=True)
class Shipped:
    """The fit `configs/xenopus.yaml` holds: its targets, objective and reading, why, and
    the cross-validation score that chose it."""

    targets: str
    objective: str
    reading: str
    reason: str
    score: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class CalibrationSpec:
    path: str
    shipped: Shipped
    parameters: dict[str, Bound]
    bound_parameters: dict[str, Bound]
    readings: dict[str, Reading]

    def bounds(self, reading: str = "decisions", bound: bool = False) -> dict[str, tuple]:
        """key -> (low, high) of the box a fit under `reading` frees (`bound`: the wider
        box of the bound as well)."""
        out = {k: b.bounds for k, b in self.parameters.items()}
        out |= {k: b.bounds for k, b in self.readings[reading].parameters.items()}
        if bound:
            out |= {k: b.bounds for k, b in self.bound_parameters.items()}
        return out

    def reasons(self) -> dict[str, Bound]:
        """Every bounded key of the file, for reports."""
        out = dict(self.parameters) | dict(self.bound_parameters)
        for reading in self.readings.values():
            out |= reading.parameters
        return out


def _bounds(group: str, entries, where: str, defaults) -> dict[str, Bound]:
    if not isinstance(entries, dict) or not entries:
        raise ConfigError(f"{where}: {group} must be a non-empty mapping (got {entries!r})")
    out = {}
    for key, entry in entries.items():
        at = f"{where}: {group}.{key}"
        section, _, name = str(key).partition(".")
        if not hasattr(getattr(defaults, section, None), name):
            raise ConfigError(f"{at}: not a config key (section.name)")
        bounds = entry.get("bounds") if isinstance(entry, dict) else None
        if (
            not isinstance(bounds, list)
            or len(bounds) != 2
            or not all(
                isinstance(b, (int, float)) and not isinstance(b, bool) and math.isfinite(b)
                for b in bounds
            )
            or bounds[0] >= bounds[1]
        ):
            raise ConfigError(f"{at}.bounds must be [low, high] with low < high (got {bounds!r})")
        reason = entry.get("reason", "")
        if not isinstance(reason, str):
            raise ConfigError(f"{at}.reason must be text (got {reason!r})")
        out[str(key)] = Bound(
            str(key), float(bounds[0]), float(bounds[1]), " ".join(reason.split())
        )
    return out


def _shipped(entry, where: str, readings) -> Shipped:
    if not isinstance(entry, dict):
        raise ConfigError(f"{where}: shipped must be a mapping (got {entry!r})")
    values = {
        "targets": (entry.get("targets", "paper"), TARGET_SETS),
        "objective": (entry.get("objective"), OBJECTIVES),
        "reading": (entry.get("reading", "decisions"), tuple(readings)),
    }
    for key, (value, allowed) in values.items():
        if value not in allowed:
            raise ConfigError(
                f"{where}: shipped.{key} must be one of {', '.join(allowed)} (got {value!r})"
            )
    reason = entry.get("reason")
    if not isinstance(reason, str) or not reason.strip():
        raise ConfigError(f"{where}: shipped.reason must say why this fit is shipped")
    score = entry.get("score", {})
    if not isinstance(score, dict) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        for v in score.values()
    ):
        raise ConfigError(f"{where}: shipped.score must map names to numbers (got {score!r})")
    return Shipped(
        targets=values["targets"][0],
        objective=values["objective"][0],
        reading=values["reading"][0],
        reason=" ".join(reason.split()),
        score={str(k): float(v) for k, v in score.items()},
    )


def _merged(base: dict, over: dict) -> dict:
    """`over`'s config overrides over `base`'s, section by section."""
    if not isinstance(over, dict):
        return over
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in base.items()}
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = out[key] | value
        else:
            out[key] = value
    return out


def read_spec(path: str | Path | None = None) -> CalibrationSpec:
    """configs/calibration.yaml (or `path`), checked: `parameters` and `bound_parameters` (each
    key a config key with `bounds: [low, high]` and a reason), `readings` (each a valid
    config override, merged over `decisions`'; `<reading>_parameters`, if present, the
    parameters it frees as well) and `shipped`."""
    path = str(path or shipped_configs()["calibration"])
    data = read_yaml(path, "calibration spec")
    if data is None:
        raise ConfigError(f"{path}: the calibration spec is empty")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a calibration spec is a mapping (got a {type(data).__name__})")
    for section in ("parameters", "readings"):
        if not isinstance(data.get(section), dict) or not data[section]:
            raise ConfigError(
                f"{path}: {section} must be a non-empty mapping (got {data.get(section)!r})"
            )
    groups = {s for s in data if str(s).endswith("_parameters")} - {"bound_parameters"}
    unknown = set(data) - set(SECTIONS) - groups
    if unknown:
        raise ConfigError(f"{path}: unknown section {sorted(unknown)[0]!r}")
    defaults = load_config()
    parameters = _bounds("parameters", data["parameters"], path, defaults)
    bound = (
        _bounds("bound_parameters", data["bound_parameters"], path, defaults)
        if "bound_parameters" in data
        else {}
    )
    for name, own in data["readings"].items():
        try:
            load_config(own or {})
        except ConfigError as exc:
            raise ConfigError(f"{path}: readings.{name}: {exc}") from None
    if "decisions" not in data["readings"]:
        raise ConfigError(f"{path}: readings must hold decisions (docs/model.md's own)")
    decisions = data["readings"]["decisions"] or {}
    readings = {}
    for name, own in data["readings"].items():
        overrides = _merged(decisions, own or {})
        try:
            load_config(overrides)
        except ConfigError as exc:
            raise ConfigError(f"{path}: readings.{name} over decisions: {exc}") from None
        extra = f"{name}_parameters"
        freed = _bounds(extra, data[extra], path, defaults) if extra in data else {}
        readings[str(name)] = Reading(str(name), overrides, freed)
    for group in groups:
        if group.removesuffix("_parameters") not in readings:
            raise ConfigError(f"{path}: {group} names no reading of readings")
    return CalibrationSpec(
        path=path,
        shipped=_shipped(data.get("shipped"), path, readings),
        parameters=parameters,
        bound_parameters=bound,
        readings=readings,
    )
