"""frog_env: the anuran swimming model of Richards (2008) as a library and a Gymnasium env."""
from importlib.metadata import PackageNotFoundError, version

from .config import Config, ConfigError, load_config
from .model import FrogModel, StrokeResult, load_model

try:
    __version__ = version("frog_env")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["Config", "ConfigError", "FrogModel", "StrokeResult", "load_config", "load_model"]

from gymnasium.envs.registration import register as _register

_register(
    id="FrogSwim-v0",
    entry_point="frog_env.swim_env:FrogSwimEnv",
    vector_entry_point="frog_env.swim_env:FrogSwimVectorEnv",
)
