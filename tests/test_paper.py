"""The paper's sweeps, calibration and report (docs/model.md §6-7)."""

import json

import gymnasium as gym
import numpy as np
import pytest

from frog_env.cli import main
from frog_env.research import calibration, sweeps
from frog_env.research.reproduce import reproduce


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
    bounds = {
        k: tuple(v["bounds"]) for k, v in calibration.calibration_spec()["parameters"].items()
    }
    fit = calibration.fit_parameters(model, bounds, targets, starts=2)
    for key, value in truth.items():
        assert fit.parameters[key] == pytest.approx(value, rel=1e-4), key
    assert fit.cost < 1e-12 and not fit.on_bound


def test_calibration_spec_bounds_hold_the_shipped_config(model):
    spec = calibration.calibration_spec()
    for key, entry in spec["parameters"].items():
        section, name = key.split(".")
        low, high = entry["bounds"]
        assert low <= getattr(getattr(model.config, section), name) <= high, key
        assert entry["reason"]


@pytest.mark.slow
def test_report_lists_every_target(model, tmp_path):
    reproduce(
        model, tmp_path, n=5, draws=8, progress=False, calibration_starts=1, calibration_samples=64
    )
    text = (tmp_path / "report.md").read_text()
    data = json.loads((tmp_path / "report.json").read_text())
    values = calibration.target_values(model)
    for target in calibration.TARGETS:
        assert target.description in text
        row = next(t for t in data["targets"] if t["name"] == target.name)
        assert row["paper"] == target.paper and row["model"] == values[target.name]
    assert len(np.loadtxt(tmp_path / "sweep.csv", delimiter=",", skiprows=1)) == 25
    for column in (
        "peak_velocity",
        "glide_velocity",
        "com_work",
        "joint_work",
        "efficiency",
        "deceleration_pct",
    ):
        assert (tmp_path / f"map_{column}.png").stat().st_size > 0
    assert set(data["strokes"]) == set(sweeps.PAPER_STROKES)
    assert sum(data["pls_shares"]["peak_velocity"].values()) == pytest.approx(1.0)
    # Both work readings: maps, and the efficiency of the stroke the paper names best,
    # rerun on its own under each reading.
    for reading in ("absolute", "net"):
        for column in ("com_work", "joint_work", "efficiency"):
            assert (tmp_path / f"map_{column}_{reading}.png").stat().st_size > 0
        alone = model.with_overrides({"readings": {"work": reading}}).simulate(0.4, 60.0)
        profile = data["work_readings"][reading]["efficiency"]
        assert profile["half_translation_full_rotation"] == pytest.approx(alone.efficiency)
        assert profile["full_rotation"]["max"] <= profile["map_max"]["value"]
    # Calibration: residual tables of both objectives, the conflicts with their numbers.
    report = data["calibration"]
    assert set(report["fits"]) == set(report["bound"]) == set(calibration.OBJECTIVES)
    floor = report["conflicts"]["no_negative_drag"]["deceleration_floor_pct"]
    assert floor == pytest.approx(100 * (1 - 0.8 / np.cosh(np.pi / 2) ** 2 / 0.38))
    assert f"**{floor:.1f} %**" in text and "## The bound" in text


def test_sweep_cli(tmp_path, capsys):
    assert main(["sweep", "--n", "4", "--phase", "0", "0.25", "--out", str(tmp_path)]) == 0
    rows = np.loadtxt(tmp_path / "sweep.csv", delimiter=",", skiprows=1)
    assert rows.shape[0] == 32
    assert main(["sweep", "--n", "1", "--out", str(tmp_path)]) == 2
