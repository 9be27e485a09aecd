"""`frogswim validate` (frog_env.research.validation): rows of the table recomputed by code
independent of the report's, the verdict and counting rules, and the command."""

import json

import numpy as np
import pytest
from sklearn.cross_decomposition import PLSRegression

from frog_env.cli import main
from frog_env.research import predictions, validation
from frog_env.research.published import published_rows


@pytest.fixture(scope="module")
def record(model):
    return validation.table(model)


def _numbers(record):
    return {n["observable"]: n for row in record["rows"] for n in row["numbers"]}


def test_rows_recomputed_by_scipy(model, record):
    """T5 and V7 of the shipped fit's table from scipy's DOP853 (`simulate_reference`, which
    integrates the configured velocity reading) instead of the RK4 kernel."""
    numbers = _numbers(record)
    s = model.config.stroke
    rotation = model.simulate_reference(0.0, s.max_rotational_velocity)
    translation = model.simulate_reference(s.max_translational_velocity, 0.0)
    both = model.simulate_reference(s.max_translational_velocity, s.max_rotational_velocity)
    t5 = 100 * (rotation.peak_velocity - rotation.glide_velocity) / rotation.peak_velocity
    assert numbers["deceleration_pct.pure_rotation"]["model"] == pytest.approx(t5, abs=1e-3)
    for stroke, ref in (("pure_rotation", rotation), ("pure_translation", translation)):
        glide = 100 * ref.glide_velocity / both.glide_velocity
        assert numbers[f"glide_velocity_pct_of_max.{stroke}"]["model"] == pytest.approx(
            glide, abs=1e-3
        )


def test_rows_recomputed_by_sklearn_and_a_loop_over_models(model, record):
    """V8 by scikit-learn's PLS on strokes simulated one call apiece, V12 by a plain loop
    over models with the paper's 500 draws: each equals the table's value."""
    numbers = _numbers(record)
    s = model.config.stroke
    grid = [(t, r) for t in np.linspace(0, 0.8, 33) for r in np.linspace(0, 60, 33)]
    x = np.array(grid)
    for output in ("peak_velocity", "glide_velocity"):
        y = np.array([getattr(model.simulate(t, r, series=False), output) for t, r in grid])
        z = (x - x.mean(0)) / x.std(0)
        beta = PLSRegression(n_components=1, scale=False).fit(z, (y - y.mean()) / y.std()).coef_
        share = 100 * beta.ravel()[1] ** 2 / np.sum(beta**2)
        assert numbers[f"rotational_share_pct.{output}"]["model"] == pytest.approx(share, abs=1e-9)

    coefficients = np.random.default_rng(0).uniform(1.1, 2.0, 500)
    impulses = np.array(
        [
            [
                model.with_overrides({"foot": {"drag_coefficient": float(cd)}})
                .simulate(t * s.max_translational_velocity, r * s.max_rotational_velocity)
                .impulse_drag
                for t, r in ((0, 1), (0.5, 0.5), (1, 0), (1, 1))
            ]
            for cd in coefficients
        ]
    )
    cv = 100 * impulses.std(axis=0, ddof=1) / impulses.mean(axis=0)
    v12 = numbers["drag_coefficient_cv_pct.impulse_drag"]
    assert v12["model"] == pytest.approx(cv.min(), rel=1e-12)
    assert v12["z"] == pytest.approx((cv.min() - 2.0) / 5.0)


def test_v4_under_both_meanings_from_a_series_ten_times_finer(model, record):
    """Row V4's ratio under each meaning of "peak", from the extremes of a series sampled
    at ten times the steps (no refinement between samples) instead of the kernel's peaks
    located between samples, and the new negative peaks likewise. Pure translation's foot
    moves aft faster than the body throughout, so its drag thrust is never negative (its
    negative peak exactly 0)."""
    fine = model.with_overrides({"numerics": {"steps": 10 * model.steps}})
    s = model.config.stroke
    meanings = validation.peak_meanings(model)["meanings"]
    for stroke, (trans, rot) in (
        ("pure_translation", (s.max_translational_velocity, 0.0)),
        ("pure_rotation", (0.0, s.max_rotational_velocity)),
    ):
        res = fine.simulate(trans, rot)
        amass, drag = res.thrust_added_mass, res.thrust_drag
        positive = amass.max() / drag.max()
        either_way = np.abs(amass).max() / np.abs(drag).max()
        assert meanings["added_mass_to_drag_thrust"]["ratio"][stroke] == pytest.approx(
            positive, rel=2e-4
        )
        assert meanings["added_mass_to_drag_peak_magnitude"]["ratio"][stroke] == pytest.approx(
            either_way, rel=2e-4
        )
        coarse = model.simulate(trans, rot)
        assert coarse.peak_negative_added_mass_thrust == pytest.approx(-amass.min(), rel=2e-4)
        assert coarse.peak_negative_drag_thrust == pytest.approx(max(-drag.min(), 0), abs=1e-6)
    translation = model.simulate(s.max_translational_velocity, 0.0)
    assert translation.peak_negative_drag_thrust == 0.0
    (judged,) = [m for m, e in meanings.items() if e["judged"]]
    assert (
        _numbers(record)[f"{judged}.pure_rotation"]["model"]
        == (meanings[judged]["ratio"]["pure_rotation"])
    )


