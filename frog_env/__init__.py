"""frog_env: the anuran swimming model of Richards (2008) as a library and a Gymnasium env.

`import frog_env` registers `FrogSwim-v0` and loads the configuration only; the compiled
model (numba) is imported by the first use of a name that needs it.
"""

from gymnasium.envs.registration import register as _register

from .config import Config, ConfigError, load_config

__all__ = ["Config", "ConfigError", "FrogModel", "StrokeResult", "load_config", "load_model"]

_LAZY = {"FrogModel": "model", "StrokeResult": "model", "load_model": "model"}


def __getattr__(name):
    if name in _LAZY:
        from importlib import import_module

        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("frog_env")
        except PackageNotFoundError:  # running from a source tree that is not installed
            return "0+unknown"
    raise AttributeError(f"module 'frog_env' has no attribute {name!r}")


def __dir__():
    return sorted({*globals(), *_LAZY, "__version__"})


_register(
    id="FrogSwim-v0",
    entry_point="frog_env.env.single:FrogSwimEnv",
    vector_entry_point="frog_env.env.vector:FrogSwimVectorEnv",
)
