# APG on FrogSwim-v0, a stroke-and-glide rhythm (the task of ppo_rhythm): 5 strokes from rest,
# each action also sets the glide before the next stroke; reward distance_per_time (D / T).
# The policy is trained by backpropagating each episode's return through the torch twin's
# strokes (frog_env.agents.apg; docs/torch_model.md). Every episode starts from rest, so
# one env a step is enough: more envs would repeat the same episode.
FrogSwim-v0:
  env_kwargs:
    reward: distance_per_time
    strokes: 5
    glide_action: true
    max_glide: 0.5
  n_envs: 1
  n_timesteps: 400      # 80 updates of one 5-stroke episode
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
