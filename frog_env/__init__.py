"""frog_env: the anuran swimming model of Richards (2008) as a library and a Gymnasium env.

`import frog_env` registers `FrogSwim-v0` and loads the configuration only; the compiled
model (numba) is imported by the first use of a name that needs it, and each submodule by
the first use of its name (`frog_env.model.SUMMARY_FIELDS`, `frog_env.torch_model`, ...).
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

__all__ = [
    "REWARD_THRESHOLDS",
    "Config",
    "ConfigError",
    "FrogModel",
    "StrokeResult",
    "load_config",
    "load_model",
    "variant_id",
]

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


_ENTRY_POINTS = {
    "entry_point": "frog_env.env.single:FrogSwimEnv",
    "vector_entry_point": "frog_env.env.vector:FrogSwimVectorEnv",
}
_register(id="FrogSwim-v0", **_ENTRY_POINTS)

# The spec's `reward_threshold` of each variant FrogSwim<Reward>-v0 (FrogSwim-v0 with that
# reward, its other arguments at their defaults): 0.98 of the reward's exhaustive-grid
# optimum at the shipped config, the level the PPO configs are held to; for target_speed,
# an error of 2 % of the target speed. Computed by `python benchmarks/grid_optima.py`
# (`--check` compares; tests/test_first_hour.py recomputes them from the model).
REWARD_THRESHOLDS = {
    "peak_velocity": 1.008,
    "glide_velocity": 0.6954,
    "efficiency": 0.283,
    "distance": 0.02993,
    "target_speed": -0.01,
    "cost_peak_velocity": 0.278,
    "cost_glide_velocity": 0.278,
    "power_limited_peak_velocity": 0.7672,
}


def variant_id(reward: str) -> str:
    """The registered variant of FrogSwim-v0 with `reward`: `peak_velocity` ->
    `FrogSwimPeakVelocity-v0`."""
    return "FrogSwim" + "".join(word.capitalize() for word in reward.split("_")) + "-v0"


for _reward, _threshold in REWARD_THRESHOLDS.items():
    _register(
        id=variant_id(_reward),
        kwargs={"reward": _reward},
        reward_threshold=_threshold,
        **_ENTRY_POINTS,
    )