def test_v4_out_of_sample_counts_follow_the_tolerance(model):
    """Each recorded candidate's fit without V4 is counted under a meaning when both of the
    row's predictions lie within 15 % of the paper's 1.7 and 0.5."""
    oos = validation.peak_meanings_out_of_sample(model, validation.fits_record())
    assert oos["candidates"] == len(validation.fits_record()["candidates"])
    for entry in oos["meanings"].values():
        within = [
            abs(c["ratio"]["pure_translation"] - 1.7) <= 0.15 * 1.7
            and abs(c["ratio"]["pure_rotation"] - 0.5) <= 0.15 * 0.5
            for c in entry["per_candidate"]
        ]
        assert entry["reproduced"] == sum(within)
    assert validation.peak_meanings_out_of_sample(model, None) is None


def test_v4_out_of_sample_repeats_the_cross_validation(model):
    """The fold behind each candidate's out-of-sample V4 is the one the cross-validation
    fitted: under the judged meaning, its predictions give the z the record stored."""
    record = validation.fits_record()
    oos = validation.peak_meanings_out_of_sample(model, record)
    (judged,) = [m for m, e in validation.peak_meanings(model)["meanings"].items() if e["judged"]]
    paper = {"pure_translation": 1.7, "pure_rotation": 0.5}
    per_candidate = oos["meanings"][judged]["per_candidate"]
    for candidate, predicted in zip(record["candidates"], per_candidate, strict=True):
        stored = candidate["out_of_sample"]["V4"]["z"]
        for stroke, value in predicted["ratio"].items():
            z = (value - paper[stroke]) / (0.15 * paper[stroke])
            assert z == pytest.approx(stored[f"{judged}.{stroke}"], abs=1e-6)


def test_verdicts_and_counts_follow_the_tolerance(record):
    for row in record["rows"]:
        for n in row["numbers"]:
            assert (n["verdict"] == "reproduced") == (abs(n["z"]) <= 1.0)
        if row["numbers"]:
            assert row["verdict"] == (
                "reproduced" if all(n["verdict"] == "reproduced" for n in row["numbers"]) else "off"
            )
    ids = {row["id"]: row["verdict"] for row in record["rows"]}
    assert ids["V13"] == "not reproducible"
    counts = record["counts"]
    assert counts["rows"] == len(published_rows()) == 21 and counts["comparable"] == 20
    assert counts["reproduced"] == sum(v == "reproduced" for v in ids.values())
    assert counts["numbers"] == sum(len(r.numbers) for r in published_rows())


def test_a_number_off_by_its_tolerance_is_on_the_edge(model):
    """Scaling the paper's 1.2 m/s so that the model sits exactly 15 % above it gives z = 1."""
    value = predictions.predict(model, map_n=9, draws=8)["peak_velocity.both_maximal"]
    number = next(n for r in published_rows() for n in r.numbers if r.id == "T1")
    shifted = type(number)(**{**number.__dict__, "paper": value / 1.15})
    entry = validation.number_entry(shifted, value)
    assert entry["z"] == pytest.approx(1.0) and entry["error"] == pytest.approx(15.0)


def test_max_location_is_exact_for_a_parabola():
    """A map quadratic along each axis peaks where the parabola through the grid maximum
    and its neighbours says, between grid points; on an edge the edge is the place."""
    u = np.linspace(0, 1, 9)
    z = -((u[:, None] - 0.37) ** 2) - 2 * (u[None, :] - 1.3) ** 2
    trans, rot = predictions.max_location_pct(z[None])
    assert trans[0] == pytest.approx(37.0) and rot[0] == 100.0


def test_validate_command_writes_the_table(tmp_path, capsys):
    assert main(["validate", "--json", "--out", str(tmp_path)]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "validation.json").read_text())
    assert [r["id"] for r in printed["rows"]] == [r["id"] for r in written["rows"]]
    text = (tmp_path / "validation.md").read_text()
    for row in published_rows():
        assert f"| {row.id} |" in text
    assert "fitted to every row (every number but T2 and T3's that repeat others)" in text
    assert "`peak_velocity_pct_of_max.pure_translation` (follows from T1 and T3" in text
    elsewhere = tmp_path / "other.yaml"
    elsewhere.write_text("foot:\n  length: 0.035\n")
    assert main(["validate", "--config", str(elsewhere)]) == 0
    assert "fitted to every row" not in capsys.readouterr().out  # not a fit of ours
    assert main(["validate", "--out", str(tmp_path / "validation.json")]) == 2


def test_validate_text_gives_each_fit_and_each_drag_meaning(capsys):
    """The plain text, like the report, lists every recorded fit with the rows it leaves off
    (as its verdicts say), every meaning of V12's "net drag" with its spread per stroke and
    both meanings of V4's "peak" with their ratios."""
    assert main(["validate", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert main(["validate"]) == 0
    lines = capsys.readouterr().out.splitlines()
    for f in record["fits"]:
        off = [row for row, verdict in f["verdicts"].items() if verdict == "off"]
        head = [f["targets"], *f["objective"].split("_"), f["reading"]]
        (line,) = [ln for ln in lines if ln.split()[: len(head)] == head]
        assert line.split()[len(head) + 3 :] == off
        assert int(line.split()[len(head)]) == list(f["verdicts"].values()).count("reproduced")
    for entry in record["drag_meanings"]["meanings"].values():
        (line,) = [ln for ln in lines if ln.endswith("  " + entry["description"])]
        assert [float(v) for v in line.split()[:4]] == pytest.approx(
            list(entry["cv_pct"].values()), abs=0.005
        )
    for entry in record["peak_meanings"]["meanings"].values():
        (line,) = [ln for ln in lines if ln.endswith(": " + entry["description"])]
        assert [float(v) for v in line.split()[:2]] == pytest.approx(
            list(entry["ratio"].values()), abs=5e-4
        )
    marked = [ln for ln in lines if ln.startswith("  ") and ln.split()[0].endswith("*")]
    assert len(marked) == sum(bool(n["repeats"]) for r in record["rows"] for n in r["numbers"])
