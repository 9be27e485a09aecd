"""The learning curve of a training run: `learning_curve.png` from its `evaluations.npz`
(SB3's EvalCallback log: the deterministic return of each evaluation episode, by timestep).

    learning_curve(run_dir)      # -> run_dir / "learning_curve.png", or None before any evaluation
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from frog_env.env.options import EnvOptions
from frog_env.env.rewards import reward_label
from frog_env.io import atomic_path

from .run_folder import saved_config

FILE = "learning_curve.png"


def evaluation_returns(run_dir: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(timesteps (n,), returns (n, episodes)) of the run's evaluations, checked finite."""
    path = Path(run_dir) / "evaluations.npz"
    with np.load(path) as logged:
        timesteps = np.asarray(logged["timesteps"], dtype=float)
        returns = np.asarray(logged["results"], dtype=float).reshape(len(timesteps), -1)
    if not (np.isfinite(timesteps).all() and np.isfinite(returns).all()):
        raise ValueError(f"{path}: the logged evaluations are not all finite")
    return timesteps, returns


def return_label(run_dir: str | Path) -> str:
    """The curve's y label: the return in its reward's words and unit, from the run's
    config (FrogSwim-v0's default reward where its env_kwargs name none)."""
    env_kwargs = saved_config(Path(run_dir)).get("env_kwargs") or {}
    reward = env_kwargs.get("reward", EnvOptions().reward)
    return f"episode return, deterministic policy: {reward_label(reward)}"


def learning_curve(run_dir: str | Path, title: str | None = None) -> Path | None:
    """Write `run_dir/learning_curve.png`: the mean evaluation return against timesteps, with
    the range over the evaluation episodes. None (nothing written) if the run has no
    evaluations yet."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    run = Path(run_dir)
    if not (run / "evaluations.npz").exists():
        return None
    timesteps, returns = evaluation_returns(run)
    if not len(timesteps):
        return None
    fig = Figure(figsize=(6.0, 3.6), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.fill_between(
        timesteps, returns.min(axis=1), returns.max(axis=1), alpha=0.25, label="range of episodes"
    )
    ax.plot(timesteps, returns.mean(axis=1), "o-", ms=3, label="mean evaluation return")
    ax.set_xlabel("timesteps (env steps)")
    ax.set_ylabel(return_label(run))
    ax.set_title(title or f"Learning curve of {run}")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic_path(run / FILE) as tmp:
        fig.savefig(tmp, format="png")
    return run / FILE
