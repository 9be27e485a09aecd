"""Calibration at the bound (docs/model.md §7): minimax against independent solutions, the
scaling argument and the paper's conflicts against their analytic values."""

import numpy as np
import pytest
from scipy.optimize import linprog

from frog_env.cli import main
from frog_env.research import calibration

PAPER = {t.name: t.paper for t in calibration.TARGETS}


def test_minimax_matches_linear_programming_on_a_chebyshev_fit():
    """Residuals linear in x: the minimax problem is a linear programme, solved by linprog."""
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(9, 3)), rng.normal(size=9)
    x, worst, _ = calibration.minimax_unit_box(lambda x: a @ x - b, 3, samples=256, starts=3)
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
    x, worst, _ = calibration.minimax_unit_box(
        lambda u: (low + u[0] * (high - low)) / y - 1.0, 1, samples=64, starts=2
    )
    c = 2.0 / (1.0 / y.min() + 1.0 / y.max())
    assert low + x[0] * (high - low) == pytest.approx(c, rel=1e-6)
    assert worst == pytest.approx((y.max() - y.min()) / (y.max() + y.min()), rel=1e-6)


def test_minimax_recovers_known_parameters(model, known_parameters):
    """Targets that the model meets exactly at known parameters: worst residual 0 there."""
    truth, targets = known_parameters
    fit = calibration.fit_parameters(
        model,
        calibration.spec_bounds(calibration.calibration_spec()),
        targets,
        objective="minimax",
        samples=512,
        starts=2,
    )
    worst = max(abs(fit.model_values[k] / v - 1) for k, v in targets.items())
    assert worst < 1e-6
    for key, value in truth.items():
        assert fit.parameters[key] == pytest.approx(value, rel=1e-3), key


@pytest.fixture(scope="module")
def fits(model):
    bounds = calibration.spec_bounds(calibration.calibration_spec())
    return {
        objective: calibration.fit_parameters(model, bounds, PAPER, objective=objective, starts=4)
        for objective in calibration.OBJECTIVES
    }


def test_minimax_on_the_paper_targets(fits):
    """Within the documented box the worst residual is <= 13 % (docs/model.md §7's study found
    12.1 % over a wider box), no larger than least squares' worst, and least squares' cost
    no larger than minimax's; at a minimax optimum the worst residual is reached by at
    least two targets (with opposite or equal signs), else it could be lowered."""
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


def test_bound_box_holds_the_calibration_box_and_every_reason():
    spec = calibration.calibration_spec()
    assert not set(calibration.spec_bounds(spec)) & set(
        calibration.spec_bounds(spec, "bound_parameters")
    )
    for section in ("parameters", "bound_parameters"):
        for key, entry in spec[section].items():
            assert entry["reason"].strip(), key
            assert entry["bounds"][0] < entry["bounds"][1], key
    assert (
        calibration.shipped_objective(spec) in calibration.OBJECTIVES and spec["shipped"]["reason"]
    )


def test_bad_objective_and_bounds_are_refused(model):
    with pytest.raises(ValueError, match="objective must be one of .*'median'"):
        calibration.fit_parameters(model, {"foot.length": (0.03, 0.04)}, PAPER, objective="median")
    with pytest.raises(ValueError, match="bounds of foot.length .*0.04, 0.03"):
        calibration.fit_parameters(model, {"foot.length": (0.04, 0.03)}, PAPER)


def test_calibrate_cli_refuses_bad_arguments(capsys):
    assert main(["calibrate", "--objective", "median"]) == 2
    assert "median" in capsys.readouterr().err
    assert main(["calibrate", "--starts", "0"]) == 2
    assert "--starts: must be >= 1 (got 0)" in capsys.readouterr().err


def test_deceleration_floor_of_pure_translation(model):
    """The foot's final aft velocity is V_t sech^2(pi/2) (docs/model.md §2); a body that never
    overtakes the foot ends slower than that, so the deceleration from the paper's 0.38 m/s
    peak is at least 1 - 0.8 sech^2(pi/2) / 0.38 = 66.6 %."""
    floor = calibration.translation_deceleration_floor(model)
    final = 0.8 / np.cosh(np.pi / 2) ** 2
    assert floor["foot_velocity_final"] == pytest.approx(final, rel=1e-12)
    assert floor["deceleration_floor_pct"] == pytest.approx(100 * (1 - final / 0.38), rel=1e-12)
    assert round(floor["deceleration_floor_pct"], 1) == 66.6
    # The model's own pure-translation stroke obeys the premise and therefore the bound.
    assert floor["model_net_foot_velocity_min"] > 0
    assert floor["model_glide_velocity"] < final


def test_amplitude_scaling_exponents(model):
    s = calibration.amplitude_scaling(model)
    assert s["exponent_needed"] == pytest.approx(np.log(0.35) / np.log(0.5))
    # Added mass alone with no body drag is linear in the amplitudes: v ~ k exactly.
    assert s["exponent_added_mass_translation"] == pytest.approx(1.0, abs=1e-9)
    # The model's exponent lies between the added-mass and drag limits, short of 1.51,
    # and a slower body (heavier) moves it towards the drag limit of 2.
    assert 1.0 < s["exponent"] < s["exponent_needed"] < s["exponent_heavy_body"] < 2.0
    # Power law check: 0.5^p reproduces the half-amplitude stroke's share within 2 points.
    half = calibration.target_values(model)["peak_velocity_half_pct"]
    assert 100 * 0.5 ** s["exponent"] == pytest.approx(half, abs=2.0)


def test_config_differences_and_parameters_on_bounds(model):
    spec = calibration.calibration_spec()
    low, high = spec["parameters"]["body.frontal_area"]["bounds"]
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


def test_zero_target_is_refused(model):
    with pytest.raises(ValueError, match="target peak_velocity_max must be finite and non-zero"):
        calibration.fit_parameters(
            model, {"foot.length": (0.03, 0.04)}, PAPER | {"peak_velocity_max": 0.0}
        )
