"""Physical parameters per stroke (`simulate(..., params=...)`): a batch whose strokes have
parameters of their own gives, stroke by stroke, what a model made from each stroke's own
configuration gives; bad values, out-of-range strokes and unreachable ankles are named by
key and index."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from frog_env import config as frog_config
from frog_env.kernel import integrator
from frog_env.model import StrokeParameters

# Keys whose default is 0 (or may be, and may be negative) are moved by an offset, the others
# scaled; each within a band that keeps the strokes below inside the operating range and the
# leg's reach.
OFFSETS = {
    "stroke.lateral_ratio": (0.0, 0.3),
    "leg.ankle_start_forward": (-0.004, 0.004),
    "leg.ankle_start_lateral": (-0.004, 0.004),
}
SCALE = (0.8, 1.25)
READINGS = [
    {},
    {
        "readings": {
            "widths": "full",
            "eq1_feet": "both_feet",
            "rotational_added_mass": "strip",
            "work": "net",
        }
    },
    {"readings": {"velocity_reference": "body"}, "leg": {"segment_inertia": "paper"}},
]


def _own_model(model, values):
    """The model made from `model`'s configuration with `values` (key -> float)."""
    overrides = {}
    for key, value in values.items():
        section, name = key.split(".")
        overrides.setdefault(section, {})[name] = float(value)
    return model.with_overrides(overrides)


def _draw(model, rng, n):
    """n random strokes and a full set of parameters for each (key -> (n,))."""
    defaults = frog_config.physical_values(model.config)
    params = {}
    for key, default in defaults.items():
        if key in OFFSETS:
            params[key] = default + rng.uniform(*OFFSETS[key], n)
        else:
            params[key] = default * rng.uniform(*SCALE, n)
    strokes = (
        rng.uniform(0.0, 0.8, n),
        rng.uniform(0.0, 60.0, n),
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(-0.3, 1.0, n),
    )
    return strokes, params


def _assert_each_stroke_is_its_own_models(model, strokes, params, series):
    batch = model.simulate(*strokes, params=params, series=series)
    for i in range(len(strokes[0])):
        own = _own_model(model, {key: values[i] for key, values in params.items()})
        alone = own.simulate(*(float(x[i]) for x in strokes), series=series)
        for name in alone.keys():
            got = batch[name] if name == "t" and batch.t.ndim == 1 else batch[name][i]
            np.testing.assert_allclose(got, alone[name], rtol=1e-12, atol=1e-300, err_msg=name)
        for key, values in params.items():
            assert batch[key][i] == values[i]


@pytest.mark.slow
@pytest.mark.parametrize("readings", READINGS)
@settings(max_examples=8)
@given(seed=st.integers(0, 2**32 - 1))
def test_each_stroke_agrees_with_a_model_of_its_own_parameters(model, readings, seed):
    """Every physical key drawn at random for every stroke: summaries and time series to
    1e-12 of the stroke simulated alone by a model made for its own configuration, under
    each reading that enters the derived parameters."""
    base = model.with_overrides(readings) if readings else model
    strokes, params = _draw(base, np.random.default_rng(seed), 5)
    _assert_each_stroke_is_its_own_models(base, strokes, params, series=True)


@pytest.mark.slow
def test_the_threaded_kernel_gives_each_stroke_its_own_parameters(model):
    """A batch big enough for the threaded kernel, every key varying."""
    rng = np.random.default_rng(3)
    n = integrator.PARALLEL_MIN_STROKES + 5
    strokes, params = _draw(model, rng, n)
    batch = model.simulate(*strokes, params=params, series=False)
    for i in rng.choice(n, 6, replace=False):
        own = _own_model(model, {key: values[i] for key, values in params.items()})
        alone = own.simulate(*(float(x[i]) for x in strokes), series=False)
        for name in alone.keys():
            got = alone[name] if name == "t" else batch[name][i]
            np.testing.assert_allclose(got, alone[name], rtol=1e-12, atol=1e-300, err_msg=name)


def test_a_few_strokes_agree_with_their_own_models(model):
    strokes, params = _draw(model, np.random.default_rng(1), 3)
    _assert_each_stroke_is_its_own_models(model, strokes, params, series=True)


def test_parameters_broadcast_with_the_strokes(model):
    """A sweep of foot lengths times a sweep of strokes: the batch is their outer product,
    and a scalar value is one model's (the shared kernel)."""
    lengths = np.array([0.03, 0.035, 0.04])
    res = model.simulate(
        np.array([0.4, 0.8])[:, None], 60.0, params={"foot.length": lengths}, series=False
    )
    assert res.shape == (2, 3) and res["foot.length"].shape == (2, 3)
    for j, length in enumerate(lengths):
        own = model.with_overrides({"foot": {"length": float(length)}})
        alone = own.simulate(np.array([0.4, 0.8]), 60.0, series=False)
        np.testing.assert_array_equal(res.peak_velocity[:, j], alone.peak_velocity)
    one = model.simulate(0.8, 60.0, params={"foot.length": 0.035})
    two = model.with_overrides({"foot": {"length": 0.035}}).simulate(0.8, 60.0)
    assert one.peak_velocity == two.peak_velocity and one.t.shape == (model.steps + 1,)
    with pytest.raises(ValueError, match=r"do not broadcast together: strokes\(2,\), foot"):
        model.simulate(np.array([0.4, 0.8]), 60.0, params={"foot.length": lengths})


