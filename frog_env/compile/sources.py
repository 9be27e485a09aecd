"""The modules whose functions numba compiles, and the digest of their sources, which keys
compiled code (`frog_env.compile.cache`, `frog_env.compile.precompiled`'s stamp). Imports
nothing of numba, and nothing else of the package."""

import functools
import hashlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent

# The modules (relative to the package) whose functions numba compiles, whose constants
# compiled code freezes, or which decide how it is compiled (jit's options, the model's
# compiled glide, the entry points' ahead-of-time signatures); tests/test_jit.py checks
# that every compiled function comes from one.
COMPILED_MODULES = (
    "compile.jit",
    "compile.precompiled",
    "physics.kinematics",
    "physics.hydrodynamics",
    "physics.leg",
    "kernel.builds",
    "kernel.vecmath",
    "kernel.dynamics",
    "kernel.fields",
    "kernel.peaks",
    "kernel.work",
    "kernel.outputs",
    "kernel.integrator",
    "objectives",
    "env.rewards",
    "env.rules",
    "model",
)


def source_path(module: str) -> Path:
    """The file of `module`, a name of `COMPILED_MODULES`."""
    return PACKAGE.joinpath(*module.split(".")).with_suffix(".py")


@functools.cache
def sources_digest() -> str:
    """SHA-256 of the sources of `COMPILED_MODULES`."""
    digest = hashlib.sha256()
    for name in COMPILED_MODULES:
        digest.update(source_path(name).read_bytes())
    return digest.hexdigest()
