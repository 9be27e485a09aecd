"""Configuration: defaults, partial overrides, and an error naming the key for every bad value."""

import math
from pathlib import Path

import numpy as np
import pytest

import frog_env
from frog_env import ConfigError, load_config
from frog_env.config import config_path, default_config_path, shipped_configs


def test_defaults_load_and_are_physical():
    cfg = load_config()
    assert cfg.body.mass == 0.0255 and cfg.fluid.density == 1000.0
    assert (
        cfg.stroke.max_translational_velocity == 0.8 and cfg.stroke.max_rotational_velocity == 60.0
    )
    assert cfg.foot.tip_half_width > cfg.foot.base_half_width > 0
    # Legs and feet are about 11 % of body mass (docs/model.md §1).
    legs = 2 * (cfg.leg.thigh_mass + cfg.leg.shank_mass + cfg.leg.foot_mass)
    assert legs / cfg.body.mass == pytest.approx(0.11, abs=0.01)


def test_partial_file_is_merged_over_defaults(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("foot:\n  length: 0.05\n")
    cfg, default = load_config(path), load_config()
    assert cfg.foot.length == 0.05
    assert cfg.foot.base_half_width == default.foot.base_half_width
    assert cfg.body == default.body
    assert frog_env.load_model(path).config == cfg


def test_the_shipped_defaults_are_read_once_a_process(monkeypatch):
    """Every gym.make starts from them: reading the file once makes a make about 10x
    faster, and AsyncVectorEnv's forked workers inherit them."""
    import gymnasium as gym

    from frog_env import config, model

    read, reads = config.read_yaml, []

    def counting_read(*args):
        reads.append(args)
        return read(*args)

    monkeypatch.setattr(config, "read_yaml", counting_read)
    config.shipped_defaults.cache_clear()
    model._shipped_model.cache_clear()
    envs = [gym.make("FrogSwim-v0") for _ in range(3)]
    longer = load_config({"foot": {"length": 0.05}})
    assert len(reads) == 1
    assert longer.foot.length == 0.05 and load_config().foot.length != 0.05
    assert all(env.unwrapped.model.config is load_config() for env in envs)


def test_mapping_and_overrides(model):
    longer = model.with_overrides({"stroke": {"duration": 0.2}})
    assert longer.config.stroke.duration == 0.2 and longer.t[-1] == 0.2
    assert model.config.stroke.duration != 0.2


@pytest.mark.parametrize(
    "override, message",
    [
        ({"body": {"mass": 0.0}}, "body.mass must be > 0 (got 0.0)"),
        ({"body": {"mass": -1}}, "body.mass must be > 0 (got -1)"),
        ({"foot": {"length": -0.03}}, "foot.length must be > 0 (got -0.03)"),
        ({"foot": {"base_half_width": 0}}, "foot.base_half_width must be > 0 (got 0)"),
        ({"foot": {"tip_half_width": -0.001}}, "foot.tip_half_width must be >= 0 (got -0.001)"),
        ({"fluid": {"density": -1000}}, "fluid.density must be > 0 (got -1000)"),
        ({"stroke": {"duration": 0}}, "stroke.duration must be > 0 (got 0)"),
        (
            {"stroke": {"max_rotational_velocity": -5}},
            "stroke.max_rotational_velocity must be > 0 (got -5)",
        ),
        ({"stroke": {"lateral_ratio": -0.1}}, "stroke.lateral_ratio must be >= 0 (got -0.1)"),
        ({"body": {"drag_coefficient": -0.14}}, "body.drag_coefficient must be >= 0 (got -0.14)"),
        (
            {"body": {"added_mass_coefficient": -0.2}},
            "body.added_mass_coefficient must be >= 0 (got -0.2)",
        ),
        ({"foot": {"drag_coefficient": -2}}, "foot.drag_coefficient must be >= 0 (got -2)"),
        ({"body": {"frontal_area": math.nan}}, "body.frontal_area must be finite (got nan)"),
        ({"foot": {"length": math.inf}}, "foot.length must be finite (got inf)"),
        ({"foot": {"length": "long"}}, "foot.length must be a number (got 'long')"),
        ({"foot": {"length": True}}, "foot.length must be a number (got True)"),
        ({"leg": {"thigh_length": 0}}, "leg.thigh_length must be > 0 (got 0)"),
        ({"leg": {"foot_mass": -0.001}}, "leg.foot_mass must be >= 0 (got -0.001)"),
        (
            {"leg": {"segment_drag_coefficient": -1}},
            "leg.segment_drag_coefficient must be >= 0 (got -1)",
        ),
        (
            {"leg": {"ankle_start_lateral": math.nan}},
            "leg.ankle_start_lateral must be finite (got nan)",
        ),
        (
            {"leg": {"segment_inertia": "guess"}},
            "leg.segment_inertia must be one of textbook, paper (got 'guess')",
        ),
        (
            {"numerics": {"steps": 101}},
            "numerics.steps must be an even integer in [4, 100000] (got 101)",
        ),
        ({"numerics": {"steps": 100.5}}, "numerics.steps must be an integer (got 100.5)"),
        ({"foot": {"lenght": 0.03}}, "unknown config key 'foot.lenght'"),
        ({"feet": {}}, "unknown config key 'feet'"),
        ({"foot": 0.03}, "foot must be a mapping of keys (got 0.03)"),
    ],
)
def test_invalid_values_name_key_and_value(override, message):
    with pytest.raises(ConfigError) as err:
        load_config(override)
    assert message in str(err.value)


def test_yaml_nan_and_file_errors(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("body:\n  mass: .nan\n")
    with pytest.raises(ConfigError, match=r"body.mass must be finite \(got nan\)"):
        load_config(path)
    path.write_text("body: [unclosed\n")
    with pytest.raises(ConfigError, match=r"bad.yaml:2:1: invalid YAML"):
        load_config(path)
    path.write_text("- a\n- b\n")
    with pytest.raises(ConfigError, match="must hold a mapping"):
        load_config(path)
    with pytest.raises(ConfigError, match="cannot read config file .*missing.yaml"):
        load_config(tmp_path / "missing.yaml")


@pytest.mark.parametrize(
    "text, message",
    [
        ("numerics:\n  steps: .inf\n", "numerics.steps must be finite (got inf)"),
        ("numerics:\n  steps: .nan\n", "numerics.steps must be finite (got nan)"),
        (
            "numerics:\n  steps: 1e9\n",
            "numerics.steps must be an even integer in [4, 100000] (got 1000000000.0)",
        ),
        ("numerics:\n  steps: 2.0e+300\n", "numerics.steps must be an even integer in [4, 100000]"),
        ("numerics:\n  steps: " + "9" * 400 + "\n", "numerics.steps must be finite (got 999"),
        ("body:\n  mass: 0.02\n  mass: 0.03\n", "bad.yaml:3:3: invalid YAML: duplicate key 'mass'"),
        (
            "body:\n  mass: 0.02\nbody:\n  length: 0.06\n",
            "bad.yaml:3:1: invalid YAML: duplicate key 'body'",
        ),
        ("body:\n  mass: [0.02\n", "bad.yaml:3:1: invalid YAML"),
    ],
)
def test_bad_yaml_is_one_error_naming_the_file(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert message in str(err.value) and str(path) in str(err.value)
    assert "\n" not in str(err.value) and len(str(err.value)) < 300


@pytest.mark.parametrize("text", ["- 1\n", "body:\n  mass: [0.02\n", "body: {mass: -1}\n"])
def test_a_file_name_with_a_newline_is_named_by_its_repr(tmp_path, text):
    """Not a mapping, bad YAML or a bad value: the error stays one line however the file is
    named."""
    path = tmp_path / "my\nconfig.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert repr(str(path)) in str(err.value) and "\n" not in str(err.value)


def test_yaml_exponent_without_a_dot_is_a_number(tmp_path):
    """YAML 1.1 (PyYAML) reads 3e-4 as a string; Python and YAML 1.2 read a float."""
    path = tmp_path / "mine.yaml"
    path.write_text("foot:\n  length: 4e-2\n  drag_coefficient: 2E0\nbody:\n  mass: '0.03'\n")
    with pytest.raises(ConfigError, match=r"body.mass must be a number \(got '0.03'\)"):
        load_config(path)
    path.write_text("foot:\n  length: 4e-2\n  drag_coefficient: 2E0\n")
    cfg = load_config(path)
    assert cfg.foot.length == 0.04 and cfg.foot.drag_coefficient == 2.0


def test_numpy_numbers_are_numbers_and_other_types_are_not():
    cfg = load_config({"numerics": {"steps": np.int64(40)}, "foot": {"length": np.float32(0.04)}})
    assert cfg.numerics.steps == 40 and type(cfg.numerics.steps) is int
    assert type(cfg.foot.length) is float and cfg.foot.length == pytest.approx(0.04)
    for value in (np.bool_(True), np.datetime64("2020-01-01"), "0.04", None, [0.04]):
        with pytest.raises(ConfigError, match="foot.length must be a number"):
            load_config({"foot": {"length": value}})


def test_shipped_config_names_resolve_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert config_path("xenopus") == config_path("xenopus.yaml") == default_config_path()
    assert set(shipped_configs()) >= {"xenopus", "calibration", "ppo_peak_velocity", "ppo_sprint"}
    (tmp_path / "xenopus").write_text("foot:\n  length: 0.05\n")  # a file in cwd wins
    assert config_path("xenopus") == Path("xenopus")


def test_a_binary_file_is_one_error_naming_it(tmp_path):
    path = tmp_path / "model.zip"
    path.write_bytes(b"PK\x03\x04\xff\xfe\x00")
    with pytest.raises(ConfigError, match=r"cannot read config file .*model.zip': not UTF-8 text"):
        load_config(path)


def test_key_reference_in_docs_is_the_configs_own_documentation():
    """docs/configuration.md is generated from the config's field metadata; a key added,
    removed or re-documented without regenerating it (`frogswim configs --keys >
    docs/configuration.md`) fails here."""
    import dataclasses

    from frog_env.config import Config, key_reference, load_config

    docs = Path(__file__).resolve().parents[1] / "docs" / "configuration.md"
    assert docs.read_text() == key_reference()
    defaults = load_config()
    keys = [
        f"{s.name}.{f.name}"
        for s in dataclasses.fields(Config)
        for f in dataclasses.fields(getattr(defaults, s.name))
    ]
    assert all(f"`{key}`" in docs.read_text() for key in keys) and len(keys) > 30


def test_field_reference_in_docs_lists_every_result_field():
    """docs/fields.md is generated (`frogswim configs --fields > docs/fields.md`); every
    summary is a column of the sweep too."""
    from frog_env.model import SERIES_FIELDS, SUMMARY_FIELDS, field_reference
    from frog_env.research import sweeps

    docs = Path(__file__).resolve().parents[1] / "docs" / "fields.md"
    assert docs.read_text() == field_reference()
    assert all(f"`{name}`" in docs.read_text() for name in {**SUMMARY_FIELDS, **SERIES_FIELDS})
    assert set(SUMMARY_FIELDS) <= set(sweeps.SWEEP_COLUMNS)


def test_a_string_that_reads_as_a_float_is_written_quoted(tmp_path):
    """`read_yaml` reads `1e3` as a float (YAML 1.2), which PyYAML's dumper writes bare for
    the string '1e3' (YAML 1.1): the project's own files would change meaning."""
    from frog_env.config import read_yaml
    from frog_env.io import write_yaml

    data = {"name": "1e3", "other": "0E0", "number": 1e3, "text": "e3"}
    write_yaml(tmp_path / "a.yaml", data)
    assert read_yaml(tmp_path / "a.yaml") == data
    write_yaml(tmp_path / "b.yaml", {"body": {"drag_coefficient": "0E0"}})
    with pytest.raises(ConfigError, match="body.drag_coefficient must be a number"):
        load_config(tmp_path / "b.yaml")
