"""PPO on the objectives of `frogswim biology --ppo` (docs/biology.md): does a learner find the
optima the exhaustive grid finds, and how far are its strokes from the frogs'?"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

from ..io import write_yaml
from ..research.biology import PPO_OBJECTIVES
from ..research.frogs import STROKE_AXES, live_frogs
from .policies import rollout_return
from .run_config import ENV_ID
from .train import train


def ppo_subset(
    result: dict,
    out_dir: Path,
    config: str | None = None,
    timesteps: int | None = None,
    seed: int = 0,
) -> list[dict]:
    """PPO (the shipped one-stroke config, its reward swapped) on `PPO_OBJECTIVES` and on each
    parametric objective at its parameter closest to the frogs: the learned stroke against
    the grid optimum and the frogs. Needs the `agents` extra."""
    base = yaml.safe_load(
        (resources.files("frog_env") / "configs" / "ppo_peak_velocity.yaml").read_text()
    )[ENV_ID]
    frogs = live_frogs()
    by_label = {x["label"]: x for x in result["instances"]}
    chosen = [(name, {}) for name in PPO_OBJECTIVES]
    for name, fam in result["families"].items():
        argument = (
            fam["best_parameter"]
            if fam["parameter"] == "cost_weight"
            else fam["best_parameter"] * result["reference"]["peak_joint_power_W"]
        )
        chosen.append((fam["best_label"], {"reward": name, fam["parameter"]: argument}))
    rows = []
    for label_, extra in chosen:
        env_kwargs = {**base["env_kwargs"], "reward": label_, **extra}
        if config:
            env_kwargs["config"] = config
        run = out_dir / "ppo" / env_kwargs["reward"]
        write_yaml(run / "source.yaml", {ENV_ID: {**base, "env_kwargs": env_kwargs}})
        agent = train(run / "source.yaml", run, timesteps=timesteps, seed=seed, progress=False)
        learned_return, strokes = rollout_return(gym.make(ENV_ID, **env_kwargs), agent, seed=seed)
        learned = np.array(strokes[0])
        optimum = by_label[label_]["optimum"]
        distances = [float(f.distances(learned)) for f in frogs]
        rows.append(
            {
                "objective": label_,
                "run": str(run),
                "timesteps": int(agent.num_timesteps),
                "seed": seed,
                "learned": {
                    **dict(zip(STROKE_AXES, learned.tolist(), strict=True)),
                    "value": learned_return,
                },
                "fraction_of_optimum": learned_return / optimum["value"],
                "frog_distances": distances,
                "mean_distance": float(np.mean(distances)),
            }
        )
    return rows
