"""The modules whose functions numba compiles, and the digest of their sources, which keys
compiled code (`frog_env.jit`'s cache, `frog_env.precompiled`'s stamp). Imports nothing of
numba."""

import functools
import hashlib
from pathlib import Path

# The modules whose functions numba compiles, whose constants compiled code freezes, or
# which decide how it is compiled (jit's options, model's compiled glide, precompiled's
# signatures); tests/test_jit.py checks that every compiled function comes from one.
COMPILED_MODULES = (
    "jit",
    "precompiled",
    "kinematics",
    "hydrodynamics",
    "leg",
    "builds",
    "vecmath",
    "dynamics",
    "layout",
    "peaks",
    "work",
    "summaries",
    "integrator",
    "objectives",
    "swim_rules",
    "model",
)


@functools.cache
def sources_digest() -> str:
    """SHA-256 of the sources of `COMPILED_MODULES`."""
    digest = hashlib.sha256()
    for name in COMPILED_MODULES:
        digest.update((Path(__file__).with_name(f"{name}.py")).read_bytes())
    return digest.hexdigest()
