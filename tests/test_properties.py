"""Properties over random configs, CLI inputs and JSON: a clear one-line error or a valid
result, never a traceback, a NaN or a silent change of value. (Physics and env properties
are in test_physics.py and test_env.py.)"""

import json
import math
from contextlib import redirect_stderr, redirect_stdout
from io import StringIO

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from frog_env import ConfigError, io, load_config
from frog_env.cli import UsageError, build_parser, main

DEFAULTS = load_config().to_dict()
KEYS = [(section, key) for section, values in DEFAULTS.items() for key in values]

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
