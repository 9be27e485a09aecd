"""The grid optimum of every one-stroke reward of FrogSwim-v0, and the variants' thresholds.

    python benchmarks/grid_optima.py [--check]

For each reward, the best constant stroke of the exhaustive 33 x 33 x 21 grid over the
action box (`frog_env.agents.policies.grid_search`, what `frogswim evaluate` compares a
learned stroke with), one stroke from rest, the env's other arguments at their defaults.
Each registered variant `FrogSwim<Reward>-v0` carries 0.98 of it as its spec's
`reward_threshold`: the level the shipped PPO configs are held to (docs/benchmarks.md). For
`target_speed`, whose optimum is 0 (the target met), the threshold is an error of 2 % of the
target speed. `economy` has no threshold: its optimum is the grid's smallest stroke (economy
grows without bound as the stroke vanishes, docs/biology.md); nor have the episode rewards
`distance_per_time` and `distance_per_work`, whose optimum depends on the episode's strokes
and glides.

Prints the table of FrogSwimEnv's manual and the `REWARD_THRESHOLDS` of frog_env/__init__.py;
`--check` exits with 1 where those registered differ from the ones computed here.
"""

from __future__ import annotations

import argparse
import math

import gymnasium as gym

import frog_env
from frog_env.agents.policies import grid_search

SOLVED_FRACTION = 0.98
TARGET_SPEED_TOLERANCE = 0.02  # of the target speed
ONE_STROKE_REWARDS = (
    "peak_velocity",
    "glide_velocity",
    "efficiency",
    "distance",
    "target_speed",
    "cost_peak_velocity",
    "cost_glide_velocity",
    "power_limited_peak_velocity",
)


def threshold(reward: str, optimum: float, env) -> float:
    if reward == "target_speed":
        return -TARGET_SPEED_TOLERANCE * env.unwrapped.options.target_speed
    return SOLVED_FRACTION * optimum


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare with the registered ones")
    args = parser.parse_args()
    rows, computed = [], {}
    for reward in ONE_STROKE_REWARDS:
        env = gym.make("FrogSwim-v0", reward=reward)
        best = grid_search(env)
        computed[reward] = float(f"{threshold(reward, best['reward'], env):.4g}")
        rows.append((reward, best))
    print("| reward | grid optimum | at (trans m/s, rot rad/s, phase) | reward_threshold |")
    print("| --- | --- | --- | --- |")
    for reward, best in rows:
        stroke = f"{best['trans']:.3f}, {best['rot']:.2f}, {best['phase']:+.2f}"
        print(f"| `{reward}` | {best['reward']:.4g} | {stroke} | {computed[reward]:.4g} |")
    print("\nREWARD_THRESHOLDS = {")
    for reward, value in computed.items():
        print(f'    "{reward}": {value!r},')
    print("}")
    if args.check:
        registered = frog_env.REWARD_THRESHOLDS
        differ = [
            r
            for r in computed
            if r not in registered or not math.isclose(registered[r], computed[r], rel_tol=1e-3)
        ]
        if differ or set(registered) != set(computed):
            raise SystemExit(f"registered thresholds differ for: {', '.join(differ) or 'the set'}")
        print("registered thresholds: as computed")


if __name__ == "__main__":
    main()
