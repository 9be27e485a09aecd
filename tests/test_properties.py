"""Properties over random configs, CLI inputs and JSON: a clear one-line error or a valid
result, never a traceback, a NaN or a silent change of value. (Physics and env properties
are in test_physics.py and test_env.py.)"""

import json
import math
from contextlib import redirect_stderr, redirect_stdout
from io import StringIO

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from frog_env import ConfigError, io, load_config
from frog_env.cli import UsageError, build_parser, main

DEFAULTS = load_config().to_dict()
KEYS = [(section, key) for section, values in DEFAULTS.items() for key in values]
NUMBER_KEYS = [(s, k) for s, k in KEYS if not isinstance(DEFAULTS[s][k], str)]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-6, max_value=1e3),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.integers(min_value=10**300, max_value=10**400),
    st.sampled_from([np.int64(40), np.float32(0.5), np.float64(1e-3), np.bool_(True)]),
)
values = st.one_of(
    numbers,
    st.booleans(),
    st.none(),
    st.text(max_size=8),
    st.lists(st.integers(), max_size=2),
    st.sampled_from(list(DEFAULTS["readings"].values())),
)


def _one_line(message: str, *parts: str) -> None:
    assert "\n" not in message and len(message) < 400
    for part in parts:
        assert part in message


@given(st.sampled_from(KEYS), values)
@settings(max_examples=300)
def test_any_config_value_is_taken_exactly_or_refused_naming_the_key(key, value):
    section, name = key
    try:
        cfg = load_config({section: {name: value}})
    except ConfigError as exc:
        _one_line(str(exc), f"{section}.{name}")
        return
    taken = getattr(getattr(cfg, section), name)
    if isinstance(DEFAULTS[section][name], str):
        assert taken == value
    else:  # a finite real number, taken at its value (steps: an even integer)
        assert not isinstance(value, (bool, np.bool_)) and math.isfinite(taken)
        assert taken == float(value) and type(taken) is type(DEFAULTS[section][name])


edges = st.sampled_from([5e-324, 2.2e-308, 1e-300, 1e-30, 1e-12, 1e30, 1e300, 1.7e308, 10**300])


@given(st.dictionaries(st.sampled_from(NUMBER_KEYS), edges.map(lambda x: x), max_size=3))
@settings(max_examples=150)
def test_numbers_at_the_edges_of_the_type_are_a_model_or_one_line(overrides):
    """Subnormal, huge and int-beyond-float values anywhere: a ConfigError naming a key, or
    a model whose stroke is finite or refused in one line (never ZeroDivision, Overflow)."""
    from frog_env import load_model

    mapping = {}
    for (section, name), value in overrides.items():
        mapping.setdefault(section, {})[name] = value
    try:
        model = load_model(mapping)
    except ConfigError as exc:
        _one_line(str(exc))
        assert any(f"{s}.{n}" in str(exc) for s, n in overrides)
        return
    try:
        result = model.simulate(0.4, 30.0, series=False)
    except ValueError as exc:
        _one_line(str(exc))
        return
    assert np.isfinite(result.peak_velocity)


@given(st.dictionaries(st.sampled_from(KEYS), values, max_size=4))
@settings(max_examples=100)
def test_a_yaml_file_means_what_its_mapping_means(tmp_path_factory, overrides):
    """Overrides written as YAML by the project (`write_yaml`) load as the mapping's Config,
    or its error."""
    mapping = {}
    for (section, name), value in overrides.items():
        plain = value.item() if isinstance(value, np.generic) else value
        mapping.setdefault(section, {})[name] = plain
    path = tmp_path_factory.mktemp("yaml") / "c.yaml"
    io.write_yaml(path, mapping)
    try:
        expected = load_config(mapping)
    except ConfigError as exc:
        with pytest.raises(ConfigError) as from_file:
            load_config(path)
        assert str(from_file.value) == f"{path}: {exc}"
        return
    assert load_config(path) == expected


json_like = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=5)),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=12,
)


def _finite(data) -> bool:
    if isinstance(data, float):
        return math.isfinite(data)
    if isinstance(data, dict):
        return all(_finite(v) for v in data.values())
    if isinstance(data, list):
        return all(_finite(v) for v in data)
    return True


@given(json_like)
@settings(max_examples=200)
def test_json_round_trips_or_names_the_non_finite_value(data):
    if _finite(data):
        assert json.loads(io.json_text(data)) == data
    else:
        with pytest.raises(ValueError, match=r"is (nan|inf|-inf): not valid in JSON"):
            io.json_text(data)


text_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-1.2, max_value=1.2).map(repr),
    st.floats(min_value=0, max_value=80).map(repr),
    st.sampled_from(["", "x", "1e400", "-0", "0x10", "1_000", "nan", "inf", " 0.5", "5e-324"]),
)


