"""Ray Tune over seeds: PPO with the shipped peak-velocity config, one trial per seed, each
a normal `frogswim train` run folder, the learned strokes gathered in one table.

    python examples/ray_tune_seeds.py [--seeds 0 1 2] [--timesteps 8192] [--out runs/tune_seeds]

`frogswim experiment --config seeds` is the command for the same (resumable, with
results.csv and summary.md, docs/scaling.md); this is the recipe for a Tune script of your own.
"""

import argparse
from pathlib import Path

import ray
from ray import tune


def trial(params: dict) -> None:
    """One seed: train into its own run folder, then one deterministic episode."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    import frog_env
    from frog_env.agents.policies import rollout_return
    from frog_env.agents.train import train
    from frog_env.config import config_path

    run = Path(params["out"]) / f"seed_{params['seed']}"
    train(
        config_path("ppo_peak_velocity"),  # a shipped config's file
        run,
        timesteps=params["timesteps"],
        seed=params["seed"],
        resume=True,
        progress=False,
    )
    env = gym.make(frog_env.variant_id("peak_velocity"))
    learned, strokes = rollout_return(env, PPO.load(run / "model.zip", device="cpu"))
    trans, rot, phase = strokes[0]
    tune.report(
        {
            "return": learned,
            "solved": learned >= env.spec.reward_threshold,
            "trans": trans,
            "rot": rot,
            "phase": phase,
        }
    )


parser = argparse.ArgumentParser()
parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
parser.add_argument("--timesteps", type=int, default=8192)
parser.add_argument("--cpus", type=int, default=2, help="CPUs of the local Ray")
parser.add_argument("--out", type=Path, default=Path("runs/tune_seeds"))
args = parser.parse_args()
out = args.out.resolve()

ray.init(address="local", num_cpus=args.cpus, include_dashboard=False, log_to_driver=False)
try:
    tuner = tune.Tuner(
        tune.with_resources(trial, {"cpu": 1}),
        param_space={
            "seed": tune.grid_search(args.seeds),
            "timesteps": args.timesteps,
            "out": str(out / "trials"),
        },
        run_config=tune.RunConfig(name="tune", storage_path=str(out), verbose=0),
    )
    results = tuner.fit()
finally:
    ray.shutdown()
if results.errors:
    raise SystemExit(f"{len(results.errors)} trial(s) failed: {results.errors[0]}")

for result in sorted(results, key=lambda r: r.config["seed"]):
    m = result.metrics
    print(
        f"seed {result.config['seed']}: return {m['return']:.6f} at trans {m['trans']:.6f}, "
        f"rot {m['rot']:.6f}, phase {m['phase']:+.6f} ({'solved' if m['solved'] else 'not yet'})"
    )
