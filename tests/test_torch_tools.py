"""`frogswim sensitivity` and `frogswim optimize` (frog_env.research.sensitivity, .optimize)."""

import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import frog_env  # noqa: E402
from frog_env.cli import main  # noqa: E402
from frog_env.research import optimize, sensitivity  # noqa: E402

torch.set_num_threads(1)
MASSES = ("fluid.density", "body.mass", "leg.thigh_mass", "leg.shank_mass", "leg.foot_mass")


@pytest.fixture(scope="module")
def table():
    return sensitivity.sensitivity_table(draws=60)


def test_elasticities_match_finite_differences_of_the_kernel(model, table):
    """d ln y / d ln p by autograd against a central difference of the compiled model."""
    entry = table["strokes"]["half_both"]
    stroke = entry["stroke"]
    for key in ("foot.length", "body.frontal_area", "leg.thigh_length"):
        section, field = key.split(".")
        value = table["parameters"][key]
        step = 1e-5 * value
        ys = [
            model.with_overrides({section: {field: value + d}}).simulate(
                stroke["trans"], stroke["rot"], stroke["phase"], series=False
            )
            for d in (step, -step)
        ]
        for out in ("peak_velocity", "glide_velocity", "joint_work_internal"):
            if out not in table["outputs"]:
                continue
            fd = (float(ys[0][out]) - float(ys[1][out])) / (2 * step) * value / entry["values"][out]
            assert entry["elasticity"][out][key] == pytest.approx(fd, rel=1e-4, abs=1e-8)


def test_velocities_are_invariant_to_scaling_every_mass(table):
    """Multiplying the density and every mass by one factor leaves the equations of motion
    unchanged (each term of §4 scales with mass), so the velocity elasticities to those
    parameters sum to zero, and the work elasticities to one."""
    for entry in table["strokes"].values():
        for out, expected in (
            ("peak_velocity", 0.0),
            ("glide_velocity", 0.0),
            ("distance", 0.0),
            ("com_work", 1.0),
            ("joint_work", 1.0),
            ("efficiency", 0.0),
        ):
            total = sum(entry["elasticity"][out][k] for k in MASSES)
            assert total == pytest.approx(expected, abs=1e-9), out


def test_linearised_drag_coefficient_spread_matches_the_monte_carlo_study(table):
    """The C_D study's s.d. (compiled model, sampled) against |dy/dC_D| (2.0 - 1.1)/sqrt(12):
    nearly equal, as the outputs are nearly linear in C_D over its range (60 draws here:
    the sampled s.d. is itself uncertain by about 1/sqrt(2 x 59) = 9 %)."""
    check = table["drag_coefficient_check"]
    for name in ("pure_rotation", "half_both", "pure_translation", "both_maximal"):
        for field in ("peak_velocity", "impulse_drag"):
            assert check[name][field]["ratio"] == pytest.approx(1.0, abs=0.2), (name, field)


def test_sensitivity_cli_writes_json_and_figure(tmp_path, capsys):
    assert (
        main(
            [
                "sensitivity",
                "--stroke",
                "pure_rotation",
                "--draws",
                "0",
                "--json",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    printed = json.loads(capsys.readouterr().out)
    assert list(printed["strokes"]) == ["pure_rotation"]
    assert json.loads((tmp_path / "sensitivity.json").read_text()) == printed
    assert (tmp_path / "sensitivity.png").stat().st_size > 10_000
    assert main(["sensitivity", "--trans", "0.5"]) == 2
    assert main(["sensitivity", "--stroke", "fastest"]) == 2


@pytest.mark.slow
@pytest.mark.parametrize("reward", ["glide_velocity", "efficiency"])
def test_gradient_optimum_reaches_the_grid_optimum(model, reward):
    """At a fixed phase: glide velocity peaks at the box's corner, efficiency inside the box
    (near half the translational maximum); the gradient method must reach at least 0.999
    of the 33 x 33 grid's best."""
    result = optimize.optimize(reward, fixed_phase=0.0, starts=2)
    grid = result["grid_optimum"]
    assert grid["evaluations"] == 33 * 33
    assert result["ratio"] >= 0.999
    s = result["stroke"]
    compiled = float(model.simulate(s["trans"], s["rot"], s["phase"], series=False)[reward])
    assert result["compiled_reward_value"] == pytest.approx(compiled, rel=1e-12)
    assert result["reward_value"] == pytest.approx(compiled, rel=1e-9)
    # The trace's best-so-far rises to the final value.
    best = [entry[2] for entry in result["trace"]]
    assert best == sorted(best) and best[-1] == pytest.approx(result["reward_value"], rel=1e-12)


def test_grid_optimum_is_the_best_of_its_grid(model):
    grid = optimize.grid_optimum("peak_velocity", fixed_phase=0.0, grid=(5, 5))
    trans, rot = np.meshgrid(np.linspace(0, 0.8, 5), np.linspace(0, 60, 5), indexing="ij")
    values = model.simulate(trans.ravel(), rot.ravel(), series=False).peak_velocity
    assert grid["reward_value"] == pytest.approx(values.max(), rel=1e-15)


def test_optimize_rejects_bad_arguments(capsys):
    assert main(["optimize", "--reward", "speed"]) == 2
    assert "reward must be one of" in capsys.readouterr().err
    assert main(["optimize", "--reward", "distance", "--fixed-phase", "0.9"]) == 2
    assert main(["optimize", "--reward", "distance", "--starts", "0"]) == 2
    assert frog_env  # the package stays importable beside the torch tools
