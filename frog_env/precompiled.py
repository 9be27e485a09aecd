"""Ahead-of-time builds of the entry points a single env and a small batch call.

numba compiles a kernel on its first call: 20-40 s on two cores for the integrator, on
every fresh install, and loading its cache still costs half a second (numba's lowering
registries). So `pip install` also builds these entry points into the extension module
`frog_env._precompiled` (numba.pycc, for the generic CPU of the platform: the loop over one
stroke is scalar anyway), stamped with the digest of `frog_env.sources.COMPILED_MODULES`.
A process calls them, compiling nothing, while its sources match the stamp. Where they do
not (an edited equation, a copy of the package with a change), where the build failed, or
under NUMBA_DISABLE_JIT, `entry` hands back numba's JIT build: same source, same bits
(tests/test_precompiled.py).

`setup.py` calls `extension()`; nothing else here imports the numba compiler.
"""

from __future__ import annotations

from importlib import import_module

from . import jit
from .sources import sources_digest

# name -> (module, its numba function): what a first env step and `simulate` of fewer than
# `integrator.PARALLEL_MIN_STROKES` strokes call from Python.
ENTRY_POINTS = {
    "integrate_serial": ("integrator", "integrate_serial"),
    "stroke_of_action": ("swim_rules", "stroke_of_action"),
    "after_stroke": ("swim_rules", "after_stroke"),
    "first_observations": ("swim_rules", "first_observations"),
}


def stamp() -> int:
    """The sources' digest as the int64 the extension is stamped with."""
    return int(sources_digest()[:15], 16)


def _signatures() -> dict:
    """ENTRY_POINTS' numba signatures, as the Python callers pass their arguments."""
    from numba import types

    from .dynamics import Parameters
    from .leg import LegParameters

    f8, b1, i8 = types.float64, types.boolean, types.int64
    kinds = {float: f8, bool: b1}
    params = types.Tuple(tuple(kinds[kind] for kind in Parameters.__annotations__.values()))
    leg_params = types.UniTuple(f8, len(LegParameters._fields))
    strokes = types.Array(f8, 1, "C")
    observations = types.Array(types.float32, 2, "C")
    summaries, series = types.Array(f8, 2, "C"), types.Array(f8, 3, "C")
    task = types.Tuple((i8, i8, f8, f8, f8, f8, f8))
    return {
        "integrate_serial": types.Tuple((summaries, series, i8))(
            strokes, strokes, strokes, strokes, params, leg_params, i8, b1, b1, i8
        ),
        "stroke_of_action": types.Tuple((f8, f8, f8, f8, b1))(
            f8, f8, f8, f8, types.UniTuple(f8, 5)
        ),
        "after_stroke": types.Tuple((i8, b1) + (f8,) * 9)(
            i8, f8, types.UniTuple(f8, 6), types.UniTuple(f8, 3), task, params, observations, i8
        ),
        "first_observations": observations(strokes),
    }


def _constant(value: int):
    def source_digest():
        return value

    return source_digest


def extension():
    """The setuptools Extension that compiles ENTRY_POINTS into `frog_env._precompiled`."""
    from numba.pycc import CC

    jit.make_all()  # the kernel's globals, numba's dispatchers
    cc = CC("_precompiled", source_module=__name__)
    signatures = _signatures()
    for name, (module, function) in ENTRY_POINTS.items():
        dispatcher = getattr(import_module(f"{__package__}.{module}"), function)
        cc.export(name, signatures[name])(dispatcher.py_func)
    cc.export("source_digest", "int64()")(_constant(stamp()))
    return cc.distutils_extension()


def _load():
    """`frog_env._precompiled` if it is built from these sources and the JIT is on."""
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
