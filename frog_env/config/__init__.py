"""Typed model configuration, loaded from YAML and validated.

`load_config(source)` merges a user's file or mapping (any subset of keys) over the shipped
defaults in `configs/xenopus.yaml`. Unknown keys and invalid values raise `ConfigError`,
whose message names the key and the value, e.g. ``foot.length must be > 0 (got -0.03)``.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .yaml_files import ConfigError, file_name, read_yaml, shown


def _positive(x: float) -> bool:
    return x > 0


def _non_negative(x: float) -> bool:
    return x >= 0


def _finite(x: float) -> bool:
    return True  # finiteness is checked for every number


_RULE_TEXT = {_positive: "> 0", _non_negative: ">= 0", _finite: "finite"}
# Every number of a frog's model (SI units) lies far inside this window; beyond it a
# quotient of them (a step of a stroke 5e-324 s long) is no longer a float.
MAGNITUDE = (1e-30, 1e30)


def _number(rule, doc: str, kind: type = float):
    return field(metadata={"rule": rule, "doc": doc, "kind": kind})


def _choice(choices: tuple[str, ...], doc: str):
    return field(metadata={"choices": choices, "doc": doc})


@dataclass(frozen=True)
class Section:
    """Validates every field against the rule in its metadata."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value, where = getattr(self, f.name), f"{self._name}.{f.name}"
            if "choices" in f.metadata:
                if value not in f.metadata["choices"]:
                    raise ConfigError(
                        f"{where} must be one of {', '.join(f.metadata['choices'])} "
                        f"(got {shown(value)})"
                    )
                continue
            rule, kind = f.metadata["rule"], f.metadata["kind"]
            # numpy scalars are numbers.Real too; bool and numpy's bool_ are not numbers here.
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ConfigError(f"{where} must be a number (got {shown(value)})")
            try:
                finite = math.isfinite(value)
            except OverflowError:  # an int beyond float's range
                finite = False
            if not finite:
                raise ConfigError(f"{where} must be finite (got {shown(value)})")
            if kind is int and value != int(value):
                raise ConfigError(f"{where} must be an integer (got {shown(value)})")
            if not rule(value):
                raise ConfigError(f"{where} must be {_RULE_TEXT[rule]} (got {shown(value)})")
            if value != 0 and not MAGNITUDE[0] <= abs(value) <= MAGNITUDE[1]:
                zero = "" if rule is _positive else ", or 0"
                raise ConfigError(
                    f"{where} must lie within [{MAGNITUDE[0]:g}, {MAGNITUDE[1]:g}] in "
                    f"magnitude{zero} (got {shown(value)})"
                )
            object.__setattr__(self, f.name, kind(value))


@dataclass(frozen=True)
class Fluid(Section):
    _name = "fluid"
    density: float = _number(_positive, "rho, kg/m^3")


@dataclass(frozen=True)
class Body(Section):
    _name = "body"
    mass: float = _number(_positive, "m, kg")
    length: float = _number(_positive, "snout-vent length, m (drawing and body lengths/s)")
    frontal_area: float = _number(_positive, "A, m^2")
    drag_coefficient: float = _number(_non_negative, "C_D,body")
    added_mass_coefficient: float = _number(_non_negative, "C_amass")


@dataclass(frozen=True)
class Foot(Section):
    _name = "foot"
    base_half_width: float = _number(_positive, "a, m (half-width at the ankle)")
    tip_half_width: float = _number(_non_negative, "b, m (half-width at the tip)")
    length: float = _number(_positive, "c, m")
    drag_coefficient: float = _number(_non_negative, "C_D of the foot")


@dataclass(frozen=True)
class Stroke(Section):
    _name = "stroke"
    duration: float = _number(_positive, "t_ps, s")
    max_translational_velocity: float = _number(_positive, "V_t,max, m/s")
    max_rotational_velocity: float = _number(_positive, "W_r,max, rad/s")
    lateral_ratio: float = _number(_non_negative, "lambda = v_l / v_t")


@dataclass(frozen=True)
class Leg(Section):
    """One hind leg (both are mirror images): thigh and shank cylinders, the foot's mass,
    and where the leg sits and starts (docs/model.md §5). Positions are in the body frame, x
    forward, y lateral (outward), relative to the hip unless named otherwise."""

    _name = "leg"
    thigh_length: float = _number(_positive, "m")
    thigh_radius: float = _number(_positive, "m")
    thigh_mass: float = _number(_non_negative, "kg")
    shank_length: float = _number(_positive, "m")
    shank_radius: float = _number(_positive, "m")
    shank_mass: float = _number(_non_negative, "kg")
    foot_mass: float = _number(_non_negative, "kg")
    hip_lateral_offset: float = _number(_non_negative, "m, hip joint from the body midline")
    ankle_start_forward: float = _number(_finite, "m, ankle ahead of the hip at t = 0")
    ankle_start_lateral: float = _number(_finite, "m, ankle outward of the hip at t = 0")
    segment_drag_coefficient: float = _number(_non_negative, "C_D of a cylinder in cross-flow")
    segment_inertia: str = _choice(("textbook", "paper"), "cylinder inertia about its centre")


