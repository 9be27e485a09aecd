"""`frogswim sensitivity` (frog_env.research.sensitivity, on the torch twin) and
`frogswim optimize` (frog_env.research.optimize, Newton steps on the compiled model, its
derivatives held to the twin's)."""

import json

import gymnasium as gym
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


def one_stroke_env(reward, fixed_phase=None, **kwargs):
    return gym.make("FrogSwim-v0", reward=reward, fixed_phase=fixed_phase, **kwargs).unwrapped


@pytest.mark.parametrize(
    "reward, fixed_phase",
    [
        ("peak_velocity", None),
        ("glide_velocity", 0.0),
        ("efficiency", 0.0),
        ("efficiency", None),
        ("cost_peak_velocity", None),
        ("power_limited_peak_velocity", 0.0),
    ],
)
def test_gradient_optimum_reaches_the_grid_optimum(model, reward, fixed_phase):
    """Glide velocity at a fixed phase peaks at the box's corner, efficiency inside the box
    (near half the translational maximum), the power-limited speed on the cap: the Newton
    steps must reach at least 0.999 of the exhaustive grid's best (phase step 0.05)."""
    env = one_stroke_env(reward, fixed_phase)
    result = optimize.episode_optimum(env, starts=4, grid=(33, 33, 21))
    grid = result["grid_optimum"]
    assert grid["evaluations"] == 33 * 33 * (21 if fixed_phase is None else 1)
    assert result["ratio"] >= 0.999
    s = result["stroke"]
    assert s["phase"] == (fixed_phase if fixed_phase is not None else s["phase"])
    returns = env.episode_returns(s["trans"], s["rot"], s["phase"])
    assert result["reward"] == pytest.approx(float(returns), rel=1e-14)
    # The trace's best-so-far rises to the final value.
    best = [entry[2] for entry in result["trace"]]
    assert best == sorted(best) and best[-1] == pytest.approx(result["reward"], rel=1e-12)


def test_maximize_finds_an_analytic_maximum_inside_and_on_the_box():
    """A concave quadratic with its maximum at (0.3, 0.7), and a tilted plane over a box
    that cuts off at x1 = 1: the maxima to round-off, in few Newton steps."""
    centre = np.array([0.3, 0.7, -0.2])

    def bowl(x):
        return 2.0 - np.sum((x - centre) ** 2 * [1.0, 4.0, 0.5], axis=1) + 0.3 * x[:, 0] * x[:, 1]

    found = optimize.maximize(bowl, [-1, -1, -1], [1, 1, 1], starts=2)
    # The stationary point of the quadratic, by its linear system.
    a = np.array([[2.0, -0.3, 0.0], [-0.3, 8.0, 0.0], [0.0, 0.0, 1.0]])
    expected = np.linalg.solve(a, [2.0 * 0.3, 8.0 * 0.7, -0.2])
    np.testing.assert_allclose(found["x"], expected, atol=1e-7)
    assert found["iterations"] <= 6
    ramp = optimize.maximize(lambda x: x[:, 0] - (x[:, 1] - 0.5) ** 2, [0, 0], [1, 2])
    np.testing.assert_allclose(ramp["x"], [1.0, 0.5], atol=1e-7)


def test_kernel_differences_match_the_twins_autograd():
    """The gradient the Newton steps take from central differences of the compiled model
    (optimize's stencil, a step of 1e-3 of each range) against the torch twin's exact
    autograd gradient, for the smooth outputs, at three interior strokes (the stencil's
    truncation error is about 1e-3^2 of the curvature: within 1e-4). The work outputs are
    only piecewise smooth (docs/torch_model.md), so they are left out here."""
    from frog_env.torch_model import load_torch_model

    strokes = np.array([(0.55, 42.0, 0.12), (0.3, 25.0, -0.2), (0.7, 50.0, 0.3)])
    x = torch.tensor(strokes, dtype=torch.float64, requires_grad=True)
    res = load_torch_model().simulate(*x.T, work=False)
    for reward in ("peak_velocity", "glide_velocity", "distance"):
        (exact,) = torch.autograd.grad(res[reward].sum(), x, retain_graph=True)
        env = one_stroke_env(reward)
        low, high = optimize.stroke_box(env)
        span = high - low
        stencil = optimize._stencil(3, optimize.STEP)
        points = low + span * ((strokes - low) / span)[:, None, :] + span * stencil
        values = optimize.episode_objective(env)(points.reshape(-1, 3)).reshape(3, -1)
        _, gradient, _ = optimize._derivatives(values, 3, optimize.STEP)
        np.testing.assert_allclose(gradient / span, exact.numpy(), rtol=1e-4, err_msg=reward)


def test_evaluate_searches_the_constant_strokes_of_multi_stroke_episodes():
    """The best constant stroke and glide of the rhythm task (5 strokes, D / T): no point
    of a grid over the same box beats it."""
    env = one_stroke_env("distance_per_time", strokes=5, glide_action=True, max_glide=0.5)
    found = optimize.episode_optimum(env, starts=3, grid=(9, 9, 5, 9))
    assert set(found["stroke"]) == {"trans", "rot", "phase", "glide"}
    assert found["ratio"] >= 1.0
    assert 0.0 <= found["stroke"]["glide"] <= 0.5


def test_optimize_cli_prints_the_optimum_and_its_grid(capsys):
    assert main(["optimize", "--reward", "glide_velocity", "--fixed-phase", "0", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["stroke"] == {"trans": 0.8, "rot": 60.0, "phase": 0.0}
    assert printed["ratio"] == pytest.approx(1.0, rel=1e-12)
    assert main(["optimize", "--reward", "target_speed", "--quiet"]) == 0
    assert "gradient - grid" in capsys.readouterr().out  # a reward whose best is 0


def test_optimize_rejects_bad_arguments(capsys):
    assert main(["optimize", "--reward", "speed"]) == 2
    assert "reward must be one of" in capsys.readouterr().err
    assert main(["optimize", "--reward", "distance", "--fixed-phase", "0.9"]) == 2
    assert main(["optimize", "--reward", "distance", "--starts", "0"]) == 2
    assert frog_env  # the package stays importable beside the torch tools
