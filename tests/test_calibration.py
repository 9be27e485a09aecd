"""Calibration (docs/model.md §7, docs/calibration.md): the solvers against independent
solutions, the batched evaluation against one model at a time, the spec's checks, the
cross-validation's bookkeeping, the record the shipped fit comes from, and the bound's
analysis against analytic values."""

import json

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.optimize import approx_fprime, brentq, least_squares, linprog

from frog_env.cli import main
from frog_env.config import ConfigError
from frog_env.research import (
    batch,
    calibration,
    calibration_limits,
    calibration_report,
    crossval,
    predictions,
    reproduce,
    solvers,
    validation,
)
from frog_env.research.calibration_spec import OBJECTIVES, read_spec
from frog_env.research.published import published_rows

PAPER = calibration.paper_targets()


def test_minimax_matches_linear_programming_on_a_chebyshev_fit():
    """Residuals linear in x: the minimax problem is a linear programme, solved by linprog."""
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(9, 3)), rng.normal(size=9)
    x, worst, _ = solvers.minimax_unit_box(lambda X: X @ a.T - b, 3, samples=256, starts=3)
    # Variables (x, t): min t, a x - b <= t, b - a x <= t, 0 <= x <= 1.
    ones = np.ones((9, 1))
    lp = linprog(
        c=[0, 0, 0, 1],
        A_ub=np.vstack([np.hstack([a, -ones]), np.hstack([-a, -ones])]),
        b_ub=np.concatenate([b, -b]),
        bounds=[(0, 1)] * 3 + [(0, None)],
    )
    assert lp.success
    assert worst == pytest.approx(lp.fun, rel=1e-6)
    assert np.max(np.abs(a @ x - b)) == pytest.approx(worst)


def test_minimax_of_one_value_against_relative_targets_is_the_harmonic_midpoint():
    """c / y_i - 1 is smallest in the worst case where c / y_min - 1 = 1 - c / y_max."""
    y = np.array([0.7, 1.3, 2.9, 4.1])
    low, high = 0.1, 10.0
    x, worst, _ = solvers.minimax_unit_box(
        lambda U: (low + U[:, :1] * (high - low)) / y - 1.0, 1, samples=64, starts=2
    )
    c = 2.0 / (1.0 / y.min() + 1.0 / y.max())
    assert low + x[0] * (high - low) == pytest.approx(c, rel=1e-6)
    assert worst == pytest.approx((y.max() - y.min()) / (y.max() + y.min()), rel=1e-6)


def test_batched_jacobians_are_scipys_forward_differences():
    """One batch of shifted points gives approx_fprime's Jacobian bit for bit, and
    least_squares fed through `workers` the same fit as least_squares alone."""

    def f(x):
        return np.array(
            [np.sin(3 * x[0]) * x[1] - 0.2, x[0] ** 2 + np.exp(x[1]) - 1.7, x[0] - x[1]]
        )

    residuals = solvers.Residuals(lambda X: np.array([f(x) for x in X]))
    x = np.array([0.31, 0.77])
    assert np.array_equal(residuals.forward_jacobian(x, 1e-7), approx_fprime(x, f, 1e-7))
    alone = least_squares(f, [0.5, 0.5], bounds=(0, 1), xtol=1e-10, ftol=1e-10, gtol=1e-10)
    unit, cost = solvers.least_squares_unit_box(residuals, 2, starts=1)
    assert np.array_equal(unit, alone.x) and cost == alone.cost


def test_a_robust_loss_solves_its_estimating_equation():
    """One value fitted to four points and an outlier, residuals in units of 0.05: the
    Cauchy M-estimate is the root near the bulk of sum r_i / (1 + r_i^2) = 0 (brentq), the
    linear loss's the mean, which the outlier pulls."""
    data = np.array([0.30, 0.31, 0.29, 0.30, 0.90])
    residuals = solvers.Residuals(lambda X: (X[:, :1] - data) / 0.05)
    mean, _ = solvers.least_squares_unit_box(residuals, 1, starts=1)
    cauchy, _ = solvers.least_squares_unit_box(residuals, 1, starts=1, loss="cauchy")

    def cauchy_score(c):
        r = (c - data) / 0.05
        return np.sum(r / (1 + r**2))

    root = brentq(cauchy_score, 0.25, 0.4)
    assert mean[0] == pytest.approx(np.mean(data), abs=1e-8)
    assert cauchy[0] == pytest.approx(root, abs=1e-6) and abs(root - 0.3) < 0.01


