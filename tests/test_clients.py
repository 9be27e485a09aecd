"""FrogSwim-v0 under its users' own tools: CleanRL's PPO on Gymnasium 1.x with `import
frog_env` alone, and TorchRL's `check_env_specs` on the single and the native vector env.

The env is built as CleanRL's `cleanrl/ppo_continuous_action.py` builds its envs
(https://github.com/vwxyzjn/cleanrl/blob/016ca33aa70f188ef385082524373ccb6dd14e03/cleanrl/ppo_continuous_action.py:
`make_env` and the SyncVectorEnv in SAME_STEP autoreset mode), and stepped in the shape of
its rollout loop, which reads finished episodes from `infos["final_info"]["episode"]` where
`infos["final_info"]["_episode"]` is set. One change: Gymnasium 1.x's `TransformObservation`
requires its observation space, which the script's two-argument call omits (that call fails
on any env), so it is passed here.
"""

import gymnasium as gym
import numpy as np
import pytest

import frog_env  # noqa: F401  (registers FrogSwim-v0)


def make_env(env_id, gamma, **env_kwargs):
    """CleanRL's wrapper stack (without video capture)."""

    def thunk():
        env = gym.make(env_id, **env_kwargs)
        env = gym.wrappers.FlattenObservation(env)
        env = gym.wrappers.RecordEpisodeStatistics(env)
        env = gym.wrappers.ClipAction(env)
        env = gym.wrappers.NormalizeObservation(env)
        env = gym.wrappers.TransformObservation(
            env, lambda obs: np.clip(obs, -10, 10), env.observation_space
        )
        env = gym.wrappers.NormalizeReward(env, gamma=gamma)
        return gym.wrappers.TransformReward(env, lambda reward: np.clip(reward, -10, 10))

    return thunk


def cleanrl_rollout(num_envs, num_steps, seed=1, **env_kwargs):
    """CleanRL's rollout loop with a Gaussian policy of fixed mean and std (the network is
    not what is tested): per finished episode, (env index, return, length), and per env
    the raw rewards (read from the env's own info) and clipped actions of each step."""
    envs = gym.vector.SyncVectorEnv(
        [make_env("FrogSwim-v0", 0.99, **env_kwargs) for _ in range(num_envs)],
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP,
    )
    assert isinstance(envs.single_action_space, gym.spaces.Box)
    rng = np.random.default_rng(seed)
    next_obs, _ = envs.reset(seed=seed)
    episodes, raw_rewards = [], [[] for _ in range(num_envs)]
    reward_key = "reward_" + env_kwargs.get("reward", "peak_velocity")
    for _ in range(num_steps):
        assert next_obs.shape == (num_envs, 4) and np.abs(next_obs).max() <= 10
        action = rng.normal(0.2, 0.8, (num_envs, 3)).astype(np.float32)
        next_obs, reward, terminations, truncations, infos = envs.step(action)
        assert np.abs(reward).max() <= 10  # normalised, clipped
        for i in range(num_envs):
            source = infos["final_info"] if terminations[i] else infos
            raw_rewards[i].append((source[reward_key][i], np.clip(action[i], -1, 1)))
        if "final_info" in infos:
            over = np.nonzero(infos["final_info"]["_episode"])[0]
            returns = infos["final_info"]["episode"]["r"][over]
            lengths = infos["final_info"]["episode"]["l"][over]
            episodes += [(i, r, n) for i, r, n in zip(over, returns, lengths, strict=True)]
            assert (over == np.flatnonzero(terminations | truncations)).all()
    envs.close()
    return episodes, raw_rewards


def test_cleanrl_one_stroke_returns_are_the_strokes_peak_velocities(model):
    """Default env (the paper's protocol): each step is an episode whose return is the
    stroke's peak velocity, here from `model.simulate` of the clipped action."""
    episodes, raw = cleanrl_rollout(num_envs=4, num_steps=75)
    assert len(episodes) == 300
    per_env = {i: [r for j, r, _ in episodes if j == i] for i in range(4)}
    stroke_env = gym.make("FrogSwim-v0").unwrapped  # the default env's action mapping
    for i in range(4):
        actions = np.array([a for _, a in raw[i]])
        trans, rot, phase = stroke_env.action_to_stroke(actions)
        expected = model.simulate(trans, rot, phase, series=False, work=False).peak_velocity
        np.testing.assert_allclose(per_env[i], expected, rtol=1e-12)
    assert all(n == 1 for *_, n in episodes)


def test_cleanrl_multi_stroke_returns_sum_the_env_rewards():
    strokes = 3
    episodes, raw = cleanrl_rollout(
        num_envs=3, num_steps=90, strokes=strokes, glide_duration=0.1, reward="distance"
    )
    assert len(episodes) == 3 * 90 // strokes
    assert all(length == strokes for *_, length in episodes)
    for i in range(3):
        rewards = np.array([r for r, _ in raw[i]]).reshape(-1, strokes)
        returns = [r for j, r, _ in episodes if j == i]
        np.testing.assert_allclose(returns, rewards.sum(axis=1), rtol=1e-12)


@pytest.mark.slow
def test_torchrl_check_env_specs_on_the_single_and_the_vector_env():
    """TorchRL's own checks (a rollout against the specs): `GymEnv` of the single env, and
    `GymWrapper` of the native vector env in SAME_STEP mode, the route the manual gives;
    TorchRL refuses the default NEXT_STEP by name."""
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv, GymWrapper
    from torchrl.envs.utils import check_env_specs

    check_env_specs(GymEnv("FrogSwim-v0", reward="distance", strokes=3, glide_duration=0.1))
    vec = gym.make_vec(
        "FrogSwim-v0", 4, vectorization_mode="vector_entry_point", autoreset_mode="SameStep"
    )
    wrapped = GymWrapper(vec)
    check_env_specs(wrapped)
    assert tuple(wrapped.batch_size) == (4,)
    rollout = wrapped.rollout(3)
    # One-stroke episodes: every step is a stroke, its reward the peak velocity (> 0 m/s).
    assert rollout["next", "done"].all() and (rollout["next", "reward"] > 0).all()
    with pytest.raises(RuntimeError, match="SAME_STEP or DISABLED"):
        GymWrapper(gym.make_vec("FrogSwim-v0", 2, vectorization_mode="vector_entry_point"))
