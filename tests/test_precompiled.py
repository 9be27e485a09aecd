"""The ahead-of-time kernels (frog_env.compile.precompiled) are numba's JIT builds to the bit."""

import numpy as np
import pytest

import frog_env
from frog_env.compile import precompiled
from frog_env.env import rules
from frog_env.env.rewards import REWARD_NAMES
from frog_env.kernel import integrator

# Every entry point built at install: the kernel's and the env's.
ENTRY_POINTS = {**integrator.ahead_of_time(), **rules.ahead_of_time()}


def test_the_installed_package_runs_its_ahead_of_time_kernels():
    """`pip install` built them from these sources (else a fresh install compiles for
    20-40 s before its first step)."""
    assert precompiled.in_use()


def _builds(name):
    jit_build, _ = ENTRY_POINTS[name]
    aot_build = precompiled.entry(name, None)
    assert aot_build is not None and aot_build is not jit_build
    return aot_build, jit_build


def _assert_same_bits(a, b):
    if isinstance(a, tuple):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _assert_same_bits(x, y)
    else:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b), strict=True)


@pytest.mark.parametrize("overrides", [{}, {"readings": {"velocity_reference": "body"}}])
@pytest.mark.parametrize("with_work", [True, False])
def test_integrate_serial(overrides, with_work):
    aot_build, jit_build = _builds("integrate_serial")
    model = frog_env.load_model(overrides) if overrides else frog_env.load_model()
    rng = np.random.default_rng(7)
    n = integrator.PARALLEL_MIN_STROKES - 1  # the largest batch the serial build takes
    low, high = model.operating_range()["trans"]
    trans = rng.uniform(low, 0.3 * high, n)  # within the leg's reach, for the work
    rot = rng.uniform(*model.operating_range()["rot"], n)
    phi = np.pi * rng.uniform(-1.0, 1.0, n)
    v0 = rng.uniform(-0.5, 2.0, n)
    for strokes in ((trans, rot, phi, v0), (trans[:1], rot[:1], phi[:1], v0[:1])):
        p_values, lp_values = tuple(model.params), tuple(model.leg_params)
        args = (*strokes, p_values, lp_values, None, None, 40, True, with_work, 1)
        _assert_same_bits(aot_build(*args), jit_build(*args))


def test_stroke_of_action():
    aot_build, jit_build = _builds("stroke_of_action")
    rng = np.random.default_rng(8)
    for action_rules in ((1.5, 90.0, np.nan, np.nan, 0.1), (1.5, 90.0, 0.2, 2.0, 0.0)):
        for action in rng.uniform(-1.5, 1.5, (200, 4)):
            _assert_same_bits(aot_build(*action, action_rules), jit_build(*action, action_rules))


def test_after_stroke_for_every_reward():
    aot_build, jit_build = _builds("after_stroke")
    p_values = tuple(frog_env.load_model().params)
    rng = np.random.default_rng(9)
    for code in range(len(REWARD_NAMES)):
        for strokes_done in (0, 1, 2):
            stroke = tuple(rng.uniform(0.05, 1.0, 6))
            episode = tuple(rng.uniform(0.0, 1.0, 3))
            task = (3, code, 0.5, 0.3, 0.01, 0.2)
            glide_time = float(rng.uniform(0.0, 0.5))
            results = []
            for build in (aot_build, jit_build):
                obs = np.zeros((2, 4), dtype=np.float32)
                results.append(
                    (build(strokes_done, glide_time, stroke, episode, task, p_values, obs, 1), obs)
                )
            _assert_same_bits(*results)


def test_first_observations():
    aot_build, jit_build = _builds("first_observations")
    speeds = np.random.default_rng(10).uniform(-20.0, 20.0, 50)
    _assert_same_bits(aot_build(speeds), jit_build(speeds))


def test_simulate_batch_takes_other_dtypes_and_views_as_float64(model):
    """The kernel reads C-contiguous float64 (the ahead-of-time build without checking):
    `simulate_batch` copies other inputs to it, so they mean what their values say."""
    rng = np.random.default_rng(11)
    strokes = np.stack(
        [rng.uniform(0.2, 1.0, 6), rng.uniform(10.0, 80.0, 6), np.zeros(6), np.zeros(6)]
    )
    expected = model.simulate_batch(*strokes).columns()["peak_velocity"]
    as_float32 = strokes.astype(np.float32).astype(np.float64)
    for given, wanted in (
        (strokes.astype(np.float32), model.simulate_batch(*as_float32)),
        (np.repeat(strokes, 2, axis=1)[:, ::2], None),  # strided views of the same strokes
    ):
        got = model.simulate_batch(*given).columns()["peak_velocity"]
        want = expected if wanted is None else wanted.columns()["peak_velocity"]
        np.testing.assert_array_equal(got, want)
    integers = np.stack([np.ones(3, int), np.full(3, 50), np.zeros(3, int), np.zeros(3, int)])
    np.testing.assert_array_equal(
        model.simulate_batch(*integers).columns()["peak_velocity"],
        model.simulate_batch(*integers.astype(float)).columns()["peak_velocity"],
    )


STAND_INS = """
import copy, pickle
import numpy as np
from frog_env.compile import jit
from frog_env.env import rules
from frog_env.env.rewards import REWARD_NAMES
assert isinstance(rules.first_observations, jit.LazyDispatcher)
speeds = np.array([0.5, 20.0])
for clone in (copy.deepcopy(rules.first_observations),
              pickle.loads(pickle.dumps(rules.first_observations))):
    print(clone(speeds).tolist())
"""


def test_a_compiled_function_before_numba_is_imported_copies_and_pickles():
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", STAND_INS], capture_output=True, text=True, check=True
    ).stdout.split("\n")
    row = str(rules.first_observations(np.array([0.5, 20.0])).tolist())
    assert out[:2] == [row, row]
