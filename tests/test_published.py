"""The paper's printed results (frog_env/data/published.yaml): the rows of docs/model.md §7
and §9, checked on load, and how a number's distance from its claim is measured."""

import math

import pytest

from frog_env.config import ConfigError
from frog_env.research import calibration, published, validation
from frog_env.research.predictions import OBSERVABLES, predict


def test_every_row_of_the_specification_is_there():
    rows = {row.id: row for row in published.published_rows()}
    assert list(rows) == [f"T{i}" for i in range(1, 8)] + [f"V{i}" for i in range(1, 15)]
    assert [r.id for r in rows.values() if not r.reproducible] == ["V13"]
    assert rows["V13"].reason and not rows["V13"].numbers
    # §9's rows quote the paper; every number names what the model computes for it.
    assert all(rows[f"V{i}"].quote for i in range(1, 15))
    assert all(n.observable in OBSERVABLES for r in rows.values() for n in r.numbers)
    # The published values of docs/model.md §7 and §9 (MODEL.md's tables, typed again).
    paper = {n.observable: n.paper for n in published.published_numbers()}
    assert paper["peak_velocity.both_maximal"] == 1.2
    assert paper["peak_thrust.pure_rotation"] == 0.83
    assert paper["glide_velocity_pct_of_max.pure_rotation"] == 44.0
    assert paper["frogs.impulse_translational"] == (-7.0, 4.1)


def test_a_number_that_repeats_others_is_their_ratio_and_is_judged_not_fitted(model):
    """T2 and T3 print each velocity twice, in m/s and as % of T1's maximum: the share is
    the ratio of the rows it names, in the file (to the printed digit) and in the model.
    The seven calibration targets and the numbers a fit takes leave it out; the rows are
    still judged by it."""
    rows = {row.id: row for row in published.published_rows()}
    repeated = [n for row in rows.values() for n in row.numbers if n.repeats]
    assert {n.row for n in repeated} == {"T2", "T3"}
    values = predict(model, map_n=9, draws=20)
    for n in repeated:
        maximum, velocity = (rows[r].numbers[0] for r in n.repeats)
        assert maximum.observable == "peak_velocity.both_maximal"
        assert abs(n.paper - 100.0 * velocity.paper / maximum.paper) < 1.0
        ratio = 100.0 * values[velocity.observable] / values[maximum.observable]
        assert values[n.observable] == pytest.approx(ratio, rel=1e-9)
    assert [t.row for t in calibration.TARGETS] == [f"T{i}" for i in range(1, 8)]
    fitted = set(calibration.comparable_numbers())
    assert fitted.isdisjoint(repeated)
    assert set(calibration.comparable_numbers(repeats=True)) == fitted | set(repeated)
    # A fold that leaves T1 out fits no share: with its velocity, a share gives T1's maximum.
    without_t1 = calibration.comparable_numbers(["T1"], repeats=True)
    assert set(without_t1) == fitted - {n for n in fitted if n.row == "T1"}
    assert set(calibration.comparable_numbers(["T2"], repeats=True)) >= {
        n for n in repeated if n.row == "T3"
    }
    entries = {r["id"]: r for r in validation.table(model, draws=20, map_n=9)["rows"]}
    for row in ("T2", "T3"):
        worst = max(abs(n.z(values[n.observable])) for n in rows[row].numbers)
        assert entries[row]["error"] == pytest.approx(worst, rel=1e-12)


def _number(**kwargs):
    base = dict(row="X", observable="o", claim="value", paper=2.0, unit="1", tolerance="relative")
    return published.PublishedNumber(**(base | kwargs))


def test_distances_in_tolerance_units():
    """15 % of the printed value, or 5 points; a bound or a range counts from its edge."""
    assert _number().z(2.3) == pytest.approx(1.0)
    assert _number().z(1.4) == pytest.approx(-2.0)
    points = _number(paper=35.0, tolerance="points", unit="%")
    assert points.z(40.0) == pytest.approx(1.0) and points.z(30.0) == pytest.approx(-1.0)
    at_least = _number(claim="at_least", paper=95.0, tolerance="points")
    assert at_least.z(99.0) == 0.0 and at_least.z(85.0) == pytest.approx(-2.0)
    at_most = _number(claim="at_most", paper=2.0, tolerance="points")
    assert at_most.z(1.0) == 0.0 and at_most.z(12.0) == pytest.approx(2.0)
    span = _number(claim="range", paper=(-7.0, 4.1))
    assert span.z(0.0) == 0.0
    assert span.z(4.1 * 1.15) == pytest.approx(1.0)
    assert span.z(-7.0 * 1.3) == pytest.approx(-2.0)
    assert math.isnan(span.z(math.nan)) and math.isnan(_number().z(math.nan))


ROW = "rows:\n  T1:\n    quantity: q\n    numbers:\n"


@pytest.mark.parametrize(
    "text, message",
    [
        ("rows: []\n", "rows must be a non-empty mapping"),
        ("rows:\n  T1: 3\n", "rows.T1 must be a mapping (got 3)"),
        ("rows:\n  T1:\n    quantity: q\n", "rows.T1.numbers must be a non-empty list"),
        ("rows:\n  T1:\n    quantity: q\n    colour: red\n", "rows.T1: unknown key 'colour'"),
        (
            ROW + "      - {observable: peak_velocity.pure_rotation, claim: roughly, paper: 1,"
            " unit: m/s, tolerance: relative}\n",
            "rows.T1.numbers[0].claim must be one of value, at_least, at_most, range "
            "(got 'roughly')",
        ),
        (
            ROW + "      - {observable: top_speed, claim: value, paper: 1, unit: m/s,"
            " tolerance: relative}\n",
            "rows.T1.numbers[0].observable: the model computes no 'top_speed'",
        ),
        (
            ROW + "      - {observable: peak_velocity.pure_rotation, claim: value, paper: .nan,"
            " unit: m/s, tolerance: relative}\n",
            "rows.T1.numbers[0].paper must be a finite number (got nan)",
        ),
        (
            ROW + "      - {observable: peak_velocity.pure_rotation, claim: value, paper: 0,"
            " unit: m/s, tolerance: relative}\n",
            "a relative tolerance needs a non-zero value",
        ),
        (
            ROW + "      - {observable: frogs.peak_velocity, claim: range, paper: [2, 1],"
            " unit: m/s, tolerance: relative}\n",
            "rows.T1.numbers[0].paper must be [low, high] with low < high (got [2, 1])",
        ),
        (
            ROW + "      - {observable: peak_velocity.pure_rotation, claim: value, paper: 1,"
            " unit: m/s, tolerance: relative, repeats: [T9]}\n",
            "rows.T1.numbers[0].repeats: no row 'T9'",
        ),
        (
            ROW + "      - {observable: peak_velocity.pure_rotation, claim: value, paper: 1,"
            " unit: m/s, tolerance: relative, repeats: T1}\n",
            "rows.T1.numbers[0].repeats must be a list of row ids (got 'T1')",
        ),
        (
            "rows:\n  V13:\n    quantity: q\n    reproducible: false\n",
            "rows.V13.reason must be a non-empty string (got None)",
        ),
    ],
)
def test_bad_files_are_refused_in_one_line_naming_the_key(tmp_path, text, message):
    path = tmp_path / "published.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        published.read_published(path, OBSERVABLES)
    assert str(info.value).startswith(str(path)) and message in str(info.value)
    assert "\n" not in str(info.value)
