# PPO on FrogSwim-v0 over a randomised population of frogs (domain randomisation): each
# episode's frog has its own foot length and body mass, drawn from about +-20 % of the
# calibrated ones, and observes them (normalised); one stroke from rest. The reward is speed
# under a peak joint power cap (2.23 W, half the calibrated frog's reference stroke's), whose
# best stroke moves with the frog: a long-footed frog swimming the calibrated frog's best
# stroke exceeds the cap. (Peak velocity alone would not need the population: its best
# stroke is the same corner of the action box for every frog.)
# `python benchmarks/ppo_randomized.py` scores it on held-out frogs against the same PPO
# trained on the calibrated frog alone.
FrogSwim-v0:
  env_kwargs:
    reward: power_limited_peak_velocity
    strokes: 1
    randomize:
      foot.length: [0.0254, 0.0382]   # m, 0.8-1.2 x the calibrated 0.0318
      body.mass: [0.0204, 0.0306]     # kg, 0.8-1.2 x the calibrated 0.0255
    observe_params: true
  n_envs: 16
  n_timesteps: 163840    # 320 updates of 512 strokes
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -0.5
  n_steps: 32            # 16 envs x 32 = 512 strokes per update
  batch_size: 128
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99            # irrelevant for one-step episodes
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0

# Run settings, read by `frogswim train`; RL Zoo does not read this block (its flags in brackets).
frogswim:
  seed: 0                # default seed (--seed)
  eval_freq: 16384       # timesteps between evaluations (--eval-freq)
  n_eval_episodes: 16    # episodes per evaluation (--eval-episodes)
  checkpoint_freq: 16384 # timesteps between checkpoints (--save-freq)
  torch_threads: 1       # torch threads (--num-threads)
