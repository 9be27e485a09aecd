# APG on FrogSwim-v0, reward "efficiency": one stroke from rest, phase free (the task of ppo_efficiency).
# The policy is trained by backpropagating each episode's return through the torch twin's
# strokes (frog_env.agents.apg; docs/torch_model.md). Every episode starts from rest, so
# one env a step is enough: more envs would repeat the same episode.
FrogSwim-v0:
  env_kwargs:
    reward: efficiency
    strokes: 1
  n_envs: 1
  n_timesteps: 200      # 200 updates of one stroke
  policy_kwargs:
    net_arch: [64, 64]
  learning_rate: lin_1.0e-2   # Adam's step, falling linearly to 0 over the run
  max_grad_norm: 1.0
  exploration_noise: 0.0

# Run settings, read by `frogswim train` (as in the PPO configs).
frogswim:
  algo: apg
  seed: 0
  eval_freq: 10          # timesteps between evaluations (in the compiled env)
  n_eval_episodes: 1     # the episodes are deterministic
  checkpoint_freq: 100
  torch_threads: 1
