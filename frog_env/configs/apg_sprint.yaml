# APG on FrogSwim-v0, "sprint to a cruising speed" (the task of ppo_sprint): 5 strokes from
# rest, each followed by 0.1 s of glide; reward target_speed = -|speed handed on - 0.5 m/s|.
# The policy is trained by backpropagating each episode's return through the torch twin's
# strokes (frog_env.agents.apg; docs/torch_model.md). Every episode starts from rest, so
# one env a step is enough: more envs would repeat the same episode.
FrogSwim-v0:
  env_kwargs:
    reward: target_speed
    target_speed: 0.5
    strokes: 5
    glide_duration: 0.1
  n_envs: 1
  n_timesteps: 3200     # 640 updates of one 5-stroke episode
  policy_kwargs:
    net_arch: [64, 64]
  learning_rate: lin_1.0e-2   # Adam's step, falling linearly to 0 over the run
  max_grad_norm: 1.0
  exploration_noise: 0.0

# Run settings, read by `frogswim train` (as in the PPO configs).
frogswim:
  algo: apg
  seed: 0
  eval_freq: 50          # timesteps between evaluations (in the compiled env)
  n_eval_episodes: 1     # the episodes are deterministic
  checkpoint_freq: 200
  torch_threads: 1
