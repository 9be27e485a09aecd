"""The native vector env against Gymnasium's own `SyncVectorEnv` over single FrogSwim-v0
envs, in each autoreset mode: same seeds and actions give the same observations, rewards,
terminations and (batched) infos; Gymnasium's vector wrappers run on it in NEXT_STEP mode."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import vector as vector_wrappers

import frog_env  # noqa: F401  (registers FrogSwim-v0)
from frog_env.env import FrogSwimVectorEnv

MODES = [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED]
KWARGS = [
    dict(),
    dict(strokes=3, glide_duration=0.1, reward="glide_velocity", start_speed=(0.0, 0.4)),
    dict(reward="efficiency", strokes=2, fixed_phase=0.0),
    dict(reward="distance", strokes=2, glide_duration=0.05, start_speed=0.2),
    dict(reward="target_speed", strokes=3, glide_duration=0.1),
    dict(reward="distance_per_time", strokes=3, glide_action=True, max_glide=0.3),
    dict(reward="distance_per_work", strokes=3, glide_duration=0.1, start_speed=(0.0, 0.2)),
    dict(reward="cost_glide_velocity", strokes=2, cost_weight=0.5),
    dict(reward="power_limited_peak_velocity", strokes=2, glide_duration=0.1),
]


def native_and_sync(n, mode, kwargs):
    native = gym.make_vec(
        "FrogSwim-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        autoreset_mode=mode,
        **kwargs,
    )
    sync = gym.make_vec(
        "FrogSwim-v0",
        num_envs=n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
        **kwargs,
    )
    return native, sync


def assert_same_info(ours, theirs, path="info"):
    """Equal keys, and equal arrays of equal dtype; `final_obs` row by row where final
    (ours is a (n, 4) array, Gymnasium's an object array of rows)."""
    assert ours.keys() == theirs.keys(), (path, sorted(ours.keys() ^ theirs.keys()))
    for key, value in theirs.items():
        if isinstance(value, dict):
            assert_same_info(ours[key], value, f"{path}[{key!r}]")
        elif key == "final_obs":
            for i in np.flatnonzero(theirs["_final_obs"]):
                np.testing.assert_array_equal(ours[key][i], value[i])
        else:
            assert ours[key].dtype == value.dtype, (path, key, ours[key].dtype, value.dtype)
            np.testing.assert_array_equal(ours[key], value, err_msg=f"{path}[{key!r}]")


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("kwargs", KWARGS)
def test_native_vector_env_equals_sync_vector_env(mode, kwargs):
    n = 4
    native, sync = native_and_sync(n, mode, kwargs)
    assert native.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"] == mode
    assert native.observation_space == sync.observation_space
    (obs_a, info_a), (obs_b, info_b) = native.reset(seed=3), sync.reset(seed=3)
    np.testing.assert_array_equal(obs_a, obs_b)
    assert_same_info(info_a, info_b)
    rng = np.random.default_rng(1)
    ended = np.zeros(n, dtype=bool)
    for step in range(10):
        if step == 4:  # restart two envs mid-episode: the episodes then end at different steps
            mask = np.array([True, False, True, False])
            (obs_a, info_a), (obs_b, info_b) = [
                env.reset(options={"reset_mask": mask}) for env in (native, sync)
            ]
            np.testing.assert_array_equal(obs_a, obs_b)
            assert_same_info(info_a, info_b)
            ended &= ~mask
        if mode == AutoresetMode.DISABLED and ended.any():
            (obs_a, info_a), (obs_b, info_b) = [
                env.reset(options={"reset_mask": ended.copy()}) for env in (native, sync)
            ]
            np.testing.assert_array_equal(obs_a, obs_b)
            assert_same_info(info_a, info_b)
        actions = rng.uniform(-1.2, 1.2, native.action_space.shape).astype(np.float32)
        out_a, out_b = native.step(actions), sync.step(actions)
        for a, b in zip(out_a[:4], out_b[:4], strict=True):
            assert a.dtype == b.dtype
            np.testing.assert_array_equal(a, b)
        assert_same_info(out_a[4], out_b[4])
        assert native.observation_space.contains(out_a[0])
        ended = out_a[2] | out_a[3]


def test_disabled_mode_refuses_to_step_a_finished_env():
    vec = FrogSwimVectorEnv(num_envs=2, autoreset_mode="Disabled")
    vec.reset(seed=0)
    vec.step(np.zeros((2, 3), np.float32))
    with pytest.raises(gym.error.ResetNeeded, match=r"envs \[0, 1\] ended their episodes"):
        vec.step(np.zeros((2, 3), np.float32))
    vec.reset(options={"reset_mask": np.array([True, True])})
    assert vec.step(np.zeros((2, 3), np.float32))[2].all()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(autoreset_mode="sometimes"), "autoreset_mode must be an AutoresetMode or one of"),
        (dict(num_envs=0), r"num_envs must be an integer >= 1 \(got 0\)"),
    ],
)
def test_bad_vector_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FrogSwimVectorEnv(**kwargs)