def test_a_batch_of_parameter_vectors_is_each_vector_alone(model):
    """target_values_batch over several vectors equals target_values of a model built for
    each with `with_overrides`, and the map's and C_D study's observables likewise."""
    keys = ["foot.length", "stroke.duration", "body.frontal_area"]
    X = np.array([[0.03, 0.05, 3e-4], [0.042, 0.07, 5e-4], [0.036, 0.045, 4e-4]])
    together = calibration.target_values_batch(model, keys, X)
    names = ["rotational_share_pct.com_work", "drag_coefficient_cv_pct.impulse_drag"]
    mapped = predictions.predict_batch(model, keys, X, names)
    for i, x in enumerate(X):
        alone = model.with_overrides(
            {"foot": {"length": x[0]}, "stroke": {"duration": x[1]}, "body": {"frontal_area": x[2]}}
        )
        assert together[i] == pytest.approx(
            list(calibration.target_values(alone).values()), rel=1e-13
        )
        one = predictions.predict_batch(alone, [], np.zeros((1, 0)), names)
        for name in names:
            assert mapped[name][i] == pytest.approx(one[name][0], rel=1e-13)


def test_quadrature_of_the_drag_coefficient_is_exact_for_polynomials():
    """Gauss-Legendre with n nodes integrates degree 2n - 1 exactly: the mean of C_D^k over
    U(1.1, 2.0) is (2^(k+1) - 1.1^(k+1)) / ((k + 1) 0.9)."""
    nodes, weights = predictions.drag_coefficient_quadrature(4)
    assert weights.sum() == pytest.approx(1.0)
    for k in range(8):
        exact = (2.0 ** (k + 1) - 1.1 ** (k + 1)) / ((k + 1) * 0.9)
        assert weights @ nodes**k == pytest.approx(exact, rel=1e-13)


def test_minimax_recovers_known_parameters(model, known_parameters):
    """Targets that the model meets exactly at known parameters: worst residual 0 there."""
    truth, targets = known_parameters
    fit = calibration.fit_parameters(
        model, read_spec().bounds(), targets, objective="minimax", samples=512, starts=2
    )
    worst = max(abs(fit.model_values[k] / v - 1) for k, v in targets.items())
    assert worst < 1e-6
    for key, value in truth.items():
        assert fit.parameters[key] == pytest.approx(value, rel=1e-3), key


@pytest.fixture(scope="module")
def fits(model):
    bounds = read_spec().bounds()
    return {
        objective: calibration.fit_parameters(model, bounds, PAPER, objective=objective, starts=4)
        for objective in OBJECTIVES
    }


def test_minimax_on_the_paper_targets(fits):
    """Within the documented box the worst residual is <= 13 % (docs/model.md §7's study found
    12.1 % over a wider box), no larger than least squares' worst, and least squares' cost
    no larger than minimax's; at a minimax optimum the worst residual is reached by at
    least two targets, else it could be lowered."""
    minimax, lsq = fits["minimax"], fits["least_squares"]
    assert minimax.worst_pct <= 13.0
    assert minimax.worst_pct <= lsq.worst_pct
    assert lsq.cost <= minimax.cost
    errors = np.abs(list(minimax.errors_pct().values()))
    assert np.sum(errors > minimax.worst_pct - 0.01) >= 2
    for fit in fits.values():
        for key, value in fit.parameters.items():
            low, high = fit.bounds[key]
            assert low <= value <= high, key


