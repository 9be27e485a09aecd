# PPO on FrogSwim-v0, a stroke-and-glide rhythm: 5 strokes from rest, each action also sets
# the glide before the next stroke (glide_action, 0 to 0.5 s); reward "distance_per_time",
# the episode's distance over its time (strokes and glides), so the return is D / T.
# Quality bar and the grid baseline (best constant stroke with best constant glide):
# python benchmarks/ppo_rhythm_quality.py; docs/biology.md.
FrogSwim-v0:
  env_kwargs:
    reward: distance_per_time
    strokes: 5
    glide_action: true
    max_glide: 0.5
  n_envs: 8
  n_timesteps: 122880    # 120 updates of 1024 steps (about 24 000 episodes)
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -0.5
  n_steps: 128           # 8 envs x 128 = 1024 strokes per update
  batch_size: 256
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 1.0             # the return is the episode's D / T only undiscounted
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0

# Run settings, read by `frogswim train`; RL Zoo does not read this block (its flags in brackets).
frogswim:
  seed: 0                # default seed (--seed)
  eval_freq: 8192        # timesteps between evaluations (--eval-freq)
  n_eval_episodes: 4     # episodes per evaluation (--eval-episodes)
  checkpoint_freq: 8192  # timesteps between checkpoints (--save-freq)
  torch_threads: 1       # torch threads (--num-threads)