@dataclass(frozen=True)
class Readings(Section):
    """Readings of the paper where it is open (docs/model.md); the defaults are its
    decisions, the alternatives are what calibration compares them with."""

    _name = "readings"
    velocity_reference: str = _choice(
        ("com", "body"), "velocity reported: whole-frog COM or a point on the body"
    )
    eq1_feet: str = _choice(
        ("per_foot", "both_feet"), "Eq. 1 is per foot (x2) or already counts both"
    )
    widths: str = _choice(
        ("half", "full"), "foot.*_half_width enter Eq. 1-2 as half or as full widths"
    )
    rotational_added_mass: str = _choice(
        ("paper", "strip"),
        "Eq. 2's m61 as printed, rho (pi/2) sin I1, or by strip theory, rho pi sin I1 "
        "(docs/model.md §3.2)",
    )
    work: str = _choice(
        ("absolute", "net"),
        "COM work, joint work and efficiency (docs/model.md §5.5): absolute = distance x mean "
        "|net force| over the sum of int |M omega| dt at every joint; net = distance x mean net "
        "force over the signed Eq. 10 work",
    )


# Above this the series of one stroke alone take tens of MB, for no gain in accuracy:
# RK4 has converged to round-off long before (benchmarks/convergence.py).
MAX_STEPS = 100_000


def _even_steps(n: float) -> bool:
    return 4 <= n <= MAX_STEPS and n % 2 == 0


_RULE_TEXT[_even_steps] = f"an even integer in [4, {MAX_STEPS}]"


@dataclass(frozen=True)
class Numerics(Section):
    _name = "numerics"
    steps: int = _number(_even_steps, "RK4 steps per power stroke", kind=int)


@dataclass(frozen=True)
class Config:
    """The whole model configuration; each section is a frozen, validated dataclass."""

    fluid: Fluid
    body: Body
    foot: Foot
    stroke: Stroke
    leg: Leg
    readings: Readings
    numerics: Numerics

    def to_dict(self) -> dict[str, dict[str, float]]:
        return dataclasses.asdict(self)


_SECTION_TYPES = {
    "fluid": Fluid,
    "body": Body,
    "foot": Foot,
    "stroke": Stroke,
    "leg": Leg,
    "readings": Readings,
    "numerics": Numerics,
}


# The sections whose numbers are physical: a batch of strokes may give each stroke its own
# (`FrogModel.simulate(..., params=...)`). Readings and numerics hold for a whole model.
PHYSICAL_SECTIONS = ("fluid", "body", "foot", "stroke", "leg")


@functools.cache
def physical_keys() -> dict[str, dataclasses.Field]:
    """Every physical key ("foot.length": the numbers of `PHYSICAL_SECTIONS`), with its
    field, whose metadata hold its rule and meaning."""
    return {
        f"{name}.{f.name}": f
        for name in PHYSICAL_SECTIONS
        for f in dataclasses.fields(_SECTION_TYPES[name])
        if "rule" in f.metadata
    }


def physical_values(config: Config) -> dict[str, float]:
    """The value of every physical key in `config`."""
    return {
        key: getattr(getattr(config, key.partition(".")[0]), key.partition(".")[2])
        for key in physical_keys()
    }


def _at(index: tuple) -> str:
    return f"[{', '.join(str(int(i)) for i in index)}]" if index else ""


def checked_values(key: str, values: Any) -> np.ndarray:
    """`values` of the physical key `key`, a number or an array of them, as a float array,
    each checked against the key's rule as a config value is: a `ConfigError` naming the key
    and the index of the first that breaks it, e.g. ``foot.length[3] must be > 0 (got
    -0.01)``."""
    known = physical_keys()
    if key not in known:
        section = key.partition(".")[0]
        if key in _per_model_keys():
            raise ConfigError(
                f"{key} holds for a whole model, not per stroke: make a model with it "
                f"(load_model({{{section!r}: ...}}) or model.with_overrides)"
            )
        raise ConfigError(
            f"unknown physical key {key!r} (the numbers of the "
            f"{', '.join(PHYSICAL_SECTIONS)} sections: {', '.join(known)})"
        )
    array = None if isinstance(values, (bool, np.bool_)) else np.asarray(values)
    if array is None or array.dtype.kind not in "iuf":
        raise ConfigError(f"{key} must be a number or an array of numbers (got {shown(values)})")
    array = array.astype(float)
    rule = known[key].metadata["rule"]
    for test, text in ((np.isfinite, "finite"), (rule, _RULE_TEXT[rule])):
        bad = ~np.broadcast_to(np.asarray(test(array), dtype=bool), array.shape)
        if bad.any():
            index = np.unravel_index(int(np.argmax(bad)), array.shape)
            raise ConfigError(f"{key}{_at(index)} must be {text} (got {float(array[index])!r})")
    return array