def test_spec_holds_every_box_and_reason():
    spec = read_spec()
    assert not set(spec.parameters) & set(spec.bound_parameters)
    for key, bound in spec.reasons().items():
        assert bound.reason and bound.low < bound.high, key
    assert spec.shipped.reason and spec.shipped.reading in spec.readings
    assert spec.bounds("free_foot_drag")["foot.drag_coefficient"] == (1.1, 2.0)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "parameters: {foot.length: {bounds: [0.02, 0.04]}}\nreadings: {body: {}}\n",
            "readings must hold decisions",
        ),
        (
            "parameters: {foot.length: {bounds: [0.02, 0.04]}}\nreadings: {decisions: {}}\n"
            "wide_parameters: {foot.length: {bounds: [0.01, 0.05]}}\n",
            "wide_parameters names no reading of readings",
        ),
        (
            "parameters: {foot.length: {bounds: [0.02, 0.04]}}\nreadings: {decisions: {}}\n"
            "shipped: {objective: median, reason: x}\n",
            "shipped.objective must be one of least_squares, minimax (got 'median')",
        ),
        (
            "parameters: {foot.length: {bounds: [0.02, 0.04]}}\nreadings: {decisions: {}}\n"
            "shipped: {objective: minimax, targets: some, reason: x}\n",
            "shipped.targets must be one of paper, all (got 'some')",
        ),
        (
            "parameters: {foot.length: {bounds: [0.02, 0.04]}}\nreadings: {decisions: {}}\n"
            "colours: {}\n",
            "unknown section 'colours'",
        ),
    ],
)
def test_bad_specs_are_refused_in_one_line(tmp_path, text, message):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        read_spec(path)
    assert str(info.value).startswith(str(path)) and message in str(info.value)


def test_bad_objective_and_bounds_are_refused(model):
    with pytest.raises(ValueError, match="objective must be one of .*'median'"):
        calibration.fit_parameters(model, {"foot.length": (0.03, 0.04)}, PAPER, objective="median")
    with pytest.raises(ValueError, match="bounds of foot.length .*0.04, 0.03"):
        calibration.fit_parameters(model, {"foot.length": (0.04, 0.03)}, PAPER)
    refusals = [
        ("median", "least_squares", r"loss must be one of linear, .* \(got 'median'\)"),
        ("cauchy", "minimax", "loss 'cauchy' needs the least_squares objective alone"),
    ]
    for loss, objective, message in refusals:
        with pytest.raises(ValueError, match=message):
            calibration.fit_parameters(
                model, {"foot.length": (0.03, 0.04)}, PAPER, objective=objective, loss=loss
            )
        with pytest.raises(ValueError, match=message):  # before any fit
            crossval.cross_validate(model, read_spec(), objectives=(objective,), loss=loss)
    with pytest.raises(ValueError, match="bound must be True or False .*'yes'"):
        crossval.cross_validate(model, read_spec(), bound="yes")
    with pytest.raises(ValueError, match="fit_repeats must be True or False .*1"):
        crossval.cross_validate(model, read_spec(), fit_repeats=1)
    name = calibration.TARGETS[0].name
    with pytest.raises(ValueError, match=f"target {name} must be finite and non-zero"):
        calibration.fit_parameters(model, {"foot.length": (0.03, 0.04)}, PAPER | {name: 0.0})


def test_calibrate_cli_refuses_bad_arguments(capsys):
    assert main(["calibrate", "--objective", "median"]) == 2
    assert "median" in capsys.readouterr().err
    assert main(["calibrate", "--starts", "0"]) == 2
    assert "--starts: must be >= 1 (got 0)" in capsys.readouterr().err
    assert main(["calibrate", "--cross-validate"]) == 2
    assert "--cross-validate and --row-bounds need --out" in capsys.readouterr().err


def test_an_unreachable_leg_counts_as_infeasible(model):
    """A stroke whose ankle path leaves the leg's reach has no joint work: its work rows
    count `INFEASIBLE_Z` tolerance units off, the rest are computed."""
    decisions = read_spec().readings["decisions"].overrides
    far = model.with_overrides(decisions).with_overrides(
        {"stroke": {"lateral_ratio": 1.0, "duration": 0.08}}
    )
    numbers = [n for n in calibration.comparable_numbers() if n.row in ("V9", "T1")]
    values = predictions.predict_batch(far, [], np.zeros((1, 0)), [n.observable for n in numbers])
    z = calibration.z_residuals(numbers, values)[0]
    rows = [n.row for n in numbers]
    assert all(z[i] == calibration.INFEASIBLE_Z for i, r in enumerate(rows) if r == "V9")
    assert abs(z[rows.index("T1")]) < calibration.INFEASIBLE_Z


def _t6_left_out(model, objective="minimax", loss="linear", bound=False):
    """The cross-validation of a fit to the seven targets under the decisions with T6 left
    out, and the fit to the six others alone with the same settings."""
    spec = read_spec()
    settings = dict(starts=1, samples=64, objective=objective, loss=loss)
    record = crossval.cross_validate(
        model,
        spec,
        readings=["decisions"],
        target_sets=("paper",),
        objectives=(objective,),
        folds=["T6"],
        draws=16,
        bound=bound,
        **{k: v for k, v in settings.items() if k != "objective"},
    )
    six = {k: v for k, v in PAPER.items() if not k.startswith("deceleration_pct.half_both")}
    overrides = spec.readings["decisions"].overrides
    alone = calibration.fit_parameters(
        model, spec.bounds(bound=bound), six, overrides=overrides, **settings
    )
    return record, alone


