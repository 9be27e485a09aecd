"""PPO (Stable-Baselines3) on FrogSwimVecEnv: 16 envs stepped in one batched call, the fastest
stroke learned, and held against the registered "solved" level of its reward.

    python examples/ppo_vecenv.py [--timesteps 16384] [--seed 0]

FrogSwimVecEnv is an SB3 VecEnv over the compiled vector env; `env_kwargs` are those of
`gym.make("FrogSwim-v0", ...)`. `frogswim train` does the same with a run folder,
checkpoints, evaluations and TensorBoard logs (docs/runs.md).
"""

import argparse

import gymnasium as gym
from stable_baselines3 import PPO

import frog_env
from frog_env.env.sb3 import FrogSwimVecEnv

parser = argparse.ArgumentParser()
parser.add_argument("--timesteps", type=int, default=16384)
parser.add_argument("--seed", type=int, default=0)
args = parser.parse_args()

reward = "peak_velocity"
envs = FrogSwimVecEnv(16, reward=reward)
agent = PPO(
    "MlpPolicy",
    envs,
    n_steps=32,  # 16 envs x 32 = 512 strokes per update
    batch_size=128,
    policy_kwargs={"net_arch": [64, 64], "log_std_init": -0.5},
    seed=args.seed,
    device="cpu",
)
agent.learn(total_timesteps=args.timesteps)

# The learned stroke, one deterministic episode (one stroke from rest) in a single env.
env = gym.make(frog_env.variant_id(reward))
obs, _ = env.reset(seed=args.seed)
action, _ = agent.predict(obs, deterministic=True)
_, learned, _, _, info = env.step(action)
solved = env.spec.reward_threshold  # 0.98 of the exhaustive-grid optimum
print(
    f"learned stroke: trans {info['trans']:.4f} m/s, rot {info['rot']:.3f} rad/s, "
    f"phase {info['phase']:+.4f}"
)
print(
    f"return {learned:.6f} m/s; solved at {solved} ({'solved' if learned >= solved else 'not yet'})"
)
