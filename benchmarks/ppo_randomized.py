"""Domain randomisation against training on one frog, on held-out frogs, in one process.

PPO trained with `configs/ppo_power_limited_randomized.yaml` (a population: each episode's
frog its own foot length and body mass, observed) against the same PPO, same seed and
timesteps, trained on the calibrated frog alone (the config without `randomize`). Both are
scored on held-out frogs, drawn from the same ranges with another seed: the reward of each
policy's deterministic stroke for the frog (one stroke from rest, the frog set by
`set_params`) as a fraction of the frog's own optimum, the best of an exhaustive 33 x 33 x 21
grid over the action box (one batched `simulate` of every frog's grid, each stroke with its
frog's parameters).

    python benchmarks/ppo_randomized.py [--frogs 64] [--seed 0] [--timesteps N] [--out DIR]
"""

import argparse
import copy
import tempfile
import time
from pathlib import Path

import numpy as np

from frog_env import objectives
from frog_env.agents.train import train
from frog_env.config import read_yaml
from frog_env.env import FrogSwimVectorEnv
from frog_env.env.task import POWER_CAP_FRACTION
from frog_env.io import write_json

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "ppo_power_limited_randomized.yaml"
GRID = (33, 33, 21)


def held_out_frogs(ranges: dict, n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {key: rng.uniform(low, high, n) for key, (low, high) in ranges.items()}


def grid_optima(env_kwargs: dict, frogs: dict[str, np.ndarray]) -> np.ndarray:
    """Each frog's best reward over the grid, in one batched call (frogs x strokes)."""
    model = FrogSwimVectorEnv(num_envs=1, **env_kwargs).model
    cap = POWER_CAP_FRACTION * float(objectives.reference_stroke(model).peak_joint_power)
    s = model.config.stroke
    axes = (
        np.linspace(0, s.max_translational_velocity, GRID[0]),
        np.linspace(0, s.max_rotational_velocity, GRID[1]),
        np.linspace(-0.5, 0.5, GRID[2]),
    )
    strokes = [a.ravel() for a in np.meshgrid(*axes, indexing="ij")]
    params = {key: values[:, None] for key, values in frogs.items()}
    res = model.simulate(*strokes, params=params, series=False)
    return objectives.power_limited_speed(res.peak_velocity, res.peak_joint_power, cap).max(axis=1)


def scores(agent, env_kwargs: dict, frogs: dict[str, np.ndarray]) -> np.ndarray:
    """Each frog's reward of the policy's deterministic stroke, one stroke from rest."""
    n = len(next(iter(frogs.values())))
    env = FrogSwimVectorEnv(num_envs=n, **env_kwargs)
    env.reset(seed=0)
    env.set_params({key: values for key, values in frogs.items()})
    obs, _ = env.reset(seed=0)  # the set frogs, observed where the policy observes them
    actions, _ = agent.predict(obs, deterministic=True)
    _, rewards, *_ = env.step(actions)
    return rewards


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frogs", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timesteps", type=int)
    parser.add_argument("--out", help="write randomized.json here")
    args = parser.parse_args()
    randomized = read_yaml(CONFIG)
    calibrated = copy.deepcopy(randomized)
    for key in ("randomize", "observe_params"):
        calibrated["FrogSwim-v0"]["env_kwargs"].pop(key)
    ranges = randomized["FrogSwim-v0"]["env_kwargs"]["randomize"]
    frogs = held_out_frogs(ranges, args.frogs, seed=12345)
    optima = grid_optima(calibrated["FrogSwim-v0"]["env_kwargs"], frogs)
    result = {"frogs": args.frogs, "seed": args.seed, "ranges": ranges, "grid": list(GRID)}
    with tempfile.TemporaryDirectory() as tmp:
        for name, config in (("calibrated", calibrated), ("randomized", randomized)):
            start = time.perf_counter()
            agent = train(
                config, Path(tmp) / name, timesteps=args.timesteps, seed=args.seed, progress=False
            )
            seconds = time.perf_counter() - start
            env_kwargs = config["FrogSwim-v0"]["env_kwargs"]
            ratio = scores(agent, env_kwargs, frogs) / optima
            result[name] = {
                "train_seconds": seconds,
                "timesteps": int(agent.num_timesteps),
                "mean": float(ratio.mean()),
                "median": float(np.median(ratio)),
                "min": float(ratio.min()),
                "share_at_098": float(np.mean(ratio >= 0.98)),
            }
    print(
        f"{args.frogs} held-out frogs (foot length {ranges['foot.length']} m, body mass "
        f"{ranges['body.mass']} kg), reward power_limited_peak_velocity, one stroke from rest;"
        f" each policy's stroke over the frog's own {'x'.join(map(str, GRID))} grid optimum:"
    )
    for name in ("calibrated", "randomized"):
        r = result[name]
        print(
            f"  trained on {name:<10}: mean {r['mean']:.3f}, median {r['median']:.3f}, "
            f"min {r['min']:.3f}, frogs >= 0.98: {100 * r['share_at_098']:.0f} %  "
            f"({r['timesteps']} steps, {r['train_seconds']:.0f} s)"
        )
    if args.out:
        write_json(Path(args.out) / "randomized.json", result)


if __name__ == "__main__":
    main()