def test_cross_validation_leaves_each_group_out(model):
    """A fold's fit does not see its group: with T6 left out the minimax fit to six targets
    is that of six targets alone, and the candidate's score is the mean of its held-out
    errors, every V row predicted by the fit to all seven."""
    record, alone = _t6_left_out(model)
    (candidate,) = record["candidates"]
    held = candidate["out_of_sample"]["T6"]
    assert held["parameters"] == pytest.approx(alone.parameters, rel=1e-9)
    assert set(candidate["out_of_sample"]) == {"T6"} | {
        g for g in crossval.groups() if g.startswith("V")
    }
    errors = [e["error"] for e in candidate["out_of_sample"].values()]
    assert candidate["score"]["mean_error"] == pytest.approx(np.mean(errors))
    assert record["winner"]["reading"] == "decisions"


def test_cross_validation_fits_with_the_loss_and_box_it_is_given(model):
    """With a robust loss over the bound's wider box, a fold's fit is the fit of its rows
    alone with that loss over that box."""
    record, alone = _t6_left_out(model, "least_squares", loss="soft_l1", bound=True)
    wider = read_spec().bounds(bound=True)
    assert record["box"]["decisions"] == wider and record["loss"] == "soft_l1"
    (candidate,) = record["candidates"]
    held = candidate["out_of_sample"]["T6"]["parameters"]
    assert set(held) == set(wider) and "body.mass" in held
    assert held == pytest.approx(alone.parameters, rel=1e-9)


@pytest.mark.slow
def test_cross_validation_workers_start_after_the_kernel_has_run(model):
    """A process that has run the threaded kernel cannot fork its workers (GNU OpenMP):
    they are spawned, and give the serial run's candidates."""
    model.simulate(np.full(1024, 0.5), np.full(1024, 30.0))  # threaded: many strokes
    kwargs = dict(target_sets=("paper",), objectives=("least_squares",), folds=["T6"])
    kwargs |= dict(readings=["decisions", "body_velocity"], starts=1, draws=16)
    both = crossval.cross_validate(model, read_spec(), workers=2, **kwargs)
    assert both["candidates"] == crossval.cross_validate(model, read_spec(), **kwargs)["candidates"]


def test_shipped_config_is_the_recorded_cross_validation_winner(model):
    """configs/calibration.yaml ships the candidate the record ranks first, with its score,
    and configs/xenopus.yaml holds that candidate's fit."""
    record, spec = validation.fits_record(), read_spec()
    assert record is not None
    winner = record["winner"]
    shipped = spec.shipped
    assert (shipped.targets, shipped.objective, shipped.reading) == (
        winner["targets"],
        winner["objective"],
        winner["reading"],
    )
    best = record["summary"][0]
    assert shipped.score["mean_error"] == pytest.approx(best["mean_error"], abs=5e-4)
    assert best["mean_error"] == min(c["score"]["mean_error"] for c in record["candidates"])
    fit = next(
        c["fit"]
        for c in record["candidates"]
        if {k: c[k] for k in ("targets", "objective", "reading")} == winner
    )
    for key, value in fit["parameters"].items():
        section, name = key.split(".")
        assert getattr(getattr(model.config, section), name) == pytest.approx(value, rel=1e-4)
    json.dumps(record)


