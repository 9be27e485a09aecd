"""The paper's printed results, `frog_env/data/published.yaml`, as typed records checked on
load: rows T1-T7 (the calibration targets, docs/model.md §7) and V1-V14 (every other result
of its simulations), each number with its claim, unit and tolerance (docs/reproduction.md).

A number's error is measured in tolerance units, `z`: 1 is the edge of agreement, so a
number is reproduced when |z| <= 1 and a row when all its numbers are."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..config import ConfigError, read_yaml

RELATIVE_TOLERANCE = 0.15  # of the printed value
POINTS_TOLERANCE = 5.0  # percentage points
CLAIMS = ("value", "at_least", "at_most", "range")
TOLERANCES = ("relative", "points")
ROW_KEYS = {"quantity", "where", "quote", "numbers", "reproducible", "reason"}
NUMBER_KEYS = {"observable", "claim", "paper", "unit", "tolerance", "words", "repeats"}


@dataclass(frozen=True)
class PublishedNumber:
    """One printed number (or bound, or range) and how the model's value is judged."""

    row: str
    observable: str
    claim: str
    paper: float | tuple[float, float]
    unit: str
    tolerance: str
    words: str = ""
    repeats: tuple[str, ...] = ()  # the rows whose printed numbers it follows from

    @property
    def id(self) -> str:
        return f"{self.row}:{self.observable}"

    @property
    def fitted(self) -> bool:
        """Whether a calibration fits it: a number that repeats others (T2's 45 % is its
        0.54 m/s over T1's 1.2 m/s) is judged but not fitted, or it would count them twice."""
        return not self.repeats

    def scale(self, end: float | None = None) -> float:
        """One tolerance unit, in the number's unit: 15 % of the printed value (of `end` for
        a range) or 5 points."""
        if self.tolerance == "points":
            return POINTS_TOLERANCE
        return RELATIVE_TOLERANCE * abs(self.paper if end is None else end)

    def z(self, model: float) -> float:
        """The model's distance from the claim in tolerance units (signed: + above it);
        0 inside a bound or a range. NaN (no model value) gives NaN."""
        if self.claim == "range":
            low, high = self.paper
            if model > high:
                return (model - high) / self.scale(high)
            if model < low:
                return (model - low) / self.scale(low)
            return 0.0 if model == model else math.nan
        distance = model - self.paper
        if self.claim == "at_least":
            distance = min(distance, 0.0)
        elif self.claim == "at_most":
            distance = max(distance, 0.0)
        return distance / self.scale()

    def paper_text(self) -> str:
        if self.claim == "range":
            return f"{self.paper[0]:g} to {self.paper[1]:g}"
        sign = {"at_least": ">= ", "at_most": "<= "}.get(self.claim, "")
        return f"{sign}{self.paper:g}"

    def tolerance_text(self) -> str:
        return "5 points" if self.tolerance == "points" else "15 %"


@dataclass(frozen=True)
class PublishedRow:
    """One statement of the paper: T1-T7 or V1-V14."""

    id: str
    quantity: str
    where: str
    quote: str
    numbers: tuple[PublishedNumber, ...]
    reproducible: bool = True
    reason: str = ""

    @property
    def section(self) -> str:
        return "7" if self.id.startswith("T") else "9"


def _text(entry: dict, key: str, where: str, required: bool = True) -> str:
    value = entry.get(key)
    if value is None and not required:
        return ""
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"{where}.{key} must be a non-empty string (got {value!r})")
    return " ".join(value.split())


def _number_value(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where} must be a finite number (got {value!r})")
    return float(value)


