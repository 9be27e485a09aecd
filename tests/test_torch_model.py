"""The torch twin (frog_env.torch_model) against the compiled kernel, scipy and calculus."""

import subprocess
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import frog_env  # noqa: E402
from frog_env.model import SUMMARY_FIELDS  # noqa: E402
from frog_env.research.sweeps import PAPER_STROKES, paper_strokes  # noqa: E402
from frog_env.torch_model import PARAMETERS, load_torch_model  # noqa: E402
from frog_env.torch_model.dynamics import prescribed_foot, rk4_step  # noqa: E402
from frog_env.torch_model.hydrodynamics import linear_width_moments  # noqa: E402

torch.set_num_threads(1)
READINGS = ("absolute", "net")  # readings.work (docs/model.md §5.5)
# Every reading switch of the config, each against the shipped readings (docs/model.md).
SWITCHES = {
    "shipped": {},
    "work net": {"readings": {"work": "net"}},
    "widths full": {"readings": {"widths": "full"}},
    "eq1_feet both_feet": {"readings": {"eq1_feet": "both_feet"}},
    "rotational_added_mass strip": {"readings": {"rotational_added_mass": "strip"}},
    "segment_inertia paper": {"leg": {"segment_inertia": "paper"}},
    "velocity_reference body": {"readings": {"velocity_reference": "body"}},
}
AGREEMENT = 1e-9  # relative to max(|kernel value|, 1e-3 x the field's largest |value|)


@pytest.fixture(scope="module", params=list(SWITCHES))
def pair(request):
    """The compiled model and the twin under one reading switch."""
    config = SWITCHES[request.param]
    return frog_env.load_model(config), load_torch_model(config)


@pytest.fixture(scope="module")
def twin():
    return load_torch_model()


def assert_agrees(expected, got, name, rel=AGREEMENT, abs_=1e-15):
    """Each value within rel of the kernel's, relative to the larger of |value| and 1e-3 of
    the field's largest |value| over the batch (a field's near-zero values carry the
    round-off of its large ones), or within abs_ (SI units: a field that is zero but for
    round-off, such as the rotational added-mass impulse of a stroke without rotation)."""
    expected, got = np.atleast_1d(expected), np.atleast_1d(got.detach().numpy())
    scale = np.maximum(np.abs(expected), 1e-3 * np.abs(expected).max())
    bad = np.abs(expected - got) > np.maximum(rel * scale, abs_)
    assert not bad.any(), (
        f"{name}: {bad.sum()} strokes disagree, e.g. kernel "
        f"{expected[bad][0]!r} torch {got[bad][0]!r}"
    )


def random_strokes(n, seed=0):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(0.0, 0.8, n),
        rng.uniform(0.0, 60.0, n),
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(-0.3, 1.2, n),
    )


def test_every_summary_agrees_with_the_kernel_on_random_strokes(pair):
    model, twin = pair
    strokes = random_strokes(600)
    expected = model.simulate(*strokes, series=False)
    got = twin.simulate(*(torch.tensor(x) for x in strokes))
    for name in SUMMARY_FIELDS:
        assert_agrees(expected[name], got[name], name)
    without_work = twin.simulate(*(torch.tensor(x) for x in strokes), work=False)
    assert "joint_work" not in without_work
    for name in ("peak_velocity", "glide_velocity", "distance", "impulse_drag"):
        assert_agrees(expected[name], without_work[name], name)


def test_the_body_reading_moves_the_reported_velocity_only():
    """readings.velocity_reference: body reports v - P_legs / m (§4.5): the peak and glide
    velocity change, the COM's distance, thrust and work do not. The legs swing aft
    relative to the body through the stroke (P_legs < 0), so the body point runs ahead of
    the COM: a higher peak and glide velocity."""
    strokes = [torch.tensor(x) for x in random_strokes(50, seed=5)]
    com = load_torch_model({"readings": {"velocity_reference": "com"}}).simulate(*strokes)
    body = load_torch_model(SWITCHES["velocity_reference body"]).simulate(*strokes)
    for name in ("distance", "impulse_total", "peak_thrust", "joint_work"):
        torch.testing.assert_close(com[name], body[name], rtol=1e-14, atol=0.0)
    assert (body.peak_velocity > com.peak_velocity).all()
    assert (body.glide_velocity > com.glide_velocity).all()
    torch.testing.assert_close(body.end_velocity, com.glide_velocity, rtol=1e-14, atol=0.0)


