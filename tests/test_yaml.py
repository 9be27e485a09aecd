"""Config files within bounds: deep nesting, alias bombs, huge files and merge-key duplicates
are one line naming the file, read in bounded time and memory (frog_env.config.read_yaml)."""

import resource
import subprocess
import sys

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from frog_env.cli import main
from frog_env.config import ConfigError, read_yaml
from frog_env.config.yaml_files import MAX_YAML_BYTES, MAX_YAML_DEPTH

# 9 aliases a level, 9 levels: 9**9 (387 million) strings from under 600 bytes.
BOMB = 'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n" for i in range(8)
)


def _one_line(message: str, *parts: str) -> None:
    assert "\n" not in message and len(message) < 400, message
    for part in parts:
        assert part in message, message


@pytest.mark.parametrize(
    "text",
    [
        "a: " + "[" * 1000 + "]" * 1000,  # lists
        "".join("  " * i + f"k{i}:\n" for i in range(300)),  # mappings
        "a: " + "{b: " * 300 + "1" + "}" * 300,
    ],
    ids=["lists", "mappings", "flow mappings"],
)
def test_deep_nesting_is_one_line(tmp_path, text):
    path = tmp_path / "deep.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        read_yaml(path)
    _one_line(str(err.value), str(path), f"nested deeper than {MAX_YAML_DEPTH} levels")


def test_nesting_within_the_bound_reads(tmp_path):
    path = tmp_path / "deep.yaml"
    depth = MAX_YAML_DEPTH - 1
    path.write_text("[" * depth + "1" + "]" * depth)
    data = read_yaml(path)
    for _ in range(depth):
        (data,) = data
    assert data == 1


@pytest.mark.parametrize(
    "text, line",
    [
        ("base: &b {mass: 1}\nbody:\n  <<: *b\n  mass: 2\n", 4),
        ("a: &a {x: 1}\nb: &b {x: 2}\nc:\n  <<: [*a, *b]\n", 1),
        ("body:\n  mass: 1\n  mass: 2\n", 3),
    ],
    ids=["merged and given", "merged twice", "given twice"],
)
def test_a_key_given_twice_is_refused_also_through_a_merge_key(tmp_path, text, line):
    path = tmp_path / "dup.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=rf"^{path}:{line}:\d+: invalid YAML: duplicate key"):
        read_yaml(path)
    path.write_text("base: &b {mass: 1}\nbody:\n  <<: *b\n  length: 2\n")  # merging is fine
    assert read_yaml(path)["body"] == {"mass": 1, "length": 2}


def _bounded():  # in the child: 2 GB of address space and 60 CPU seconds at most
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))
    resource.setrlimit(resource.RLIMIT_CPU, (60, 60))


@pytest.mark.parametrize(
    "argv",
    [
        ["stroke", "--trans", "0.5", "--rot", "30", "--config"],
        ["train", "--out", "run", "--config"],
    ],
)
def test_an_alias_bomb_is_refused_at_once_in_bounded_memory(tmp_path, argv):
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    assert len(BOMB) < 600
    proc = subprocess.run(
        [sys.executable, "-m", "frog_env.cli", *argv, str(path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=_bounded,
    )
    assert proc.returncode == 2, proc.stderr
    _one_line(proc.stderr.rstrip("\n"), "frogswim: error: ", str(path), "aliases expanded")
    assert not (tmp_path / "run").exists()


def test_a_huge_file_is_refused_before_it_is_parsed(tmp_path, capsys):
    path = tmp_path / "huge.yaml"
    path.write_text("- 1\n" * (MAX_YAML_BYTES // 4 + 1))
    assert main(["stroke", "--trans", "0.5", "--rot", "30", "--config", str(path)]) == 2
    _one_line(capsys.readouterr().err.rstrip("\n"), f"at most {MAX_YAML_BYTES} bytes")


def test_a_recursive_alias_is_one_line(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("a: &a [*a]\n")
    with pytest.raises(ConfigError, match="recursive alias"):
        read_yaml(path)


yaml_like = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=4)),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=3), inner, max_size=3)
    ),
    max_leaves=20,
)


@given(yaml_like, st.integers(min_value=0, max_value=2 * MAX_YAML_DEPTH))
@settings(max_examples=100)
def test_any_document_reads_back_or_is_one_line(tmp_path_factory, data, wrap):
    """Data of any shape, nested up to twice the bound: read back as written, or refused in
    one line naming the file and the bound."""
    for _ in range(wrap):
        data = [data]
    path = tmp_path_factory.mktemp("yaml") / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    try:
        read = read_yaml(path)
    except ConfigError as exc:
        _one_line(str(exc), str(path), "nested deeper than")
        return
    # Compared as YAML text: a NaN anywhere is not equal to itself.
    assert yaml.safe_dump(read) == yaml.safe_dump(data)