def _number(entry, row: str, where: str, observables) -> PublishedNumber:
    if not isinstance(entry, dict):
        raise ConfigError(f"{where} must be a mapping (got {entry!r})")
    unknown = set(entry) - NUMBER_KEYS
    if unknown:
        raise ConfigError(f"{where}: unknown key {sorted(unknown)[0]!r}")
    observable = _text(entry, "observable", where)
    if observables is not None and observable not in observables:
        raise ConfigError(f"{where}.observable: the model computes no {observable!r}")
    claim, tolerance = entry.get("claim"), entry.get("tolerance")
    if claim not in CLAIMS:
        raise ConfigError(f"{where}.claim must be one of {', '.join(CLAIMS)} (got {claim!r})")
    if tolerance not in TOLERANCES:
        raise ConfigError(
            f"{where}.tolerance must be one of {', '.join(TOLERANCES)} (got {tolerance!r})"
        )
    raw = entry.get("paper")
    if claim == "range":
        if not isinstance(raw, list) or len(raw) != 2:
            raise ConfigError(f"{where}.paper must be [low, high] for a range (got {raw!r})")
        paper = tuple(_number_value(v, f"{where}.paper") for v in raw)
        if not paper[0] < paper[1] or (tolerance == "relative" and 0.0 in paper):
            raise ConfigError(f"{where}.paper must be [low, high] with low < high (got {raw!r})")
    else:
        paper = _number_value(raw, f"{where}.paper")
        if tolerance == "relative" and paper == 0:
            raise ConfigError(f"{where}.paper: a relative tolerance needs a non-zero value")
    return PublishedNumber(
        row=row,
        observable=observable,
        claim=claim,
        paper=paper,
        unit=_text(entry, "unit", where),
        tolerance=tolerance,
        words=_text(entry, "words", where, required=False),
        repeats=_row_ids(entry.get("repeats", []), f"{where}.repeats"),
    )


def _row_ids(value, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{where} must be a list of row ids (got {value!r})")
    return tuple(value)


def read_published(path: str | Path, observables=None) -> tuple[PublishedRow, ...]:
    """The rows of a published-results file, each key checked (`observables`: the names the
    model computes, or None not to check them); a one-line `ConfigError` naming the file and
    the key otherwise."""
    data = read_yaml(path, "published results")
    rows = data.get("rows") if isinstance(data, dict) else None
    if not isinstance(rows, dict) or not rows:
        raise ConfigError(f"{path}: rows must be a non-empty mapping of row ids")
    out = []
    for row_id, entry in rows.items():
        where = f"{path}: rows.{row_id}"
        if not isinstance(entry, dict):
            raise ConfigError(f"{where} must be a mapping (got {entry!r})")
        unknown = set(entry) - ROW_KEYS
        if unknown:
            raise ConfigError(f"{where}: unknown key {sorted(unknown)[0]!r}")
        reproducible = entry.get("reproducible", True)
        if not isinstance(reproducible, bool):
            raise ConfigError(f"{where}.reproducible must be true or false (got {reproducible!r})")
        numbers = entry.get("numbers", [])
        if reproducible and (not isinstance(numbers, list) or not numbers):
            raise ConfigError(f"{where}.numbers must be a non-empty list")
        if not reproducible and numbers:
            raise ConfigError(f"{where}: a row that is not reproducible has no numbers")
        parsed = tuple(
            _number(n, str(row_id), f"{where}.numbers[{i}]", observables)
            for i, n in enumerate(numbers)
        )
        if len({n.observable for n in parsed}) != len(parsed):
            raise ConfigError(f"{where}.numbers: an observable is listed twice")
        for i, n in enumerate(parsed):
            unknown = [r for r in n.repeats if r not in rows]
            if unknown:
                raise ConfigError(f"{where}.numbers[{i}].repeats: no row {unknown[0]!r}")
        out.append(
            PublishedRow(
                id=str(row_id),
                quantity=_text(entry, "quantity", where),
                where=_text(entry, "where", where, required=False),
                quote=_text(entry, "quote", where, required=False),
                numbers=parsed,
                reproducible=reproducible,
                reason=_text(entry, "reason", where, required=not reproducible),
            )
        )
    return tuple(out)


def published_path() -> Path:
    return Path(str(resources.files("frog_env") / "data" / "published.yaml"))


@functools.cache
def published_rows() -> tuple[PublishedRow, ...]:
    """The shipped rows, checked against the model's observables (read once a process)."""
    from .predictions import OBSERVABLES

    return read_published(published_path(), OBSERVABLES)


def published_numbers(rows=None) -> tuple[PublishedNumber, ...]:
    """Every number of `rows` (default: the shipped ones), in row order."""
    return tuple(n for row in rows or published_rows() for n in row.numbers)