def test_every_summary_agrees_with_the_kernel_on_the_paper_strokes(pair):
    model, twin = pair
    names, expected = paper_strokes(model)
    s = model.config.stroke
    fractions = torch.tensor([PAPER_STROKES[n] for n in names], dtype=torch.float64)
    got = twin.simulate(
        fractions[:, 0] * s.max_translational_velocity, fractions[:, 1] * s.max_rotational_velocity
    )
    for name in SUMMARY_FIELDS:
        assert_agrees(expected[name], got[name], name)


def test_absolute_and_net_readings_hold_together():
    """Absolute joint work bounds the net and the positive work; net is their signed sum."""
    strokes = [torch.tensor(x) for x in random_strokes(200, seed=3)]
    absolute = load_torch_model({"readings": {"work": "absolute"}}).simulate(*strokes)
    net = load_torch_model({"readings": {"work": "net"}}).simulate(*strokes)
    for j in ("hip", "knee", "ankle"):
        assert (absolute[f"joint_work_{j}"] >= torch.abs(net[f"joint_work_net_{j}"]) - 1e-15).all()
        torch.testing.assert_close(net[f"joint_work_{j}"], absolute[f"joint_work_{j}"])
    assert (absolute.joint_work >= absolute.joint_work_positive - 1e-15).all()
    assert (absolute.joint_work_positive >= net.joint_work).all()
    torch.testing.assert_close(net.joint_work, net.joint_work_net)
    # |COM work| under the absolute reading bounds the net reading's, |mean F| <= mean |F|,
    # up to the two quadratures' difference (Simpson on |F|, RK4 on F).
    assert (torch.abs(absolute.com_work) >= torch.abs(net.com_work) * (1 - 1e-5)).all()


def test_blade_element_integral_is_exact_across_the_zero_of_q():
    """int_0^c w q|q| dr against scipy's adaptive quadrature split at r*, and its
    derivative in v_n against the analytic 2 int w |q| dr (continuous across q = 0)."""
    from scipy.integrate import quad

    a, b, c = 0.004, 0.016, 0.034
    for v_n, omega in ((0.3, -20.0), (-0.2, 30.0), (0.5, 10.0), (0.0, 25.0), (-0.4, 0.0)):
        v = torch.tensor(v_n, dtype=torch.float64, requires_grad=True)
        (value,) = linear_width_moments(
            v, torch.tensor(omega, dtype=torch.float64), a, (b - a) / c, c, (0,), 2
        )
        (slope,) = torch.autograd.grad(value, v)
        points = [-v_n / omega] if omega and 0 < -v_n / omega < c else None

        def integrand(r, v_n=v_n, omega=omega, power=2):
            q = v_n + omega * r
            return (a + (b - a) * r / c) * (q * abs(q) if power == 2 else 2.0 * abs(q))

        expected = quad(integrand, 0, c, points=points, epsabs=1e-15)[0]
        expected_slope = quad(integrand, 0, c, args=(v_n, omega, 1), points=points, epsabs=1e-15)[0]
        assert value.item() == pytest.approx(expected, rel=1e-12, abs=1e-18)
        assert slope.item() == pytest.approx(expected_slope, rel=1e-12, abs=1e-18)


STROKE = (0.55, 42.0, 0.12, 0.15)  # an interior stroke: its peak lies between samples
GRADIENT_OUTPUTS = (
    "peak_velocity",
    "glide_velocity",
    "distance",
    "com_work",
    "joint_work",
    "efficiency",
    "peak_thrust",
    "impulse_drag",
)
GRADIENT_PARAMETERS = {
    "foot.length": ("foot", "length"),
    "foot.drag_coefficient": ("foot", "drag_coefficient"),
    "foot.tip_half_width": ("foot", "tip_half_width"),
    "body.mass": ("body", "mass"),
    "body.frontal_area": ("body", "frontal_area"),
    "stroke.duration": ("stroke", "duration"),
    "leg.thigh_length": ("leg", "thigh_length"),
    "leg.foot_mass": ("leg", "foot_mass"),
}