def test_a_varying_duration_gives_each_stroke_its_own_sample_times(model):
    durations = np.array([0.03, 0.05])
    res = model.simulate(0.8, 60.0, params={"stroke.duration": durations})
    assert res.t.shape == res.velocity.shape == (2, model.steps + 1)
    np.testing.assert_allclose(res.t[:, -1], durations, rtol=0, atol=0)
    steps = np.broadcast_to(durations[:, None] / model.steps, (2, model.steps))
    np.testing.assert_allclose(np.diff(res.t, axis=1), steps, rtol=1e-12)


@pytest.mark.parametrize(
    "params, message",
    [
        ({"foot.length": [0.03, 0.02, -0.01]}, r"foot.length\[2\] must be > 0 \(got -0.01\)"),
        ({"body.mass": [[0.02, np.nan]]}, r"body.mass\[0, 1\] must be finite \(got nan\)"),
        ({"foot.tip_half_width": -1.0}, r"foot.tip_half_width must be >= 0 \(got -1.0\)"),
        ({"foot.lenght": 0.03}, r"unknown physical key 'foot.lenght'"),
        ({"readings.widths": 1.0}, r"readings.widths holds for a whole model, not per stroke"),
        ({"numerics.steps": 80}, r"numerics.steps holds for a whole model"),
        ({"body.mass": [True, False]}, r"body.mass must be a number or an array of numbers"),
        ({"body.mass": "heavy"}, r"body.mass must be a number or an array of numbers"),
        ([("body.mass", 0.02)], r"params must be a mapping"),
    ],
)
def test_bad_parameters_are_named_by_key_and_index(model, params, message):
    with pytest.raises(ValueError, match=message) as err:
        model.simulate(0.5, 30.0, params=params)
    assert "\n" not in str(err.value)


def test_the_operating_range_is_each_strokes_own(com_model):
    """The step is each stroke's duration / steps: a foot speed inside the range of a short
    stroke is outside that of a long one, and the error names the stroke and its range."""
    (_, high), duration = com_model.operating_range()["trans"], com_model.config.stroke.duration
    trans = 0.9 * high  # inside at the com_model's duration
    durations = np.array([duration, 0.5 * duration, 2.0 * duration])
    long_high = high / 2.0
    with pytest.raises(ValueError) as err:
        com_model.simulate(trans, 0.0, params={"stroke.duration": durations}, work=False)
    assert f"trans[2]={trans:g} m/s is outside the validated operating range [0, " in str(err.value)
    assert f"{long_high:.4g}] m/s" in str(err.value)
    fine = com_model.simulate(trans, 0.0, params={"stroke.duration": durations[:2]}, work=False)
    assert np.all(np.isfinite(fine.peak_velocity))


def test_the_legs_reach_is_each_strokes_own(com_model):
    """A shank too short for the ankle's travel of the third stroke."""
    short = {"leg.shank_length": np.array([0.026, 0.026, 0.001])}
    with pytest.raises(ValueError, match=r"stroke\[2\] trans=0.8 m/s.*leaves the leg's reach"):
        com_model.simulate(0.8, 60.0, params=short)
    res = com_model.simulate(0.8, 60.0, params=short, work=False)
    assert np.all(np.isfinite(res.peak_velocity))


def test_a_non_finite_stroke_is_named_with_its_parameters(model):
    with pytest.raises(ValueError, match=r"stroke\[1\] .*foot.drag_coefficient=1e\+06: the"):
        model.simulate(0.1, 0.5, params={"foot.drag_coefficient": [2.0, 1e6]})


def test_simulate_batch_takes_parameters_made_once(model):
    """`stroke_parameters` made once and indexed gives what `simulate` gives the same
    strokes (the vector env's path)."""
    rng = np.random.default_rng(5)
    n = 10
    strokes = [rng.uniform(0.1, 0.8, n), rng.uniform(5.0, 60.0, n), np.zeros(n), np.zeros(n)]
    values = {"foot.length": rng.uniform(0.03, 0.045, n), "body.mass": rng.uniform(0.02, 0.03, n)}
    made = model.stroke_parameters(values)
    assert isinstance(made, StrokeParameters) and len(made) == n and not made.shared
    full = model.simulate(*strokes, params=values, series=False)
    batch = model.simulate_batch(*strokes, params=made).columns()
    np.testing.assert_array_equal(batch["peak_velocity"], full.peak_velocity)
    np.testing.assert_array_equal(batch["foot.length"], values["foot.length"])
    picked = np.array([7, 2, 3])
    part = model.simulate_batch(*(x[picked] for x in strokes), params=made[picked]).columns()
    np.testing.assert_array_equal(part["peak_velocity"], full.peak_velocity[picked])
    as_mapping = model.simulate_batch(*strokes, params=values).columns()
    np.testing.assert_array_equal(as_mapping["peak_velocity"], full.peak_velocity)
    with pytest.raises(ValueError, match=r"params and the batch do not broadcast together"):
        model.stroke_parameters(values, (n + 1,))


def test_readings_stay_the_models(model):
    """The width reading doubles the widths Eq. 1-2 take, per stroke as for the model."""
    full = model.with_overrides({"readings": {"widths": "full"}})
    widths = {"foot.base_half_width": [0.003, 0.004], "foot.tip_half_width": [0.012, 0.015]}
    res = full.simulate(0.5, 40.0, params=widths, series=False)
    for i in range(2):
        doubled = {key: 2.0 * values[i] for key, values in widths.items()}
        half = _own_model(model, doubled).simulate(0.5, 40.0, series=False, work=False)
        assert res.peak_velocity[i] == pytest.approx(half.peak_velocity, rel=1e-12)
