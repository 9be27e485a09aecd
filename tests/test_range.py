"""The validated operating range: inputs outside it, non-numeric or subnormal inputs and
non-finite results are one-line errors naming the value; inside it, results are finite and
agree with solve_ivp (docs/numerics.md §8)."""

import numpy as np
import pytest


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            dict(trans="0.8", rot=1.0),
            "trans must be a real number or an array of real numbers (got '0.8')",
        ),
        (
            dict(trans=True, rot=1.0),
            "trans must be a real number or an array of real numbers (got True)",
        ),
        (dict(trans=0.1, rot=np.datetime64("2020-01-01")), "rot must be a real number"),
        (
            dict(trans=10**400, rot=1.0),
            "trans must be a real number or an array of real numbers (got 1000",
        ),
        (dict(trans=0.1, rot=1.0, v0=1j), "v0 must be a real number"),
        (
            dict(trans=0.0, rot=2.2e-309),
            "rot must be 0 or at least 2.23e-308 in magnitude (got the subnormal 2.2e-309)",
        ),
        (dict(trans=np.array([0.1, 5e-320]), rot=1.0), "trans must be 0 or at least 2.23e-308"),
        (
            dict(trans=0.8, rot=60.0, v0=100.0),
            "v0=100 m/s is outside the validated operating range [{v0}] m/s",
        ),
        (
            dict(trans=0.1, rot=np.array([1.0, 1000.0])),
            "rot=1000 rad/s is outside the validated operating range [{rot}] rad/s (the",
        ),
        (
            dict(trans=-0.1, rot=1.0),
            "trans=-0.1 m/s is outside the validated operating range [{trans}] m/s",
        ),
    ],
)
def test_bad_or_out_of_range_inputs_are_named(model, kwargs, message):
    """Range errors quote the limits of `operating_range()` (they move with the config)."""
    limits = {
        name: f"{low:.4g}, {high:.4g}" for name, (low, high) in model.operating_range().items()
    }
    with pytest.raises(ValueError) as err:
        model.simulate(**kwargs)
    assert message.format(**limits) in str(err.value)
    assert "\n" not in str(err.value)


def test_the_range_scales_with_the_step(com_model):
    """More steps, a proportionally wider range per step (80 steps admit twice the start
    speed and foot speed); the rotation amplitude's bound pi does not depend on the step."""
    fine = com_model.with_overrides({"numerics": {"steps": 80}})
    coarse_range, fine_range = com_model.operating_range(), fine.operating_range()
    for name in ("trans", "v0"):
        np.testing.assert_allclose(fine_range[name], np.multiply(coarse_range[name], 2.0))
    duration = com_model.config.stroke.duration
    assert fine_range["rot"][1] == coarse_range["rot"][1] == pytest.approx(np.pi**2 / 2 / duration)
    assert np.isfinite(fine.simulate(6.0, 90.0, v0=9.0, series=False, work=False).peak_velocity)
    with pytest.raises(ValueError, match="v0=9 m/s is outside"):
        com_model.simulate(0.8, 60.0, v0=9.0)


def test_edges_of_the_range_agree_with_solve_ivp(com_model):
    """The range's far corners (foot fastest, start speed at both ends) within 1e-5: peak and
    glide velocity relative to themselves, distance relative to the body's largest travel
    at its fastest over the stroke (a corner's forward and backward motion can cancel to a
    fraction of a millimetre, where a relative error means nothing)."""
    limits = com_model.operating_range()
    trans, rot, (v_low, v_high) = limits["trans"][1], limits["rot"][1], limits["v0"]
    for stroke in [
        (trans, rot, 0.5, v_low),
        (trans, rot, -1.0, v_high),
        (0.0, rot, 1.0, v_low),
        (trans, 0.0, 0.0, v_high),
    ]:
        res = com_model.simulate(*stroke, series=False, work=False)
        ref = com_model.simulate_reference(*stroke)
        travel = max(abs(ref["peak_velocity"]), abs(stroke[3])) * com_model.config.stroke.duration
        scale = {
            "peak_velocity": abs(ref["peak_velocity"]),
            "glide_velocity": abs(ref["glide_velocity"]),
            "distance": travel,
        }
        for key, size in scale.items():
            assert abs(res[key] - ref[key]) <= 1e-5 * size, (stroke, key)


def test_a_non_finite_result_is_an_error_naming_the_stroke(model):
    """A configuration that passes validation but defeats the integrator (a foot drag
    coefficient of 1e6 makes the equation stiff) is refused, never returned."""
    stiff = model.with_overrides({"foot": {"drag_coefficient": 1e6}})
    with pytest.raises(
        ValueError,
        match=r"stroke trans=0.1 m/s, rot=0.5 rad/s, phase=0, v0=0 m/s: "
        r"the integrator's result is not finite",
    ):
        stiff.simulate(np.array([0.1, 0.2]), 0.5)


def test_tiny_strokes_are_finite(model):
    """The smallest normal inputs: no overflow in the blade-element integral's split."""
    res = model.simulate(np.array([0.0, 3e-308, 1e-300]), np.array([3e-308, 0.0, 1e-300]))
    for name in res.keys():
        assert np.all(np.isfinite(res[name])), name


def test_empty_batch_with_series(model):
    res = model.simulate(np.array([]), np.array([]))
    assert res.peak_velocity.shape == (0,) and res.velocity.shape == (0, model.steps + 1)
    assert res.summary.__self__ is res


def test_every_key_reads_as_an_item(model):
    res = model.simulate(0.5, 30.0)
    for name in res.keys():
        np.testing.assert_array_equal(res[name], getattr(res, name))
    assert res["t"].shape == (model.steps + 1,)
