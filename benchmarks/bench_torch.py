"""The torch twin against the compiled kernel, and gradient ascent against PPO, in one run.

0. Agreement: the largest difference between the twin's and the compiled model's summaries
   over 1000 random strokes of the whole box (phase in [-1, 1], v0 in [-0.3, 1.2] m/s),
   relative to max(|compiled value|, 1e-3 x the field's largest |value|).
1. Strokes/s of `TorchFrogModel.simulate` (no gradients, float64, CPU) and of the compiled
   `FrogModel.simulate` (series=False, work included), at batch 1 and 1089; the ratio.
2. Wall time of `frogswim optimize --reward R` until its best stroke first reaches 98 % of
   the grid optimum (and to its end, >= 0.999 of it), against PPO's training time until its
   deterministic stroke first reaches 98 % of the grid optimum (the shipped config
   configs/ppo_R.yaml, evaluated every 2048 timesteps, evaluation time not counted), for
   peak_velocity.

Each pair is timed alternately, medians reported (the machine's load hits both alike).

    python benchmarks/bench_torch.py [--threads 1] [--rounds 2] [--ppo-timesteps 40960] [--no-ppo]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

import frog_env
from frog_env.research.optimize import gradient_optimum, grid_optimum
from frog_env.torch_model import load_torch_model

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def seconds(run, *strokes):
    start = time.perf_counter()
    run(*strokes)
    return time.perf_counter() - start


def run_compiled(model, *strokes):
    model.simulate(*strokes, series=False)


def run_torch(model, *strokes):
    with torch.no_grad():
        model.simulate(*strokes)


def speed(repeats):
    """Median strokes/s of each, the two timed alternately (the machine's load hits both)."""
    rng = np.random.default_rng(0)
    compiled, twin = frog_env.load_model(), load_torch_model()
    out = {}
    for n in (1, 1089):
        trans, rot, phase = rng.uniform(0, 0.8, n), rng.uniform(0, 60, n), rng.uniform(-0.5, 0.5, n)
        tensors = tuple(torch.tensor(x) for x in (trans, rot, phase))
        run_compiled(compiled, trans, rot, phase)  # compile and warm up
        times = {"compiled": [], "torch": []}
        for _ in range(repeats):
            times["compiled"].append(seconds(run_compiled, compiled, trans, rot, phase))
            times["torch"].append(seconds(run_torch, twin, *tensors))
        rate = {k: n / float(np.median(v)) for k, v in times.items()}
        out[n] = {**rate, "torch_over_compiled": rate["torch"] / rate["compiled"]}
        print(
            f"batch {n:>5}: compiled {rate['compiled']:12.0f} strokes/s, torch "
            f"{rate['torch']:10.0f} strokes/s, torch / compiled = "
            f"{out[n]['torch_over_compiled']:.2e}"
        )
    return out


def agreement(n=1000):
    from frog_env.model import SUMMARY_FIELDS

    rng = np.random.default_rng(1)
    strokes = (
        rng.uniform(0, 0.8, n),
        rng.uniform(0, 60, n),
        rng.uniform(-1, 1, n),
        rng.uniform(-0.3, 1.2, n),
    )
    compiled = frog_env.load_model()
    twin = load_torch_model()
    expected = compiled.simulate(*strokes, series=False)
    with torch.no_grad():
        got = twin.simulate(*(torch.tensor(x) for x in strokes))
    worst = {}
    for name in SUMMARY_FIELDS:
        e, g = expected[name], got[name].numpy()
        scale = np.maximum(np.abs(e), 1e-3 * np.abs(e).max())
        worst[name] = float(np.max(np.abs(e - g) / scale))
    top = max(worst, key=worst.get)
    print(
        f"agreement over {n} strokes: largest relative difference {worst[top]:.1e} ({top}), "
        f"work reading {twin.work_reading}"
    )
    return worst


def ppo_time_to(reward, fraction, optimum, max_timesteps, chunk=2048):
    """PPO's learn() time until its deterministic stroke reaches fraction * optimum."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    from frog_env.agents.train import load_run_config, ppo_arguments
    from frog_env.env.sb3 import FrogSwimVecEnv

    config = load_run_config(CONFIGS / f"ppo_{reward}.yaml")
    env_kwargs = config.get("env_kwargs", {})
    agent = PPO(
        config["policy"],
        FrogSwimVecEnv(config["n_envs"], **env_kwargs),
        seed=config.get("seed"),
        device="cpu",
        policy_kwargs=config.get("policy_kwargs"),
        verbose=0,
        **ppo_arguments(config),
    )
    probe = gym.make("FrogSwim-v0", **env_kwargs)
    learning, done = 0.0, 0
    while done < max_timesteps:
        start = time.perf_counter()
        agent.learn(chunk, reset_num_timesteps=False)
        learning += time.perf_counter() - start
        done += chunk
        obs, _ = probe.reset(seed=0)
        action, _ = agent.predict(obs, deterministic=True)
        value = float(probe.step(action)[1])
        if value >= fraction * optimum:
            return {"seconds": learning, "timesteps": done, "reward": value}
    return {"seconds": None, "timesteps": done, "reward": value}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--rounds", type=int, default=2, help="optimize / PPO rounds")
    parser.add_argument("--ppo-timesteps", type=int, default=40960)
    parser.add_argument("--no-ppo", action="store_true", help="skip the PPO comparison")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    summary = {"threads": args.threads, "agreement": agreement(), "speed": speed(args.repeats)}
    reward = "peak_velocity"
    grid = grid_optimum(reward)
    target = 0.98 * grid["reward_value"]
    rounds = {"optimize": [], "optimize_to_98pct": [], "ppo_to_98pct": []}
    for _ in range(args.rounds):  # alternately, so that the machine's load hits both
        gradient = gradient_optimum(reward)
        rounds["optimize"].append(gradient["seconds"])
        rounds["optimize_to_98pct"].append(
            next(t for t, _, best in gradient["trace"] if best >= target)
        )
        if not args.no_ppo:
            ppo = ppo_time_to(reward, 0.98, grid["reward_value"], args.ppo_timesteps)
            rounds["ppo_to_98pct"].append(ppo["seconds"])
    ratio = gradient["compiled_reward_value"] / grid["reward_value"]
    summary["optimize"] = {
        "rounds": rounds,
        "evaluations": gradient["evaluations"],
        "ratio_to_grid": ratio,
    }
    median = {k: float(np.median(v)) if v and None not in v else None for k, v in rounds.items()}
    print(
        f"optimize --reward {reward}: {median['optimize']:.1f} s to {ratio:.6f} of the grid "
        f"optimum ({gradient['evaluations']} strokes), {median['optimize_to_98pct']:.1f} s to 98 %"
    )
    if not args.no_ppo:
        if median["ppo_to_98pct"] is None:
            print(f"PPO: below 98 % of the grid optimum within {args.ppo_timesteps} timesteps")
        else:
            print(
                f"PPO to 98 %: {median['ppo_to_98pct']:.1f} s ({ppo['timesteps']} timesteps); "
                f"optimize to 98 % / PPO to 98 % = "
                f"{median['optimize_to_98pct'] / median['ppo_to_98pct']:.2f}"
            )
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
