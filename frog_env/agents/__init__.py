"""PPO on FrogSwim-v0 (stable-baselines3, torch): training from an RL Zoo hyperparameter
file (`train`), a run's evaluation against the grid optimum and the live frogs
(`evaluate`), scripted constant-stroke baselines (`policies`) and grids of runs on Ray
Tune (`experiment`). Imports torch and SB3; `import frog_env` imports none of this."""
