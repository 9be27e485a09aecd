"""A reward of your own, without editing the package: a Gymnasium wrapper over FrogSwim-v0.

    python examples/custom_reward.py [--weight 0.3] [--samples 400]

Every step's `info` holds every summary of the stroke just swum (`model.simulate(...)
.summary()`: peak and glide velocity, distance, impulses, peak thrust, ... and, with a reward
that needs the legs' work, joint work and efficiency), so a new reward is a formula of
`info`. Here: peak velocity less `weight` per newton of peak thrust, a frog that spares its
feet. A wrapper is the way for a user: the package stays as installed, and the reward works
with any trainer. The compiled registry (`frog_env/env/rewards.py`, one `@reward` function)
is the way for a reward that joins the package: it runs inside the vector env's compiled
loop, and its edit rebuilds every kernel (docs/architecture.md, "Where to edit").
"""

import argparse

import gymnasium as gym
import numpy as np

import frog_env  # noqa: F401  (registers FrogSwim-v0)


class SparingFeet(gym.Wrapper):
    """FrogSwim-v0 with reward = peak velocity - weight * peak thrust (m/s, N)."""

    def __init__(self, env, weight: float):
        super().__init__(env)
        self.weight = weight

    def step(self, action):
        obs, _, terminated, truncated, info = self.env.step(action)
        reward = info["peak_velocity"] - self.weight * info["peak_thrust"]
        return obs, reward, terminated, truncated, info


class SparingFeetVector(gym.vector.VectorWrapper):
    """The same reward over a vector env in NEXT_STEP autoreset mode, whose infos are arrays
    over its envs, masked where an env swam no stroke (the reset step after an episode)."""

    def __init__(self, envs, weight: float):
        super().__init__(envs)
        self.weight = weight

    def step(self, actions):
        obs, rewards, terminated, truncated, info = self.env.step(actions)
        if "peak_velocity" in info:
            swum = info["_peak_velocity"]
            own = info["peak_velocity"] - self.weight * info["peak_thrust"]
            rewards = np.where(swum, own, rewards)
        return obs, rewards, terminated, truncated, info


parser = argparse.ArgumentParser()
parser.add_argument("--weight", type=float, default=0.3, help="m/s per N of peak thrust")
parser.add_argument("--samples", type=int, default=400, help="random strokes to try")
args = parser.parse_args()

# The best of random strokes, one stroke each, through the vector env: one batched step.
envs = SparingFeetVector(
    gym.make_vec(
        "FrogSwim-v0",
        num_envs=args.samples,
        vectorization_mode="vector_entry_point",
        autoreset_mode=gym.vector.AutoresetMode.NEXT_STEP,
    ),
    args.weight,
)
envs.reset(seed=0)
actions = np.random.default_rng(0).uniform(-1, 1, (args.samples, 3)).astype(np.float32)
_, rewards, _, _, info = envs.step(actions)
best = int(np.argmax(rewards))
stroke = {key: float(info[key][best]) for key in ("trans", "rot", "phase")}

# The single env, wrapped, gives the same reward for the same stroke.
env = SparingFeet(gym.make("FrogSwim-v0"), args.weight)
env.reset(seed=0)
_, reward, _, _, _ = env.step(actions[best])
print(
    f"best of {args.samples}: trans {stroke['trans']:.6f} m/s, rot {stroke['rot']:.6f} rad/s, "
    f"phase {stroke['phase']:+.6f}"
)
print(f"reward {float(rewards[best]):.6f} (vector env), {reward:.6f} (single env)")
