"""Strict YAML for every file the package reads (configs, run settings, published numbers):
bounded in size, node count and nesting, no duplicate keys, floats as YAML 1.2 writes them,
and `ConfigError`, one line naming the file (and the line and column), for anything else.
"""

from __future__ import annotations

import re
import reprlib
from collections import abc
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A configuration key is unknown or its value is invalid."""


def shown(value: Any) -> str:
    """`repr(value)` cut to a readable length, for error messages."""
    return reprlib.repr(value)


def file_name(path: str | Path) -> str:
    """A file's name for a one-line error: as it is, or its repr where it holds a newline
    or another character that does not print."""
    name = str(path)
    return name if name.isprintable() else repr(name)


# Bounds on what a config file may hold: far beyond any config, far below what would take
# a reader minutes or gigabytes (an alias "bomb" repeats a few nodes exponentially).
MAX_YAML_BYTES = 1_000_000
MAX_YAML_NODES = 100_000  # scalars, lists and mappings, each alias counted as what it repeats
MAX_YAML_DEPTH = 64  # nested lists and mappings


class StrictLoader(yaml.SafeLoader):
    """`yaml.safe_load`, except that a duplicate key is an error (PyYAML keeps the last one),
    also where a merge key (`<<: *base`) brings in a key the mapping gives again; `3e-4` is
    a float, as in YAML 1.2 and Python (YAML 1.1 reads it as a string); and nesting is at
    most `MAX_YAML_DEPTH` deep."""

    _depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"nested deeper than {MAX_YAML_DEPTH} levels",
                    self.peek_event().start_mark,
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)  # merged keys first, then the mapping's own
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, abc.Hashable):
                continue  # the base class reports it
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {shown(key)}", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _expanded_nodes(root: yaml.Node) -> int:
    """The nodes of a composed document with every alias expanded (counted once per node, so
    in time linear in the file); a ValueError for a recursive alias."""
    sizes: dict[int, int | None] = {}

    def size(node) -> int:
        if id(node) in sizes:
            if sizes[id(node)] is None:
                raise ValueError("a recursive alias")
            return sizes[id(node)]
        sizes[id(node)] = None
        children = []
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        sizes[id(node)] = min(1 + sum(size(child) for child in children), MAX_YAML_NODES + 1)
        return sizes[id(node)]

    return size(root)


class StrictDumper(yaml.SafeDumper):
    """`yaml.safe_dump`, quoting the strings `StrictLoader` would read as floats (`'1e3'`),
    so that a file the project writes reads back as the data it was written from."""


for _resolving in (StrictLoader, StrictDumper):
    _resolving.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
        list("-+0123456789"),
    )


def yaml_text(data: Any) -> str:
    """`data` as YAML, in its key order, that `read_yaml` reads back as `data`."""
    return yaml.dump(data, Dumper=StrictDumper, sort_keys=False)


def read_yaml(path: str | Path, what: str = "config file") -> Any:
    """The data of a YAML file (`StrictLoader`), within the bounds above; a `ConfigError` of
    one line naming the file, and the line and column of a syntax error, if it cannot be
    read."""
    name = file_name(path)
    try:
        size = Path(path).stat().st_size
        if size > MAX_YAML_BYTES:
            raise ConfigError(f"{name}: {size} bytes; a {what} is at most {MAX_YAML_BYTES} bytes")
        text = Path(path).read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {shown(str(path))}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"cannot read {what} {shown(str(path))}: not UTF-8 text") from None
    loader = StrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        try:
            nodes = _expanded_nodes(node)
        except ValueError as exc:
            raise ConfigError(f"{name}: invalid YAML: {exc}") from None
        if nodes > MAX_YAML_NODES:
            raise ConfigError(
                f"{name}: more than {MAX_YAML_NODES} values (aliases expanded); "
                f"a {what} holds far fewer"
            )
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}:{mark.column + 1}" if mark else name
        problem = " ".join(str(exc.problem or exc.context).split())
        raise ConfigError(f"{where}: invalid YAML: {problem[:200]}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{name}: invalid YAML: {str(exc).splitlines()[0][:200]}") from None
    finally:
        loader.dispose()
