"""`frogswim codesign`: the foot's shape and the stroke optimised together."""

import json

import numpy as np
import pytest

from frog_env import objectives
from frog_env.cli import main
from frog_env.research import codesign, codesign_report

# A coarse shape grid; the stroke search as shipped (a 5 x 5 x 5 start stalls on the cap's ridge).
SMALL = dict(shape_grid=(7, 5), stroke_grid=codesign.STROKE_GRID)


@pytest.fixture(scope="module")
def capped(model):
    return codesign.codesign(model, "power_limited_peak_velocity", "foot_area", 0.2, **SMALL)


def _calibrated_foot(model):
    return {key: getattr(model.config.foot, key.split(".")[1]) for key in codesign.FOOT_KEYS}


def test_a_design_keeps_the_calibrated_area(model):
    """foot_of's widths over any length and share: area c (a + b) = the given width sum x c."""
    calibrated = codesign.area(_calibrated_foot(model))
    lengths, shares = np.meshgrid(np.linspace(0.02, 0.05, 4), np.linspace(0.02, 0.7, 5))
    foot = codesign.foot_of(lengths, calibrated / lengths, shares)
    np.testing.assert_allclose(codesign.area(foot), calibrated, rtol=1e-14)
    np.testing.assert_allclose(foot["foot.base_half_width"] / (calibrated / lengths), shares)


def test_the_best_stroke_of_a_foot_beats_a_fine_grid(model, capped):
    """The calibrated foot's best stroke under a power cap (a ridge along the cap, several
    local optima in the phase) is at least the best of a 41 x 41 x 21 grid, by `simulate`."""
    s = model.config.stroke
    trans, rot, phase = np.meshgrid(
        np.linspace(0, s.max_translational_velocity, 41),
        np.linspace(0, s.max_rotational_velocity, 41),
        np.linspace(-0.5, 0.5, 21),
        indexing="ij",
    )
    res = model.simulate(trans.ravel(), rot.ravel(), phase.ravel(), series=False)
    reference = objectives.reference_stroke(model)
    cap = 0.2 * float(reference.peak_joint_power)
    grid_best = objectives.power_limited_speed(res.peak_velocity, res.peak_joint_power, cap).max()
    assert capped["calibrated"]["reward"] >= grid_best - 1e-9


def test_the_record_is_the_models_own_value_of_its_designs(model, capped):
    """The optimum's and the calibrated foot's rewards are `simulate`'s at their designs, the
    optimum keeps the area, lies in the box, and is at least the calibrated foot's."""
    reference = objectives.reference_stroke(model)
    cap = 0.2 * float(reference.peak_joint_power)
    for name in ("optimum", "calibrated"):
        d = capped[name]
        foot = {
            "foot.base_half_width": d["base_half_width_mm"] * 1e-3,
            "foot.tip_half_width": d["tip_half_width_mm"] * 1e-3,
            "foot.length": d["length_mm"] * 1e-3,
        }
        s = d["stroke"]
        res = model.simulate(s["trans"], s["rot"], s["phase"], params=foot, series=False)
        value = objectives.power_limited_speed(res.peak_velocity, res.peak_joint_power, cap)
        assert float(value) == pytest.approx(d["reward"], rel=1e-12)
        assert codesign.in_box({k: np.array(v) for k, v in foot.items()})
    assert capped["optimum"]["area_cm2"] == pytest.approx(capped["calibrated"]["area_cm2"])
    assert capped["optimum"]["reward"] >= capped["calibrated"]["reward"]
    assert capped["calibrated_over_optimum"] <= 1.0


