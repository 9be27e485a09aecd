"""The PPO quality bar, measured in one process.

1. For each one-stroke reward, PPO with the shipped config, for seeds 0, 1, 2: the learned
   stroke's reward as a fraction of the exhaustive-grid optimum (target >= 0.98 for 3 of 3).
2. For ppo_sprint: the learned policy's episode return against the best constant stroke's
   (target: the policy is better).
3. For ppo_rhythm (strokes and glides, reward distance_per_time): the learned return against
   the best constant stroke with the best constant glide (benchmarks/ppo_rhythm_quality.py;
   target >= 0.98 for 3 of 3).
4. PPO's timesteps/s on FrogSwim-v0 against PPO on a zero-cost VecEnv with the same spaces
   and the same PPO settings (target >= 90 %).

    python benchmarks/ppo_quality.py [--seeds 0 1 2] [--configs NAME ...] [--out runs/quality]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from ppo_rhythm_quality import rhythm_quality

from frog_env.agents.evaluate import evaluate
from frog_env.agents.train import load_run_config, ppo_arguments, train
from frog_env.io import write_json

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
ONE_STROKE = ("ppo_peak_velocity", "ppo_glide_velocity", "ppo_efficiency")


def zero_cost_env(n_envs, observation_space, action_space):
    """A VecEnv with FrogSwim's spaces whose step costs (almost) nothing."""
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv

    class ZeroCost(VecEnv):
        def reset(self):
            return np.zeros((self.num_envs, *observation_space.shape), np.float32)

        def step_async(self, actions):
            pass

        def step_wait(self):
            obs = self.reset()
            infos = [{"terminal_observation": obs[i]} for i in range(self.num_envs)]
            return obs, np.zeros(self.num_envs, np.float32), np.ones(self.num_envs, bool), infos

        def close(self):
            pass

        def get_attr(self, name, indices=None):
            return [None] * self.num_envs

        def set_attr(self, name, value, indices=None):
            pass

        def env_method(self, name, *args, indices=None, **kwargs):
            return [None] * self.num_envs

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * self.num_envs

    return ZeroCost(n_envs, observation_space, action_space)


def ppo_throughput(config_name: str, timesteps: int = 16384, rounds: int = 5):
    """Timesteps/s of PPO.learn on FrogSwim and on the zero-cost env, interleaved."""
    import torch
    from stable_baselines3 import PPO

    from frog_env.env.sb3 import FrogSwimVecEnv

    config = load_run_config(CONFIGS / f"{config_name}.yaml")
    torch.set_num_threads(config["torch_threads"])
    ppo_kwargs = ppo_arguments(config)
    frog = FrogSwimVecEnv(config["n_envs"], **config.get("env_kwargs", {}))
    zero = zero_cost_env(config["n_envs"], frog.observation_space, frog.action_space)
    rates = {"frog": [], "zero": []}
    for _ in range(rounds):
        for name, env in (("frog", frog), ("zero", zero)):
            agent = PPO(
                config["policy"],
                env,
                policy_kwargs=config.get("policy_kwargs"),
                seed=0,
                device="cpu",
                **ppo_kwargs,
            )
            start = time.perf_counter()
            agent.learn(timesteps)
            rates[name].append(timesteps / (time.perf_counter() - start))
    return {k: float(np.median(v)) for k, v in rates.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument(
        "--configs",
        nargs="+",
        default=[*ONE_STROKE, "ppo_sprint", "ppo_rhythm"],
        help="which bars to measure (default: all)",
    )
    parser.add_argument("--no-throughput", action="store_true", help="skip the throughput ratio")
    parser.add_argument("--out", default=None, help="keep the runs here (default: a temp dir)")
    args = parser.parse_args()
    root = Path(args.out or tempfile.mkdtemp(prefix="ppo_quality_"))
    summary = {"one_stroke": {}, "sprint": {}}
    start = time.perf_counter()
    for name in (n for n in ONE_STROKE if n in args.configs):
        ratios = []
        for seed in args.seeds:
            run = root / f"{name}_seed{seed}"
            train(CONFIGS / f"{name}.yaml", run, seed=seed, progress=False)
            ratios.append(evaluate(run)["ratio"])
        passed = sum(r >= 0.98 for r in ratios)
        summary["one_stroke"][name] = {"ratios": ratios, "passed": passed}
        print(
            f"{name:<22} learned / grid optimum: "
            + ", ".join(f"{r:.4f}" for r in ratios)
            + f"  ({passed}/{len(ratios)} >= 0.98)"
        )
    for seed in args.seeds if "ppo_sprint" in args.configs else ():
        run = root / f"ppo_sprint_seed{seed}"
        train(CONFIGS / "ppo_sprint.yaml", run, seed=seed, progress=False)
        result = evaluate(run)
        summary["sprint"][seed] = {
            "learned": result["learned"]["reward"],
            "best_constant": result["optimum"]["reward"],
        }
        better = result["learned"]["reward"] > result["optimum"]["reward"]
        print(
            f"ppo_sprint seed {seed}: learned return {result['learned']['reward']:.4f}, "
            f"best constant stroke {result['optimum']['reward']:.4f} "
            f"({'better' if better else 'NOT better'})"
        )
    if "ppo_rhythm" in args.configs:
        rhythm = rhythm_quality(args.seeds, root / "rhythm")
        summary["rhythm"] = {k: rhythm[k] for k in ("baseline", "runs", "bar", "passed")}
        print(
            "ppo_rhythm learned / best constant stroke and glide: "
            + ", ".join(f"{r['ratio']:.4f}" for r in rhythm["runs"])
            + f"  ({rhythm['passed']}/{len(rhythm['runs'])} >= {rhythm['bar']})"
        )
    if not args.no_throughput:
        rates = ppo_throughput("ppo_peak_velocity")
        summary["throughput"] = rates
        print(
            f"PPO timesteps/s: FrogSwim {rates['frog']:.0f}, zero-cost env "
            f"{rates['zero']:.0f} = {100 * rates['frog'] / rates['zero']:.0f} %  (target >= 90 %)"
        )
    summary["seconds"] = time.perf_counter() - start
    write_json(root / "quality.json", summary)
    print(f"runs and quality.json in {root} ({summary['seconds']:.0f} s)")


if __name__ == "__main__":
    main()
