"""The compiled code's on-disk cache follows edits to any module it is compiled from."""

import importlib
import os
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

import frog_env
from frog_env.compile import cache as numba_cache
from frog_env.compile import jit, sources

FORCES_AT_REST = """
import frog_env
from frog_env.compile import precompiled
from frog_env.kernel import dynamics
model = frog_env.load_model()
print(frog_env.__file__)
still_foot = dynamics.FootState(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
print(dynamics.forces(0.5, still_foot, model.params).body_drag)  # body drag at 0.5 m/s
print(model.simulate(1.0, 60.0, series=False).glide_velocity, precompiled.in_use())
"""


def _python_output(code, *options, cwd=None, **env):
    """What a fresh interpreter running `code` prints, with `env` added to its environment."""
    return subprocess.run(
        [sys.executable, *options, "-c", code],
        cwd=cwd,
        env={**os.environ, **env},
        check=True,
        capture_output=True,
        text=True,
    ).stdout


def _body_drag_glide_and_precompiled(package_root):
    out = _python_output(FORCES_AT_REST, cwd=package_root, PYTHONPATH=str(package_root)).split()
    assert Path(out[0]).is_relative_to(package_root)  # the copy, not the installed package
    return float(out[1]), float(out[2]), out[3] == "True"


@pytest.mark.slow
def test_an_edited_equation_reaches_the_cached_kernel(tmp_path):
    """numba keys a cache on the function's own file; `dynamics.forces` compiles
    `hydrodynamics.body_drag` from another, and must not keep its old code once cached.
    Nor may the ahead-of-time kernels, built from the old source, run
    (frog_env.compile.precompiled): the copy carries them, and the edit turns them off."""
    shutil.copytree(
        Path(frog_env.__file__).parent,
        tmp_path / "frog_env",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    before, glide_before, precompiled_before = _body_drag_glide_and_precompiled(tmp_path)
    hydro = tmp_path / "frog_env" / "physics" / "hydrodynamics.py"
    source = hydro.read_text()
    assert source.count("return -0.5 * rho * frontal_area") == 1
    hydro.write_text(
        source.replace("return -0.5 * rho * frontal_area", "return -1.0 * rho * frontal_area")
    )
    after, glide_after, precompiled_after = _body_drag_glide_and_precompiled(tmp_path)
    assert after == 2.0 * before < 0.0
    assert glide_after < glide_before
    assert precompiled_before and not precompiled_after


def test_every_compiled_function_is_cached_through_frog_env_jit():
    """All numba functions of the package come from `frog_env.compile.jit.njit`, from a module
    of `COMPILED_MODULES` (whose digest keys the cache)."""
    from frog_env.kernel import builds

    jit.make_all()  # the stand-ins of functions not called yet, replaced by dispatchers
    namespaces = [
        vars(importlib.import_module(info.name))
        for info in pkgutil.walk_packages(frog_env.__path__, "frog_env.")
        if not info.name.startswith(("frog_env.agents", "frog_env.torch_model"))
        and not info.name.endswith("__main__")
    ]
    namespaces += [vars(builds.kinematics), vars(builds.hydrodynamics), vars(builds.leg)]
    found = 0
    for namespace in namespaces:
        for value in namespace.values():
            if isinstance(value, CPUDispatcher):
                found += 1
                assert isinstance(value._cache, numba_cache.FunctionCache), value
                source = Path(value.py_func.__code__.co_filename).resolve()
                compiled = {sources.source_path(m) for m in sources.COMPILED_MODULES}
                assert source in compiled, value
    assert found > 20


UNCOMPILED_STROKES = """
import numpy as np, frog_env
res = frog_env.load_model().simulate(trans=[0.6, 1.1], rot=[40.0, 90.0], phase=[0.0, 0.2])
print(*res.peak_velocity, *res.glide_velocity, *res.efficiency)
"""


def test_the_model_runs_uncompiled_and_agrees_with_its_compiled_build():
    """Under NUMBA_DISABLE_JIT (numba's way to debug compiled code in Python), the package
    imports and the interpreted source gives the compiled kernel's results, to rounding:
    numba's typing (integer division, casts, wraparound) changes nothing."""
    out = _python_output(UNCOMPILED_STROKES, "-W", "ignore", NUMBA_DISABLE_JIT="1").split()
    res = frog_env.load_model().simulate(trans=[0.6, 1.1], rot=[40.0, 90.0], phase=[0.0, 0.2])
    compiled = [*res.peak_velocity, *res.glide_velocity, *res.efficiency]
    np.testing.assert_allclose([float(x) for x in out], compiled, rtol=1e-12)


PACKED_DIVISIONS = """
import numpy as np
import frog_env
from frog_env.kernel import dynamics, integrator
model = frog_env.load_model()
p = integrator.Parameters(*model._kernel_params[0])
n, steps = 8, model.steps
tanh_u = np.tanh(np.linspace(-1.5, 1.5, 2 * steps + 1))
strokes = np.full(n, 0.6), np.full(n, 40.0)
own = np.repeat(np.array(p[: len(dynamics.STROKE_FIELDS)]).reshape(-1, 1), n, axis=1)
for table in (None, own):  # shared parameters, and each stroke's own
    integrator._advance(steps, tanh_u, np.zeros(n), *strokes, np.zeros(n), p, table,
                        np.empty((5, steps + 1, n)), np.zeros(n), np.zeros((5, n)), np.zeros(n))
from frog_env.kernel import outputs
from frog_env.physics.leg import LegParameters
lp, v = LegParameters(*model._kernel_params[1]), np.zeros((steps + 1, n))
outputs.body_point_samples(tanh_u, *strokes[:1], np.zeros(n), *strokes[1:], v, v, p, None, lp,
                           None, np.empty_like(v), np.empty_like(v))
from frog_env.kernel import peaks
thrust = np.sin(np.linspace(0.0, 3.0, steps + 1))[:, None] * np.ones(n)
peaks.sampled_extrema(thrust, np.full(n, steps // 2), 1.0, np.full(n, 1e-3), np.empty(n),
                      np.empty(n), np.zeros((9, n)), np.empty(n, np.int8))
builds = [integrator._advance, outputs.body_point_samples, peaks.sampled_extrema]
print(*(ir.count("fdiv <") for f in builds for ir in f.inspect_llvm().values()))
"""


@pytest.mark.slow
def test_the_loop_over_strokes_compiles_to_vector_code(tmp_path):
    """`integrator._advance` compiled on its own (an empty cache) divides vectors of doubles:
    its loop over strokes is vectorized, with the strokes' parameters shared and with each
    stroke's own; so is the body point's velocity (`outputs.body_point_samples`, the shipped
    reading's), and so are the force peaks' Newton steps (`peaks.sampled_extrema`). The
    kernel's copy of it is not enough: a process that compiles the kernel loads this build
    first, and every caller then runs it."""
    counts = _python_output(PACKED_DIVISIONS, NUMBA_CACHE_DIR=str(tmp_path)).split()
    assert len(counts) == 4 and all(int(c) > 0 for c in counts)