@pytest.mark.parametrize("reading", READINGS)
def test_gradients_agree_with_central_differences_of_the_kernel(reading):
    model = frog_env.load_model({"readings": {"work": reading}})
    twin = load_torch_model({"readings": {"work": reading}})
    inputs = [torch.tensor(x, dtype=torch.float64, requires_grad=True) for x in STROKE]
    for key in GRADIENT_PARAMETERS:
        twin.params[key].requires_grad_()
    res = twin.simulate(*inputs)
    wrt = inputs + [twin.params[k] for k in GRADIENT_PARAMETERS]
    grads = {
        name: [
            0.0 if g is None else g
            for g in torch.autograd.grad(res[name], wrt, retain_graph=True, allow_unused=True)
        ]
        for name in GRADIENT_OUTPUTS
    }

    def kernel(m, x):
        r = m.simulate(*x, series=False)
        return {name: float(r[name]) for name in GRADIENT_OUTPUTS}

    def check(i, plus, minus, step, what):
        for name in GRADIENT_OUTPUTS:
            fd = (plus[name] - minus[name]) / (2 * step)
            got = float(grads[name][i])
            assert got == pytest.approx(fd, rel=1e-4, abs=1e-11 * abs(res[name].item()) / step), (
                f"d {name} / d {what}: torch {got!r}, central difference {fd!r}"
            )

    for i, name in enumerate(("trans", "rot", "phase", "v0")):
        step = 1e-5 * max(1.0, abs(STROKE[i]))
        up, down = list(STROKE), list(STROKE)
        up[i] += step
        down[i] -= step
        check(i, kernel(model, up), kernel(model, down), step, name)
    for j, (key, (section, field)) in enumerate(GRADIENT_PARAMETERS.items()):
        value = getattr(getattr(model.config, section), field)
        step = 1e-5 * value
        plus = kernel(model.with_overrides({section: {field: value + step}}), STROKE)
        minus = kernel(model.with_overrides({section: {field: value - step}}), STROKE)
        check(4 + j, plus, minus, step, key)


@pytest.mark.slow
def test_peak_gradient_is_the_velocity_gradient_at_the_peak_time(twin):
    """At an interior peak dv/dt = 0, so d peak / d theta = (dv/d theta)(t*): the COM's
    velocity, which the RK4 below integrates."""
    rot = torch.tensor(STROKE[1], dtype=torch.float64, requires_grad=True)
    area = twin.params["foot.tip_half_width"].detach().clone().requires_grad_()
    model = load_torch_model({"readings": {"velocity_reference": "com"}})
    model.params["foot.tip_half_width"] = area
    res = model.simulate(STROKE[0], rot, STROKE[2], STROKE[3], steps=80)
    t_star = res.peak_velocity_time.item()
    assert 0.1 < t_star / model.config.stroke.duration < 0.9
    peak_grads = torch.autograd.grad(res.peak_velocity, (rot, area))
    # v(t*) by RK4 from 0 to t* (fine steps), differentiated at the fixed time t*.
    p = model.equation_params()
    stroke = (
        torch.tensor([STROKE[0]], dtype=torch.float64),
        rot.reshape(1),
        torch.tensor([np.pi * STROKE[2]], dtype=torch.float64),
    )
    y = torch.cat(
        (torch.tensor([[STROKE[3]]], dtype=torch.float64), torch.zeros(6, 1, dtype=torch.float64))
    )
    n = 400
    for k in range(n):
        times = torch.tensor([k, k + 0.5, k + 1.0], dtype=torch.float64)[:, None] * (t_star / n)
        foot = prescribed_foot(times, stroke, p)
        y = rk4_step(y, t_star / n, foot.at(0), foot.at(1), foot.at(2), p)
    assert y[0, 0].item() == pytest.approx(res.peak_velocity.item(), rel=1e-8)
    at_peak = torch.autograd.grad(y[0, 0], (rot, area))
    for got, expected in zip(peak_grads, at_peak, strict=True):
        assert got.item() == pytest.approx(expected.item(), rel=1e-6)
    # The peak's time moves with the stroke: the identity is not the trivial one.
    assert (
        abs(
            torch.autograd.grad(
                model.simulate(STROKE[0], rot, STROKE[2], STROKE[3]).peak_velocity_time, rot
            )[0].item()
        )
        > 1e-6
    )


