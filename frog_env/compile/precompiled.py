"""Ahead-of-time builds of the entry points a single env and a small batch call.

numba compiles a kernel on its first call: 20-40 s on two cores for the integrator, on
every fresh install, and loading its cache still costs half a second (numba's lowering
registries). So `pip install` also builds these entry points into the extension module
`frog_env.compile._precompiled` (numba.pycc, for the generic CPU of the platform: the loop
over one stroke is scalar anyway), stamped with the digest of
`frog_env.compile.sources.COMPILED_MODULES`. A process calls them, compiling nothing, while
its sources match the stamp. Where they do not (an edited equation, a copy of the package
with a change), where the build failed, or under NUMBA_DISABLE_JIT, `entry` hands back
numba's JIT build: same source, same bits (tests/test_precompiled.py).

The entry points are the kernel's and the env's own: each of those modules says which of
its functions are built, with their signatures (`ahead_of_time()`), and `setup.py` hands
them to `extension()`; nothing else here imports the numba compiler.
"""

from __future__ import annotations

import typing

from . import jit
from .sources import sources_digest


def stamp() -> int:
    """The sources' digest as the int64 the extension is stamped with."""
    return int(sources_digest()[:15], 16)


def tuple_type(record):
    """The numba type of the NamedTuple class `record` passed as a plain tuple of its fields
    (numba types a plain tuple several times faster than a NamedTuple at a call from Python)."""
    from numba import types

    kinds = {float: types.float64, bool: types.boolean, int: types.int64}
    return types.Tuple(tuple(kinds[kind] for kind in typing.get_type_hints(record).values()))


def _constant(value: int):
    def source_digest():
        return value

    return source_digest


def extension(exports: dict):
    """The setuptools Extension that compiles `exports` (name -> (numba dispatcher, its
    signature)) into `frog_env.compile._precompiled`, stamped with the sources' digest."""
    from numba.pycc import CC

    jit.make_all()  # the kernel's globals, numba's dispatchers
    cc = CC("_precompiled", source_module=__name__)
    for name, (dispatcher, signature) in exports.items():
        cc.export(name, signature)(dispatcher.py_func)
    cc.export("source_digest", "int64()")(_constant(stamp()))
    return cc.distutils_extension()


def _load():
    """`frog_env.compile._precompiled` if it is built from these sources and the JIT is on."""
    if jit.disabled():
        return None
    try:
        from . import _precompiled
    except ImportError:
        return None
    return _precompiled if _precompiled.source_digest() == stamp() else None


_MODULE = _load()


def in_use() -> bool:
    """Whether the entry points run ahead-of-time builds (else numba's JIT and its cache)."""
    return _MODULE is not None


def entry(name: str, jit_build):
    """The ahead-of-time build of entry point `name` where it can be used, else `jit_build`
    (its numba dispatcher)."""
    return getattr(_MODULE, name) if _MODULE is not None else jit_build