def test_row_bounds_hold_the_kept_rows(model):
    """A held row stays within its tolerance (an excess counts a hundred-fold); a row that
    cannot be brought in with the held ones stays apart; and the greedy search's setting
    reproduces its rows when the report's own validation measures them.
    Under `work_net` the kept joint-work share (V9) does not hold, so that reading is never
    the held one, however close it brings the row, and its greedy search counts nothing."""
    spec = read_spec()
    kept = ["V1", "V2", "V3", "T2", "T5", "T3", "T6", "V5", "V8", "V9"]
    readings = ["body_velocity", "work_net"]
    bounds = calibration_limits.row_bounds(
        model, spec, ["T4", "V4", "V12"], kept, readings=readings, starts=1, samples=64
    )
    for row in ("T4", "V4", "V12"):
        held = bounds[row]["with_the_reproduced_rows"]
        assert held["reading"] == "body_velocity" and held["kept_worst"] <= 1.03
        assert bounds[row]["error"] <= held["error"] + 1e-9
    held = {r: bounds[r]["with_the_reproduced_rows"] for r in ("T4", "V4", "V12")}
    apart = [r for r, fit in held.items() if fit["objective"] > 1]
    assert apart == ["V12"] and "_together" not in bounds  # a row apart is fitted alone
    found = bounds["_most_found"]
    assert found["rows"] == [*kept, "V4", "T4"] and found["reading"] == "body_velocity"
    fit = found["added"][-1]
    overrides = spec.readings[found["reading"]].overrides
    keys, values = list(fit["parameters"]), list(fit["parameters"].values())
    there = calibration.with_parameters(model, overrides, keys, values)
    errors = {r["id"]: r["error"] for r in validation.table(there)["rows"]}
    assert errors["T4"] == pytest.approx(fit["error"], abs=1e-6) and errors["T4"] <= 1.0
    kept_worst = max(errors[r] for r in [*kept, "V4"])
    assert kept_worst == pytest.approx(fit["kept_worst"], abs=1e-6) and kept_worst <= 1.0
    assert found["rows_by_reading"] == {"body_velocity": len(kept) + 2, "work_net": None}


def test_rows_apart_are_fitted_together(model):
    """Under `work_net` the held joint-work share (V9) does not hold, so no row joins it and
    every row is apart; the rows apart are then fitted together, alone: a minimax over both
    rows' numbers is at least each row's own, whose numbers it includes."""
    bounds = calibration_limits.row_bounds(
        model, read_spec(), ["T4", "V12"], ["V9"], readings=["work_net"], starts=1, samples=64
    )
    together = bounds["_together"]
    assert together["rows"] == ["T4", "V12"]
    assert together["error"] >= max(bounds[r]["error"] for r in ("T4", "V12")) - 1e-6
    assert set(together["readings"]["work_net"]["numbers"]) == {
        n.observable for r in published_rows() if r.id in ("T4", "V12") for n in r.numbers
    }


@pytest.mark.parametrize(
    ("held", "joint", "most"),
    [
        ({"V4": 2.1, "V12": 1.3, "T1": 0.3}, 1.3, 18),  # neither joins, nor both together
        ({"V4": 2.1, "V12": 1.3, "T1": 0.3}, 0.5, 19),  # together, but not with the kept
        ({"V4": 2.1, "T1": 0.3}, None, 19),  # one row that never joins costs one
        ({"T1": 0.3}, None, None),  # every row can join: no bound
    ],
)
def test_most_rows_at_once_counts_by_the_pigeonhole(held, joint, most):
    """A setting with all but one row must hold every row that cannot join the kept ones
    but one, so one such row costs a row; two that cannot hold together cost two."""
    bounds = {r: {"with_the_reproduced_rows": {"objective": e}} for r, e in held.items()}
    if joint is not None:
        bounds["_together"] = {"error": joint, "closest_reading": "decisions"}
    sentence = calibration_report.most_rows_at_once(bounds, 20)
    if most is None:
        assert "at most" not in sentence
    else:
        assert f"at most {most} of the 20" in sentence


def test_most_rows_at_once_names_the_rows_the_record_lacks():
    """A row left off that the record holds no bound for is not one 'brought within
    tolerance': the sentence names it, and keeps the bound the recorded rows set."""
    joins = {"T1": {"with_the_reproduced_rows": {"objective": 0.3}}}
    sentence = calibration_report.most_rows_at_once(joins, 20, ["T1", "V4"])
    assert "no bound for V4" in sentence and "Every recorded row" in sentence
    assert "Every row still off" not in sentence
    apart = joins | {"V12": {"with_the_reproduced_rows": {"objective": 1.3}}}
    sentence = calibration_report.most_rows_at_once(apart, 20, ["T1", "V4", "V12"])
    assert "no bound for V4:" in sentence and "at most 19 of the 20" in sentence