def test_torch_and_kernel_converge_to_solve_ivp_as_steps_rise(model):
    strokes = [(0.8, 60.0, 0.0, 0.0), (0.3, 50.0, -0.3, 0.4), (0.7, 10.0, 0.2, 0.0)]
    errors = {}
    for steps in (24, 48, 96):
        twin = load_torch_model({"numerics": {"steps": steps}})
        kernel = frog_env.load_model({"numerics": {"steps": steps}})
        for i, stroke in enumerate(strokes):
            reference = model.simulate_reference(*stroke)
            got, compiled = twin.simulate(*stroke), kernel.simulate(*stroke, series=False)
            for name in ("peak_velocity", "glide_velocity", "distance"):
                assert got[name].item() == pytest.approx(
                    float(compiled[name]), rel=1e-12, abs=1e-15
                )
                errors.setdefault((i, name), []).append(abs(got[name].item() - reference[name]))
    for key, (e24, e48, e96) in errors.items():
        assert e96 < e48 < e24 or e96 < 1e-9, f"{key}: errors {e24:.2e} {e48:.2e} {e96:.2e}"
        assert e96 < 1e-6, key


def test_bad_inputs_get_one_line_errors(twin):
    with pytest.raises(ValueError, match=r"phase .*got 1.5"):
        twin.simulate(0.5, 30.0, 1.5)
    with pytest.raises(ValueError, match="rot must be finite"):
        twin.simulate(0.5, float("nan"))
    with pytest.raises(ValueError, match="do not broadcast"):
        twin.simulate(torch.zeros(2), torch.zeros(3))
    with pytest.raises(ValueError, match="leaves the leg's reach"):
        twin.simulate(3.0, 30.0)
    with pytest.raises(ValueError, match="steps must be"):
        twin.simulate(0.5, 30.0, steps=7)


def test_batched_shapes_broadcast(twin):
    res = twin.simulate(
        torch.linspace(0, 0.8, 3, dtype=torch.float64)[:, None],
        torch.linspace(0, 60, 4, dtype=torch.float64),
    )
    assert res.peak_velocity.shape == (3, 4) and res.velocity.shape == (3, 4, twin.steps + 1)
    one = twin.simulate(0.4, 40.0)
    assert res.peak_velocity[1, 2].item() == pytest.approx(one.peak_velocity.item(), rel=1e-14)


def test_import_frog_env_does_not_import_torch():
    code = "import sys, frog_env, frog_env.cli; sys.exit('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no GPU")
def test_runs_on_cuda(twin):
    on_gpu = twin.to("cuda").simulate(0.6, 40.0)
    assert on_gpu.peak_velocity.device.type == "cuda"
    assert on_gpu.peak_velocity.item() == pytest.approx(
        twin.simulate(0.6, 40.0).peak_velocity.item(), rel=1e-12
    )


def drawn_parameters(twin, n, seed):
    """Per-stroke values of every parameter of PARAMETERS, each within 10 % of the shipped
    value (the ankle's start positions within 1 mm), and the config overrides of each."""
    rng = np.random.default_rng(seed)
    values = {}
    for key in PARAMETERS:
        shipped = float(twin.params[key])
        values[key] = (
            shipped + 1e-3 * rng.uniform(-1, 1, n)
            if key.startswith("leg.ankle_start")
            else shipped * rng.uniform(0.9, 1.1, n)
        )
    overrides = []
    for i in range(n):
        override = {}
        for key, v in values.items():
            section, field = key.split(".")
            override.setdefault(section, {})[field] = float(v[i])
        overrides.append(override)
    return values, overrides


