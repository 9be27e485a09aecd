"""`FrogSwim-v0` (docs/architecture.md): the single env (`single`), its batched vector env
(`vector`), the arguments and conversions they share (`task`), the rules both call
(`rules`, compiled), the Stable-Baselines3 adapter (`sb3`, which imports SB3) and the top
view (`rendering`). Uses only the public face: `frog_env.model`, `config`, `objectives`."""

from .single import FrogSwimEnv
from .vector import FrogSwimVectorEnv

__all__ = ["FrogSwimEnv", "FrogSwimVectorEnv"]