def test_deceleration_floor_of_pure_translation(model):
    """The foot's final aft velocity is V_t sech^2(pi/2) (docs/model.md §2); a body that never
    overtakes the foot ends slower than that, so the deceleration from the paper's 0.38 m/s
    peak is at least 1 - 0.8 sech^2(pi/2) / 0.38 = 66.6 %."""
    floor = calibration_limits.translation_deceleration_floor(model)
    final = 0.8 / np.cosh(np.pi / 2) ** 2
    assert floor["foot_velocity_final"] == pytest.approx(final, rel=1e-12)
    assert floor["deceleration_floor_pct"] == pytest.approx(100 * (1 - final / 0.38), rel=1e-12)
    assert round(floor["deceleration_floor_pct"], 1) == 66.6


def test_amplitude_scaling_exponents(model):
    """Under the whole-frog COM velocity (docs/model.md's decision), where the argument of
    docs/calibration.md is made."""
    model = model.with_overrides(read_spec().readings["decisions"].overrides)
    s = calibration_limits.amplitude_scaling(model)
    assert s["exponent_needed"] == pytest.approx(np.log(0.35) / np.log(0.5))
    # Added mass alone with no body drag is linear in the amplitudes: v ~ k exactly.
    assert s["exponent_added_mass_translation"] == pytest.approx(1.0, abs=1e-9)
    # The model's exponent lies between the added-mass and drag limits, short of 1.51,
    # and a slower body (heavier) moves it towards the drag limit of 2.
    assert 1.0 < s["exponent"] < s["exponent_needed"] < s["exponent_heavy_body"] < 2.0
    # Power law check: 0.5^p reproduces the half-amplitude stroke's share within 2 points.
    half = calibration.target_values(model)["peak_velocity_pct_of_max.half_both"]
    assert 100 * 0.5 ** s["exponent"] == pytest.approx(half, abs=2.0)


def test_full_kick_duration_straightens_the_leg(model):
    """The duration the plausibility table gives for a full kick at a stroke's V_t makes
    the leg's extension at the end of that stroke 1, on a model built for it."""
    k = calibration_limits.kinematic_plausibility(model)
    for stroke in k["strokes"].values():
        assert stroke["extension_at_end"] == pytest.approx(
            float(model.leg_extension(stroke["trans"]))
        )
        longer = batch.with_values(
            model, ["stroke.duration"], [stroke["duration_for_full_extension_s"]]
        )
        assert float(longer.leg_extension(stroke["trans"])) == pytest.approx(1.0, rel=1e-12)
        assert stroke["rotation_amplitude_deg"] == pytest.approx(
            np.degrees(2 * model.config.stroke.duration * stroke["rot"] / np.pi)
        )
        # The turn is the integral of the simulated foot's angular velocity over the stroke.
        res = model.simulate(stroke["trans"], stroke["rot"], series=True, work=False)
        turn = np.degrees(simpson(res.foot_rotational_velocity, x=res.t))
        assert stroke["rotation_in_stroke_deg"] == pytest.approx(turn, rel=1e-6)


def test_config_differences_and_parameters_on_bounds(model):
    spec = read_spec()
    low, high = spec.parameters["body.frontal_area"].bounds
    at_high = model.with_overrides({"body": {"frontal_area": high}, "foot": {"length": 0.035}})
    assert calibration.parameters_on_bounds(at_high, spec)["body.frontal_area"] == "high"
    assert "foot.length" not in calibration.parameters_on_bounds(at_high, spec)
    fit = calibration.Fit(
        reading="decisions",
        parameters={"body.frontal_area": high, "foot.length": 0.036},
        bounds={},
        model_values={},
        overrides={},
        cost=0.0,
        evaluations=0,
    )
    assert calibration.config_differences(at_high, fit) == {"foot.length": (0.035, 0.036)}


def test_undefined_maps_give_undefined_observables(model):
    """Where the leg cannot reach the stroke, every observable of the work maps is undefined
    (NaN), not a number computed from NaN: the place of a maximum included."""
    far = model.with_overrides({"stroke": {"lateral_ratio": 1.0, "duration": 0.08}})
    names = [n for n in predictions.OBSERVABLES if n.endswith(("efficiency", "com_work"))]
    values = predictions.predict_batch(far, [], np.zeros((1, 0)), names)
    assert all(np.isnan(values[n][0]) for n in names)