@pytest.mark.parametrize("switch", ["shipped", "velocity_reference body"])
def test_per_stroke_parameters_agree_with_a_model_built_for_each_stroke(switch):
    """simulate(params=...) with every parameter drawn per stroke, against the compiled
    model configured with each stroke's own values."""
    twin = load_torch_model(SWITCHES[switch])
    n = 8
    values, overrides = drawn_parameters(twin, n, seed=7)
    trans, rot, phase, v0 = random_strokes(n, seed=8)
    trans = 0.7 * trans  # within reach of every drawn leg
    got = twin.simulate(
        trans, rot, phase, v0, params={k: torch.tensor(v) for k, v in values.items()}
    )
    for i, override in enumerate(overrides):
        model = frog_env.load_model(frog_env.config.load_config(override, base=twin.config))
        expected = model.simulate(trans[i], rot[i], phase[i], v0[i], series=False)
        for name in SUMMARY_FIELDS:
            e, g = float(expected[name]), got[name][i].item()
            assert g == pytest.approx(e, rel=AGREEMENT, abs=1e-15), (i, name)
    assert got.t.shape == (n, twin.steps + 1)  # the per-stroke duration's own time grid
    assert got.t[:, -1].numpy() == pytest.approx(values["stroke.duration"], rel=1e-14)


def test_per_stroke_parameters_broadcast_and_differentiate(twin):
    """A parameter given per stroke broadcasts with the strokes; its gradient, per stroke,
    sums to the gradient with respect to the shared parameter."""
    length = twin.params["foot.length"].detach() * torch.tensor(
        [0.95, 1.0, 1.05], dtype=torch.float64
    )
    length.requires_grad_()
    res = twin.simulate(
        torch.tensor([[0.3], [0.6]], dtype=torch.float64), 40.0, params={"foot.length": length}
    )
    assert res.peak_velocity.shape == (2, 3)
    one = twin.simulate(0.6, 40.0, params={"foot.length": length[2].item()})
    assert res.peak_velocity[1, 2].item() == pytest.approx(one.peak_velocity.item(), rel=1e-14)
    (per_stroke,) = torch.autograd.grad(res.peak_velocity[:, 1].sum(), length)
    assert per_stroke[0] == 0.0 and per_stroke[2] == 0.0
    shared = load_torch_model()
    shared.params["foot.length"].requires_grad_()
    both = shared.simulate(torch.tensor([0.3, 0.6], dtype=torch.float64), 40.0)
    (expected,) = torch.autograd.grad(both.peak_velocity.sum(), shared.params["foot.length"])
    assert per_stroke[1].item() == pytest.approx(expected.item(), rel=1e-12)


def test_bad_per_stroke_parameters_get_one_line_errors(twin):
    with pytest.raises(ValueError, match=r"foot\.length must be > 0 \(got -0\.01\) at stroke 1"):
        twin.simulate(0.5, 30.0, params={"foot.length": np.array([0.03, -0.01])})
    with pytest.raises(ValueError, match=r"body\.mass must be finite .* at stroke 0"):
        twin.simulate(0.5, 30.0, params={"body.mass": float("nan")})
    with pytest.raises(ValueError, match="'foot.width' is not a parameter"):
        twin.simulate(0.5, 30.0, params={"foot.width": 0.01})
    with pytest.raises(ValueError, match="do not broadcast"):
        twin.simulate(torch.zeros(2), 30.0, params={"body.mass": torch.ones(3)})


@pytest.mark.parametrize("switch", ["shipped", "velocity_reference body"])
def test_per_stroke_parameters_agree_with_the_kernels_own(switch):
    """The same `params` given to the compiled model's `simulate` (issue 24) and to the
    twin's: every parameter of PARAMETERS drawn per stroke, every summary to 1e-9."""
    import inspect

    model = frog_env.load_model(SWITCHES[switch])
    if "params" not in inspect.signature(model.simulate).parameters:
        pytest.skip("the compiled model takes no per-stroke params yet")
    twin = load_torch_model(SWITCHES[switch])
    values, _ = drawn_parameters(twin, 40, seed=9)
    trans, rot, phase, v0 = random_strokes(40, seed=10)
    expected = model.simulate(0.7 * trans, rot, phase, v0, series=False, params=values)
    got = twin.simulate(
        0.7 * trans, rot, phase, v0, params={k: torch.tensor(v) for k, v in values.items()}
    )
    for name in SUMMARY_FIELDS:
        assert_agrees(expected[name], got[name], name)
