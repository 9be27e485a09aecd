"""frog_env: the anuran swimming model of Richards (2008) as a library and a Gymnasium env.

`import frog_env` registers `FrogSwim-v0` and loads the configuration only; the compiled
model (numba) is imported by the first use of a name that needs it.
"""


def _answer_signals_from_the_start() -> None:
    """In a `frogswim` process (the script, or `python -m frog_env.cli`), a Ctrl-C or a
    SIGTERM during its imports ends it with the one line it gives at any later moment
    (frog_env.cli takes over once imported); signals the caller ignores stay ignored."""
    import os
    import signal
    import sys
    import threading

    argv = getattr(sys, "orig_argv", [])
    program = os.path.basename(sys.argv[0] if sys.argv else "") == "frogswim" or (
        "-m" in argv[:-1] and argv[argv.index("-m") + 1] == "frog_env.cli"
    )
    if not program or threading.current_thread() is not threading.main_thread():
        return

    def stop(signum, frame):
        os.write(
            2, b"frogswim: interrupted\n" if signum == signal.SIGINT else b"frogswim: terminated\n"
        )
        os._exit(128 + signum)

    for signum, default in (
        (signal.SIGINT, signal.default_int_handler),
        (signal.SIGTERM, signal.SIG_DFL),
    ):
        if signal.getsignal(signum) is default:
            signal.signal(signum, stop)


_answer_signals_from_the_start()

from gymnasium.envs.registration import register as _register  # noqa: E402

from .config import Config, ConfigError, load_config  # noqa: E402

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