@functools.cache
def _per_model_keys() -> frozenset[str]:
    return frozenset(
        f"{section.name}.{f.name}"
        for section in dataclasses.fields(Config)
        for f in dataclasses.fields(_SECTION_TYPES[section.name])
    ) - set(physical_keys())


def default_config_path() -> Path:
    return Path(str(resources.files("frog_env") / "configs" / "xenopus.yaml"))


def shipped_configs() -> dict[str, Path]:
    """The YAML files shipped in the package (`frog_env/configs`), by name without `.yaml`."""
    folder = Path(str(resources.files("frog_env") / "configs"))
    return {p.stem: p for p in sorted(folder.glob("*.yaml"))}


def config_path(name: str | Path) -> Path:
    """`name` as a path if that file exists, else the shipped config of that name (`ppo_sprint`
    or `ppo_sprint.yaml`), so that a shipped name works from any folder."""
    path = Path(name)
    if path.exists() or len(path.parts) != 1:
        return path
    return shipped_configs().get(path.name.removesuffix(".yaml"), path)


def _read_yaml(path: Path) -> Mapping[str, Any]:
    data = read_yaml(path)
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{file_name(path)}: must hold a mapping of sections (got a {type(data).__name__})"
        )
    return data


def _merge(base: dict, override: Mapping, prefix: str = "") -> dict:
    merged = copy.deepcopy(base)
    for key, value in override.items():
        where = f"{prefix}{key}"
        if key not in base:
            known = ", ".join(sorted(base))
            raise ConfigError(f"unknown config key {shown(where)} (known here: {known})")
        if isinstance(base[key], dict):
            if not isinstance(value, Mapping):
                raise ConfigError(f"{where} must be a mapping of keys (got {shown(value)})")
            merged[key] = _merge(base[key], value, prefix=f"{where}.")
        else:
            merged[key] = value
    return merged


def load_config(
    source: str | Path | Mapping[str, Any] | Config | None = None, base: Config | None = None
) -> Config:
    """`base` (default: `configs/xenopus.yaml`) overridden by `source` (a YAML path or a
    mapping)."""
    if isinstance(source, Config):
        return source
    base = base if base is not None else shipped_defaults()
    if source is None:
        return base
    data = base.to_dict()
    if isinstance(source, Mapping):
        return _validated(_merge(data, source))
    try:
        return _validated(_merge(data, _read_yaml(Path(source))))
    except ConfigError as exc:
        message, name = str(exc), file_name(source)
        raise ConfigError(message if message.startswith(name) else f"{name}: {message}") from None


@functools.cache
def shipped_defaults() -> Config:
    """`configs/xenopus.yaml`, read once a process: every `gym.make` starts from it, and
    forked workers (AsyncVectorEnv) inherit it from the parent instead of parsing it again."""
    return _validated(dict(_read_yaml(default_config_path())))


def _validated(data: dict) -> Config:
    return Config(**{name: _SECTION_TYPES[name](**values) for name, values in data.items()})


def key_reference() -> str:
    """Every config key as a Markdown table (key, default, allowed values, meaning), made from
    the sections' own metadata and the shipped defaults: docs/configuration.md is this text
    (`frogswim configs --keys`; tests/test_config.py keeps the two equal)."""
    defaults = load_config()
    lines = [
        "# Configuration keys",
        "",
        "Generated by `frogswim configs --keys` from the config's own field documentation;",
        "defaults are those of `configs/xenopus.yaml`, whose comments give each one's source.",
        "The numbers of the fluid, body, foot, stroke and leg sections may also differ from",
        'stroke to stroke of one batch: `model.simulate(..., params={"foot.length": lengths})`',
        "(docs/numerics.md §10); the readings and numerics hold for a whole model.",
        "",
        "| key | default | allowed | meaning |",
        "| --- | --- | --- | --- |",
    ]
    for section in dataclasses.fields(Config):
        values = getattr(defaults, section.name)
        for f in dataclasses.fields(values):
            if "choices" in f.metadata:
                allowed = " \\| ".join(f.metadata["choices"])
            else:
                allowed = _RULE_TEXT[f.metadata["rule"]]
            default = getattr(values, f.name)
            default = default if isinstance(default, str) else f"{default:g}"
            lines.append(
                f"| `{section.name}.{f.name}` | `{default}` | {allowed} | {f.metadata['doc']} |"
            )
    return "\n".join(lines) + "\n"
