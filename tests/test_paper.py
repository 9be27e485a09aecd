"""The paper's sweeps, calibration and report (docs/model.md §6-7)."""

import json

import gymnasium as gym
import numpy as np
import pytest

from frog_env.cli import main
from frog_env.research import calibration, figures, sweeps
from frog_env.research.calibration_spec import OBJECTIVES, read_spec
from frog_env.research.published import published_rows
from frog_env.research.reproduce import reproduce
from frog_env.research.reproduce_report import write_figures


@pytest.fixture(scope="module")
def table(model):
    return sweeps.sweep(model, n=9, phases=(0.0, 0.2))


def test_sweep_grid(model, table):
    n = 9
    assert len(table["peak_velocity"]) == 2 * n * n
    assert set(sweeps.SWEEP_COLUMNS) <= set(table)
    first = {k: v[: n * n] for k, v in table.items()}
    np.testing.assert_allclose(
        np.unique(first["peak_translational_velocity"]), np.linspace(0, 0.8, n)
    )
    np.testing.assert_allclose(np.unique(first["peak_rotational_velocity"]), np.linspace(0, 60, n))
    assert np.all(first["phase"] == 0.0) and np.all(table["phase"][n * n :] == 0.2)
    # Row i is the stroke (V_t, W_r) of the grid: rerun two of them one at a time.
    for i in (0, 40, 80):
        one = model.simulate(
            float(first["peak_translational_velocity"][i]),
            float(first["peak_rotational_velocity"][i]),
        ).summary()
        assert one["peak_velocity"] == first["peak_velocity"][i]
        assert one["efficiency"] == first["efficiency"][i]


def test_sweep_limits_and_monotonicity(table):
    n = 9
    z = {k: v[: n * n].reshape(n, n) for k, v in table.items()}
    # No foot motion from rest: the frog does not move, and no work is done.
    assert z["peak_velocity"][0, 0] == 0 and z["glide_velocity"][0, 0] == 0
    assert z["joint_work"][0, 0] == 0 and z["efficiency"][0, 0] == 0
    # Faster feet, in phase, never give a slower stroke (thrust grows with both inputs).
    for column in ("peak_velocity", "glide_velocity", "distance", "com_work", "joint_work"):
        assert np.all(np.diff(z[column], axis=0) >= 0), column
        assert np.all(np.diff(z[column], axis=1) >= 0), column


def test_env_and_sweep_agree(model, table):
    """The scripted sweep and FrogSwim-v0 give the same number for the same stroke."""
    env = gym.make("FrogSwim-v0", reward="efficiency")
    for i in (10, 44, 79):
        action = env.unwrapped.stroke_to_action(
            table["peak_translational_velocity"][i], table["peak_rotational_velocity"][i], 0.0
        )
        env.reset(seed=0)
        _, reward, *_ = env.step(action)
        assert reward == pytest.approx(table["efficiency"][i], rel=1e-6)


def test_pls_shares_match_the_analytic_split():
    """y = 3 x1 + 1 x2 on a full grid of standardised inputs: shares 9/10 and 1/10."""
    x1, x2 = np.meshgrid(np.linspace(0, 0.8, 11), np.linspace(0, 60, 11), indexing="ij")
    z1, z2 = (x1 - x1.mean()) / x1.std(), (x2 - x2.mean()) / x2.std()
    synthetic = {
        "peak_translational_velocity": x1.ravel(),
        "peak_rotational_velocity": x2.ravel(),
        "y": (3 * z1 + z2).ravel(),
    }
    shares = sweeps.pls_shares(synthetic, "y")
    assert shares["translational"] == pytest.approx(0.9) and shares["rotational"] == pytest.approx(
        0.1
    )


def test_pls_shares_of_the_model_are_fractions(table):
    n = 9
    first = {k: v[: n * n] for k, v in table.items()}
    for column in ("peak_velocity", "glide_velocity", "com_work"):
        shares = sweeps.pls_shares(first, column)
        assert all(0 <= s <= 1 for s in shares.values())
        assert sum(shares.values()) == pytest.approx(1.0)


def test_calibration_recovers_known_parameters(model, known_parameters):
    """Targets produced by the model itself at known parameters are fitted back."""
    truth, targets = known_parameters
    fit = calibration.fit_parameters(model, read_spec().bounds(), targets, starts=2)
    for key, value in truth.items():
        assert fit.parameters[key] == pytest.approx(value, rel=1e-4), key
    assert fit.cost < 1e-12 and not fit.on_bound


