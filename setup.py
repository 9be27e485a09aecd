"""Builds the ahead-of-time kernels (`frog_env.compile.precompiled`) with the package;
everything else about the package is in pyproject.toml. If they cannot be built, the package
installs without them and numba compiles the same code on first use."""

import sys
import types
from pathlib import Path

from setuptools import setup
from setuptools.command import build_ext

# The package and the wings the entry points live in, imported without their __init__
# (which would need gymnasium, not a build requirement).
ROOT = Path(__file__).parent / "frog_env"
for name, folder in (("frog_env", ROOT), *((f"frog_env.{w}", ROOT / w) for w in ("env",))):
    package = types.ModuleType(name)
    package.__path__ = [str(folder)]
    sys.modules[name] = package

from frog_env.compile import precompiled  # noqa: E402


def _say(line: str) -> None:
    """One line for the user: on the terminal itself where the build has one (pip hides the
    build's stdout and stderr unless -v is given), else on stderr."""
    try:
        with open("/dev/tty", "w") as terminal:
            print(line, file=terminal)
    except OSError:  # no terminal (CI, a container without one): stderr, for the log
        print(line, file=sys.stderr)


def _skipped(exc: Exception) -> None:
    _say(
        f"warning: frog_env's ahead-of-time kernels are not built ({exc}); numba compiles "
        "the same code on first use instead"
    )


try:  # numba.pycc may be missing (it is pending deprecation), or the JIT disabled
    from frog_env.env import rules
    from frog_env.kernel import integrator

    kernels = precompiled.extension({**integrator.ahead_of_time(), **rules.ahead_of_time()})
except Exception as exc:
    _skipped(exc)
    setup()
else:
    # numba's C helpers (absolute paths into the installed numba) are given to the build
    # only: they are not the package's sources, and an sdist must not list them.
    numba_sources, kernels.sources, kernels.depends = kernels.sources, [], []
    kernels.optional = True  # a failed C build (no compiler) is skipped, editable or not

    class BuildExtensions(build_ext.build_ext):
        def build_extension(self, ext):
            ext.sources = numba_sources
            _say("frog_env: compiling the ahead-of-time kernels (a minute or two) ...")
            try:
                super().build_extension(ext)
            except Exception as exc:  # numba's errors, which `optional` does not cover
                _skipped(exc)
            else:
                _say("frog_env: ahead-of-time kernels built")

    setup(ext_modules=[kernels], cmdclass={"build_ext": BuildExtensions})