@pytest.mark.slow
def test_the_optimum_is_not_beaten_along_the_heels_bound(model):
    """The capped optimum (the shipped grids) against the same-area feet with the heel a on
    its lower bound, at lengths within 1.5 mm of the optimum's, each at its best stroke of
    a fine grid around the optimum's (+-4 % in each velocity, +-0.04 in the phase):
    designs along the box's face, which a search against a curved wall in (length, share)
    stops short of. None beats it (to 1e-9)."""
    reference = objectives.reference_stroke(model)
    cap = 0.2 * float(reference.peak_joint_power)
    best = codesign.codesign(model, "power_limited_peak_velocity", "foot_area", 0.2)["optimum"]
    width = 1e-3 * (best["base_half_width_mm"] + best["tip_half_width_mm"])
    area = width * 1e-3 * best["length_mm"]
    a = codesign.FOOT_BOUNDS["foot.base_half_width"][0]
    s = best["stroke"]
    lengths, trans, rot, phase = np.meshgrid(
        1e-3 * best["length_mm"] + np.linspace(-1.5e-3, 1.5e-3, 7),
        s["trans"] * np.linspace(0.96, 1.04, 9),
        s["rot"] * np.linspace(0.96, 1.04, 9),
        s["phase"] + np.linspace(-0.04, 0.04, 9),
        indexing="ij",
    )
    feet = {
        "foot.base_half_width": np.full(lengths.size, a),
        "foot.tip_half_width": area / lengths.ravel() - a,
        "foot.length": lengths.ravel(),
    }
    trans = np.minimum(trans, model.config.stroke.max_translational_velocity)
    rot = np.minimum(rot, model.config.stroke.max_rotational_velocity)
    phase = np.clip(phase, -codesign.PHASE_RANGE, codesign.PHASE_RANGE)
    res = model.simulate(trans.ravel(), rot.ravel(), phase.ravel(), params=feet, series=False)
    values = objectives.power_limited_speed(res.peak_velocity, res.peak_joint_power, cap)
    assert values.max() <= best["reward"] + 1e-9


def test_without_a_cap_speed_takes_the_corner_stroke(model):
    """Peak velocity: the best stroke of any foot is the box's corner (the largest foot
    velocities; docs/biology.md), found from a coarse grid; under foot_mass the area is free."""
    record = codesign.codesign(model, "peak_velocity", "foot_mass", shape_grid=(3, 3, 3))
    s = model.config.stroke
    for name in ("optimum", "calibrated"):
        stroke = record[name]["stroke"]
        assert stroke["trans"] == pytest.approx(s.max_translational_velocity, rel=1e-6)
        assert stroke["rot"] == pytest.approx(s.max_rotational_velocity, rel=1e-6)
    assert record["area_ratio"] != pytest.approx(1.0)


def test_the_report_is_made_from_the_json_alone(capped, tmp_path):
    codesign_report.write_report(capped, tmp_path)
    record = json.loads((tmp_path / "codesign.json").read_text())
    assert (tmp_path / "codesign.md").read_text() == codesign_report.codesign_markdown(record)
    assert (
        f"{capped['calibrated_over_optimum']:.4f} of the co-designed optimum"
        in (tmp_path / "codesign.md").read_text()
    )
    assert (tmp_path / "codesign_map.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--reward", "speed"], "reward must be one of peak_velocity"),
        (["--reward", "cost_peak_velocity"], "needs a parameter: the cost weight lambda"),
        (["--reward", "peak_velocity", "--parameter", "2"], "takes no parameter"),
        (["--reward", "peak_velocity", "--constraint", "foot_size"], "--constraint must be"),
    ],
)
def test_bad_arguments_are_one_line_errors(tmp_path, capsys, arguments, message):
    assert main(["codesign", *arguments, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_an_area_no_foot_in_the_box_can_have_is_refused(model):
    """A calibrated foot 12 cm long (19.6 cm^2): the box's largest foot, 5 cm long and
    3.3 cm wide, has 16.5 cm^2, so under foot_area there is no design to search."""
    long_foot = model.with_overrides({"foot": {"length": 0.12}})
    with pytest.raises(ValueError, match="calibrated foot's area"):
        codesign.codesign(long_foot, "peak_velocity", "foot_area", shape_grid=(3, 3))