def test_calibration_spec_bounds_hold_the_shipped_config(model):
    spec = read_spec()
    for key, (low, high) in spec.bounds(spec.shipped.reading).items():
        section, name = key.split(".")
        assert low <= getattr(getattr(model.config, section), name) <= high, key
        assert spec.reasons()[key].reason


@pytest.mark.slow
def test_report_lists_every_row(model, tmp_path):
    reproduce(model, tmp_path, n=5, draws=8, calibration_starts=1, calibration_samples=64)
    text = (tmp_path / "report.md").read_text()
    data = json.loads((tmp_path / "report.json").read_text())
    # The validation table comes first, and holds every row with its verdict.
    assert text.index("beside the model") < text.index("## Fits to the seven targets")
    rows = {r["id"]: r for r in data["validation"]["rows"]}
    assert list(rows) == [r.id for r in published_rows()]
    values = calibration.target_values(model)
    for target in calibration.TARGETS:
        assert target.description in text
        row = next(t for t in data["targets"] if t["name"] == target.name)
        assert row["paper"] == target.paper and row["model"] == values[target.name]
    assert len(np.loadtxt(tmp_path / "sweep.csv", delimiter=",", skiprows=1)) == 25
    for column in figures.MAPS:
        assert (tmp_path / f"map_{column}.png").stat().st_size > 0
    assert set(data["strokes"]) == set(sweeps.PAPER_STROKES)
    assert sum(data["pls_shares"]["peak_velocity"].values()) == pytest.approx(1.0)
    # Work maps under the other reading only: none repeats a map of the configured one.
    for column in ("com_work", "joint_work", "efficiency"):
        assert (tmp_path / f"map_{column}_net.png").stat().st_size > 0
        assert not (tmp_path / f"map_{column}_absolute.png").exists()
    # Both work readings: the efficiency of the stroke the paper names best, rerun alone.
    for reading in ("absolute", "net"):
        alone = model.with_overrides({"readings": {"work": reading}}).simulate(0.4, 60.0)
        profile = data["work_readings"][reading]["efficiency"]
        assert profile["half_translation_full_rotation"] == pytest.approx(alone.efficiency)
        assert profile["full_rotation"]["max"] <= profile["map_max"]["value"]
    report = data["calibration"]
    assert set(report["fits"]) == set(report["bound"]) == set(OBJECTIVES)
    # The bound's fits are in the table of every fit: T1 there is the fit's own residual.
    for objective, fit in report["bound"].items():
        (entry,) = [
            f
            for f in data["validation"]["fits"]
            if f["objective"] == objective and f["reading"].endswith("the bound's box")
        ]
        t1 = next(t for t in fit["targets"] if t["row"] == "T1")
        assert entry["errors"]["T1"] == pytest.approx(abs(t1["error_pct"]) / 15, rel=1e-6)
    floor = report["conflicts"]["no_negative_drag"]["deceleration_floor_pct"]
    assert floor == pytest.approx(100 * (1 - 0.8 / np.cosh(np.pi / 2) ** 2 / 0.38))
    assert f"**{floor:.1f} %**" in text and "## The bound" in text
    # The figures are drawn from the record alone: the report module redraws them the same.
    first = (tmp_path / "stroke_pure_rotation.png").read_bytes()
    write_figures(data, tmp_path)
    assert (tmp_path / "stroke_pure_rotation.png").read_bytes() == first


def test_maps_mask_the_stroke_without_motion_and_show_efficiency_as_percent(tmp_path):
    """The deceleration of the stroke without foot motion is undefined and left blank; the
    efficiency map is % of its maximum (the paper's Fig. 8C), 100 at the maximum."""
    import matplotlib.image

    trans, rot = np.linspace(0, 0.8, 5), np.linspace(0, 60, 5)
    z = np.add.outer(trans, rot / 100)
    figures.performance_map(trans, rot, z, "deceleration_pct", tmp_path / "d.png")
    figures.performance_map(
        trans, rot, np.where(z > 0, z, 1.0), "deceleration_pct", tmp_path / "e.png"
    )
    # Only the cell of (0, 0) differs: drawn from z there or not at all, it looks the same.
    assert np.array_equal(
        matplotlib.image.imread(tmp_path / "d.png"), matplotlib.image.imread(tmp_path / "e.png")
    )
    assert figures.MAPS["efficiency"][1] is True


def test_sweep_cli(tmp_path, capsys):
    assert main(["sweep", "--n", "4", "--phase", "0", "0.25", "--out", str(tmp_path)]) == 0
    rows = np.loadtxt(tmp_path / "sweep.csv", delimiter=",", skiprows=1)
    assert rows.shape[0] == 32
    assert main(["sweep", "--n", "1", "--out", str(tmp_path)]) == 2