@given(trans=text_numbers, rot=text_numbers, phase=text_numbers, v0=text_numbers)
@settings(max_examples=60)
def test_stroke_command_prints_strict_json_or_one_line_error(trans, rot, phase, v0):
    stdout, stderr = StringIO(), StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):
        code = main(
            [
                "stroke",
                "--trans",
                trans,
                "--rot",
                rot,
                "--phase",
                phase,
                "--v0",
                v0,
                "--no-work",
                "--json",
            ]
        )
    out, err = stdout.getvalue(), stderr.getvalue()
    if code == 0:

        def refuse(token):
            raise AssertionError(f"{token} in JSON output")

        result = json.loads(out, parse_constant=refuse)
        assert result["trans"] == float(trans) and result["rot"] == float(rot)
        assert all(math.isfinite(v) for v in result.values() if isinstance(v, float))
    else:
        assert code == 2 and not out and err.startswith("frogswim: error: ")
        _one_line(err.rstrip("\n"))


@given(
    st.sampled_from(["--n", "--draws"]),
    st.one_of(st.integers(min_value=-10, max_value=10**6).map(str), st.text(max_size=6)),
)
def test_integer_options_are_integers_in_range_or_refused(option, text):
    argv = ["reproduce", option, text, "--out", "out"]
    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        _one_line(str(exc), f"argument {option}")
        return
    value = getattr(args, option[2:])
    assert type(value) is int and value == int(text) and value >= 2


@given(
    st.dictionaries(
        st.sampled_from(
            [
                "n_envs",
                "n_timesteps",
                "n_steps",
                "batch_size",
                "gamma",
                "learning_rate",
                "policy",
                "env_kwargs",
                "policy_kwargs",
                "use_sde",
                "target_kl",
                "seed",
            ]
        ),
        values,
        max_size=3,
    )
)
@settings(max_examples=150)
def test_training_config_is_valid_or_one_line_error_naming_the_file(changes):
    pytest.importorskip("stable_baselines3")
    from frog_env.agents.train import RunConfigError, load_run_config

    block = {"n_envs": 2, "n_timesteps": 64, "policy": "MlpPolicy", **changes}
    try:
        config = load_run_config({"FrogSwim-v0": block})
    except RunConfigError as exc:
        _one_line(str(exc), "training config: ")
        return
    assert config["n_envs"] >= 1 and config["n_timesteps"] >= 1 and config["seed"] == 0
    for key in ("gamma", "learning_rate"):
        if key in changes:
            assert math.isfinite(config[key]) and not isinstance(config[key], bool)


ENV_OPTIONS = [
    "reward",
    "strokes",
    "glide_duration",
    "start_speed",
    "fixed_phase",
    "target_speed",
    "cost_weight",
    "power_cap",
    "glide_action",
    "max_glide",
    "config",
    "max_episode_steps",
    "render_mode",
]


@given(st.dictionaries(st.sampled_from(ENV_OPTIONS), st.one_of(values, edges), max_size=2))
@example({"config": "\n"})  # a file name with a newline: the error names it by its repr
@settings(max_examples=100)
def test_any_env_kwargs_make_an_env_that_steps_or_are_one_line(kwargs):
    """gym.make_vec's keywords of every kind: a native vector env whose step is finite and
    in its spaces, or a one-line ValueError naming an option."""
    import gymnasium as gym

    import frog_env  # noqa: F401

    try:
        vec = gym.make_vec("FrogSwim-v0", 2, vectorization_mode="vector_entry_point", **kwargs)
    except ValueError as exc:
        _one_line(str(exc))
        assert any(name in str(exc) for name in kwargs), str(exc)
        return
    obs, _ = vec.reset(seed=0)
    obs, rewards, *_ = vec.step(np.zeros(vec.action_space.shape, np.float32))
    assert vec.observation_space.contains(obs) and np.isfinite(rewards).all()


action_arrays = st.sampled_from([np.float16, np.float32, np.float64, np.int8, np.int64]).flatmap(
    lambda dtype: hnp.arrays(
        dtype,
        (3, 3),
        elements=st.floats(allow_nan=True, allow_infinity=True, width=16)
        if np.issubdtype(dtype, np.floating)
        else st.integers(-100, 100),
    )
)


@given(action_arrays)
@settings(max_examples=100)
def test_any_vector_actions_step_or_are_refused_in_one_line(actions):
    """Actions of any real dtype and value: clipped into the box and stepped (the same as
    their float64 values, clipped), or, with a NaN or inf, a one-line ValueError."""
    from frog_env.env import FrogSwimVectorEnv

    vec = FrogSwimVectorEnv(num_envs=3, autoreset_mode="SameStep", strokes=2)
    vec.reset(seed=0)
    if not np.isfinite(actions.astype(np.float64)).all():
        with pytest.raises(ValueError, match="action must be finite") as err:
            vec.step(actions)
        _one_line(str(err.value).split(" (got")[0])
        return
    obs, rewards, _, _, info = vec.step(actions)
    clipped = np.clip(actions.astype(np.float64), -1, 1)
    assert np.array_equal(info["action_clipped"], (clipped != actions.astype(np.float64)).any(1))
    assert vec.observation_space.contains(obs) and np.isfinite(rewards).all()
    np.testing.assert_allclose(info["trans"], (clipped[:, 0] + 1) / 2 * 0.8, rtol=1e-6)
