"""numba builds of the elementwise equation modules: kinematics, hydrodynamics and leg.

Those modules are plain numpy code (scalars or broadcasting arrays), which tests, figures
and the rendering call directly. Here each is cloned into a module of the same name whose
functions are numba builds calling one another compiled, so that the integrator calls the
very same definitions: `builds.hydrodynamics.body_drag` is `hydrodynamics.body_drag`
compiled. numba resolves a function's globals when it compiles it, lazily, so the clones
share one namespace per module, in which the neighbours and the modules they call (`from .
import kinematics`) are the compiled ones.
"""

import types

from ..compile.jit import njit
from ..physics import hydrodynamics as _hydrodynamics
from ..physics import kinematics as _kinematics
from ..physics import leg as _leg

# Inlined into their caller by numba, not called: a call in the loop over strokes keeps it
# from vectorizing, and LLVM leaves functions this large uninlined.
INLINED = {"legs_forward_momentum"}


def _compiled(module, compiled_modules: dict) -> types.ModuleType:
    """A module of numba builds of every function defined in `module`; references to the
    modules in `compiled_modules` (source -> build) point at their builds."""
    build = types.ModuleType(module.__name__)
    namespace = build.__dict__
    for name, value in vars(module).items():
        namespace[name] = (
            compiled_modules.get(value, value) if isinstance(value, types.ModuleType) else value
        )
    for name, func in vars(module).items():
        if isinstance(func, types.FunctionType) and func.__module__ == module.__name__:
            clone = types.FunctionType(func.__code__, namespace, name, func.__defaults__)
            namespace[name] = njit(clone, inline="always") if name in INLINED else njit(clone)
    compiled_modules[module] = build
    return build


_builds: dict = {}
kinematics = _compiled(_kinematics, _builds)
hydrodynamics = _compiled(_hydrodynamics, _builds)
leg = _compiled(_leg, _builds)
