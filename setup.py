"""Builds the ahead-of-time kernels (`frog_env.precompiled`) with the package; everything
else about the package is in pyproject.toml. If they cannot be built, the package installs
without them and numba compiles the same code on first use."""

import sys
import types
from pathlib import Path

from setuptools import setup
from setuptools.command import build_ext

# The kernel modules, imported without the package's __init__ (which needs gymnasium).
package = types.ModuleType("frog_env")
package.__path__ = [str(Path(__file__).parent / "frog_env")]
sys.modules["frog_env"] = package

from frog_env import precompiled  # noqa: E402

kernels = precompiled.extension()  # also gives build_ext numba.pycc's compile step
# numba's C helpers (absolute paths into the installed numba) are given to the build only:
# they are not the package's sources, and an sdist must not list them.
numba_sources, kernels.sources, kernels.depends = kernels.sources, [], []


class BuildExtensions(build_ext.build_ext):
    def build_extension(self, ext):
        ext.sources = numba_sources
        try:
            super().build_extension(ext)
        except Exception as exc:  # numba's errors are not distutils', which `optional` skips
            print(
                f"warning: frog_env's ahead-of-time kernels were not built ({exc}); numba "
                "compiles them on first use instead",
                file=sys.stderr,
            )


setup(ext_modules=[kernels], cmdclass={"build_ext": BuildExtensions})