def test_bad_reset_arguments():
    vec = FrogSwimVectorEnv(num_envs=2)
    with pytest.raises(ValueError, match=r"seed must be None, an int or 2 seeds, one per env"):
        vec.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match=r"reset_mask'\] must be a bool array of shape \(2,\)"):
        vec.reset(options={"reset_mask": [True, False]})


@pytest.mark.parametrize("dtype", [np.float16, np.float32, np.float64, np.int8, np.int64])
def test_vector_env_accepts_any_real_dtype(dtype):
    actions = np.array([[1, 0, 0], [-1, 1, 0]])
    results = []
    for array in (actions.astype(np.float64), actions.astype(dtype)):
        vec = FrogSwimVectorEnv(num_envs=2)
        vec.reset(seed=0)
        results.append(vec.step(array))
    np.testing.assert_array_equal(results[0][0], results[1][0])
    np.testing.assert_array_equal(results[0][1], results[1][1])
    assert results[1][4]["final_info"]["trans"].tolist() == [0.8, 0.0]


@pytest.mark.parametrize(
    "actions", [np.ones((2, 3), dtype=bool), [["0"] * 3] * 2, np.full((2, 3), None, dtype=object)]
)
def test_vector_env_refuses_bool_str_and_object_actions(actions):
    vec = FrogSwimVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"^action must be real numbers, not (bool|<U1|object)"):
        vec.step(actions)


def wrapped(env):
    env = vector_wrappers.FlattenObservation(env)
    env = vector_wrappers.NormalizeObservation(env)
    return vector_wrappers.TransformObservation(env, lambda obs: np.clip(obs, -5, 5))


@pytest.mark.parametrize("kwargs", [dict(), dict(strokes=3, glide_duration=0.1)])
def test_gymnasium_vector_wrappers_in_next_step_mode(kwargs):
    """The wrappers refuse SAME_STEP (Gymnasium's check); in NEXT_STEP they give what they
    give over SyncVectorEnv."""
    with pytest.raises(ValueError, match="Expected autoreset_mode to be NEXT_STEP or DISABLED"):
        wrapped(FrogSwimVectorEnv(num_envs=2, **kwargs))
    native, sync = (wrapped(env) for env in native_and_sync(3, AutoresetMode.NEXT_STEP, kwargs))
    np.testing.assert_allclose(native.reset(seed=0)[0], sync.reset(seed=0)[0], rtol=1e-6)
    rng = np.random.default_rng(0)
    for _ in range(12):
        actions = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        (obs_a, r_a, *_), (obs_b, r_b, *_) = native.step(actions), sync.step(actions)
        np.testing.assert_allclose(obs_a, obs_b, rtol=1e-6, atol=1e-7)
        np.testing.assert_array_equal(r_a, r_b)
    assert np.abs(obs_a).max() > 0.1 and np.abs(obs_a).max() <= 5  # normalised, clipped
