"""frog_env: the anuran swimming model of Richards (2008) as a library and a Gymnasium env.

`import frog_env` registers `FrogSwim-v0` and loads the configuration only; the compiled
model (numba) is imported by the first use of a name that needs it, and each submodule by
the first use of its name (`frog_env.model.SUMMARY_FIELDS`, `frog_env.torch_model`, ...).
"""

from gymnasium.envs.registration import register as _register

from .config import Config, ConfigError, load_config

__all__ = ["Config", "ConfigError", "FrogModel", "StrokeResult", "load_config", "load_model"]

_LAZY = {"FrogModel": "model", "StrokeResult": "model", "load_model": "model"}
# Reached as attributes, imported on first use: `import frog_env` stays light (no numba,
# torch, stable-baselines3 or ray until a name that needs one is used).
_SUBMODULES = (
    "agents",
    "cli",
    "compile",
    "config",
    "env",
    "io",
    "kernel",
    "model",
    "objectives",
    "physics",
    "progress",
    "research",
    "strokes",
    "torch_model",
)


def __getattr__(name):
    from importlib import import_module

    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return import_module(f".{name}", __name__)  # the import sets the attribute
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("frog_env")
        except PackageNotFoundError:  # running from a source tree that is not installed
            return "0+unknown"
    raise AttributeError(f"module 'frog_env' has no attribute {name!r}")


def __dir__():
    return sorted({*globals(), *_LAZY, *_SUBMODULES, "__version__"})


_register(
    id="FrogSwim-v0",
    entry_point="frog_env.env.single:FrogSwimEnv",
    vector_entry_point="frog_env.env.vector:FrogSwimVectorEnv",
)