def _choice_record(table: dict, winner: str) -> dict:
    """A cross-validation record of candidates named by their reading, each with its
    out-of-sample error on groups g0, g1, ..."""
    return {
        "candidates": [
            {
                "targets": "all",
                "objective": "least_squares",
                "reading": name,
                "out_of_sample": {f"g{j}": {"error": e} for j, e in enumerate(errors)},
            }
            for name, errors in table.items()
        ],
        "winner": {"targets": "all", "objective": "least_squares", "reading": winner},
    }


def test_the_choice_is_cross_validated_without_each_group():
    """By hand: A wins overall (mean 0.667), but without group g0 B's mean on the rest
    (0.5) beats A's (1.0), so g0 is predicted by B (2.0); g1 and g2 by A (1.0 each)."""
    table = {"A": [0.0, 1.0, 1.0], "B": [2.0, 0.5, 0.5], "C": [1.5, 0.9, 0.2]}
    record = _choice_record(table, winner="A")
    check = crossval.choice_cross_validated(record)
    assert [p.split(", ")[-1] for p in check["picks"].values()] == ["B", "A", "A"]
    assert check["mean_error"] == pytest.approx(4.0 / 3.0)
    assert (check["reproduced"], check["groups"], check["kept"]) == (2, 3, 2)
    sentence = calibration_report.choice_sentence(check)
    assert "chosen 2 of 3 times" in sentence and "mean error of 1.333" in sentence
    # A group one candidate did not predict is no group of the choice; one group is too few.
    del record["candidates"][2]["out_of_sample"]["g2"]
    assert list(crossval.choice_cross_validated(record)["picks"]) == ["g0", "g1"]
    del record["candidates"][1]["out_of_sample"]["g1"]
    with pytest.raises(
        ValueError, match=r"needs two groups every candidate predicted \(got \['g0'\]\)"
    ):
        crossval.choice_cross_validated(record)


def test_a_fold_fits_no_number_that_repeats_it(model):
    """With T1 left out, fitting the shares too fits the same numbers as not fitting them
    (each share repeats T1's maximum), so T1's out-of-sample error is the same; with T2
    left out, T3's share is still fitted, and the fit, and so T2's error, differ."""
    errors = {}
    for repeats in (False, True):
        record = crossval.cross_validate(
            model,
            read_spec(),
            readings=["body_velocity"],
            target_sets=["all"],
            objectives=["least_squares"],
            folds=["T1", "T2"],
            starts=1,
            draws=20,
            fit_repeats=repeats,
        )
        held_out = record["candidates"][0]["out_of_sample"]
        errors[repeats] = {g: held_out[g]["error"] for g in ("T1", "T2")}
    assert errors[True]["T1"] == pytest.approx(errors[False]["T1"], rel=1e-9)
    assert abs(errors[True]["T2"] - errors[False]["T2"]) > 1e-3


def test_the_choice_breaks_ties_as_the_winner_is_ranked():
    """Without g0, X and Y have the same mean on the rest (1.0); Y reproduces both rows
    (errors 1.0), X one, so Y is the pick, though X comes first in the record."""
    table = {"X": [9.0, 0.2, 1.8], "Y": [0.0, 1.0, 1.0]}
    record = _choice_record(table, winner="Y")
    assert crossval.choice_cross_validated(record)["picks"]["g0"].endswith("Y")


def test_v4_at_the_setting_of_the_most_rows(model):
    """The shipped row bounds' greedy setting, set up again from its record: V4 under the
    judged meaning is within tolerance there exactly when it is among the rows the setting
    holds; and under each meaning its ratio is the one `predict` computes for that meaning's
    observable at the same setting (in its batch with the 33 x 33 map, not the named
    strokes alone)."""
    bounds = reproduce.row_bounds_record()
    found = reproduce.most_rows_peak_meanings(model, bounds)
    fit = bounds["_most_found"]["added"][-1]
    there = calibration.with_parameters(
        model,
        read_spec().readings[found["reading"]].overrides,
        list(fit["parameters"]),
        list(fit["parameters"].values()),
    )
    values = predictions.predict(there, draws=2)
    for observable, entry in found["meanings"].items():
        for stroke, ratio in entry["ratio"].items():
            assert ratio == pytest.approx(values[f"{observable}.{stroke}"], rel=1e-12)
    judged = next(e for e in found["meanings"].values() if e["judged"])
    within = all(abs(judged["ratio"][s] - p) <= 0.15 * p for s, p in found["paper"].items())
    assert within == ("V4" in bounds["_most_found"]["rows"])
