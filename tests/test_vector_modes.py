"""The native vector env against Gymnasium's own `SyncVectorEnv` over single FrogSwim-v0
envs, in each autoreset mode and with Gymnasium's `TimeLimit` (`max_episode_steps`): same
seeds and actions give the same observations, rewards, terminations, truncations and
(batched) infos; its default mode is Gymnasium's, so its vector wrappers run on it as made."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import vector as vector_wrappers

import frog_env  # noqa: F401  (registers FrogSwim-v0)
from frog_env.env import FrogSwimEnv, FrogSwimVectorEnv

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
    # Gymnasium's TimeLimit: truncated before, at or (never reached) after the last stroke.
    dict(strokes=5, glide_duration=0.1, start_speed=(0.0, 0.3), max_episode_steps=2),
    dict(strokes=3, glide_duration=0.05, max_episode_steps=3),
    dict(max_episode_steps=1),
    dict(strokes=2, max_episode_steps=7),
]


def gymnasiums_time_limit():
    """Gymnasium's own TimeLimit: rl_zoo3.gym_patches, once imported (tests/test_zoo.py),
    puts a subclass with other semantics in its place (no truncation at a terminal step)."""
    cls = gym.wrappers.TimeLimit
    while not cls.__module__.startswith("gymnasium"):
        cls = cls.__mro__[1]
    return cls


def native_and_sync(n, mode, kwargs):
    native = gym.make_vec(
        "FrogSwim-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        autoreset_mode=mode,
        **kwargs,
    )
    kwargs = dict(kwargs)
    limit = kwargs.pop("max_episode_steps", None)
    time_limit = gymnasiums_time_limit()
    sync = gym.make_vec(
        "FrogSwim-v0",
        num_envs=n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
        wrappers=[lambda env: time_limit(env, limit)] if limit else None,
        **kwargs,
    )
    return native, sync


def assert_same_info(ours, theirs, path="info"):
    """Equal keys, and equal arrays of equal dtype; `final_obs` row by row where final
    (ours is a (n, 4) array, Gymnasium's an object array of rows)."""
    # rl_zoo3.gym_patches, once imported (tests/test_zoo.py), patches Gymnasium's TimeLimit
    # to add this key; Gymnasium's own does not.
    theirs = {k: v for k, v in theirs.items() if k.lstrip("_") != "TimeLimit.truncated"}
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


def test_a_registered_variant_with_max_episode_steps_truncates_the_native_env():
    """`max_episode_steps` of a registered variant reaches the native env as Gymnasium's
    own vector CartPole: truncated at the limit, in step with SyncVectorEnv's TimeLimit."""
    gym.register(
        "FrogSwimShort-v0",
        entry_point="frog_env.env.single:FrogSwimEnv",
        vector_entry_point="frog_env.env.vector:FrogSwimVectorEnv",
        max_episode_steps=2,
        kwargs={"strokes": 4, "glide_duration": 0.1},
    )
    try:
        for mode in MODES:
            native = gym.make_vec(
                "FrogSwimShort-v0", 3, vectorization_mode="vector_entry_point", autoreset_mode=mode
            )
            sync = gym.make_vec(
                "FrogSwimShort-v0",
                3,
                vectorization_mode="sync",
                vector_kwargs={"autoreset_mode": mode},
            )
            assert native.unwrapped.max_episode_steps == 2
            native.reset(seed=0), sync.reset(seed=0)
            actions = np.full((3, 3), 0.5, np.float32)
            for _ in range(2):
                out_a, out_b = native.step(actions), sync.step(actions)
                for a, b in zip(out_a[:4], out_b[:4], strict=True):
                    np.testing.assert_array_equal(a, b)
            assert out_a[3].all() and not out_a[2].any()  # truncated after 2 of 4 strokes
    finally:
        del gym.registry["FrogSwimShort-v0"]


def test_bad_max_episode_steps():
    for bad in (0, -2, 1.5, True, "3"):
        with pytest.raises(ValueError, match=r"max_episode_steps must be None or an integer >= 1"):
            FrogSwimVectorEnv(num_envs=2, max_episode_steps=bad)
    assert FrogSwimVectorEnv(max_episode_steps=-1).max_episode_steps is None  # gym.make's "none"


def test_the_default_autoreset_mode_is_gymnasiums():
    """Swapping SyncVectorEnv for the native env keeps the autoreset mode."""
    native = gym.make_vec("FrogSwim-v0", 2, vectorization_mode="vector_entry_point")
    sync = gym.make_vec("FrogSwim-v0", 2, vectorization_mode="sync")
    assert native.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"]
    assert native.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP


def test_next_step_spends_half_the_samples_of_one_stroke_episodes_on_resets():
    """What docs/scaling.md says: with one-stroke episodes every other NEXT_STEP step of an env
    is a reset (reward 0, no stroke); SAME_STEP makes every step a stroke."""
    n, steps = 4, 10
    strokes = {}
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
        vec = FrogSwimVectorEnv(num_envs=n, autoreset_mode=mode)
        vec.reset(seed=0)
        strokes[mode] = 0
        for _ in range(steps):
            *_, info = vec.step(np.full((n, 3), 0.5, np.float32))
            stepped = info["_final_info"] if "final_info" in info else info.get("_trans")
            strokes[mode] += 0 if stepped is None else int(stepped.sum())
    assert strokes[AutoresetMode.SAME_STEP] == n * steps
    assert strokes[AutoresetMode.NEXT_STEP] == n * steps // 2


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


def test_a_config_per_env_and_a_non_string_render_mode_are_one_line_errors():
    with pytest.raises(ValueError, match=r"^config must be None, a YAML path, .* \(got a list\)$"):
        gym.make_vec("FrogSwim-v0", 2, vectorization_mode="vector_entry_point", config=[None, None])
    for env in (FrogSwimVectorEnv, FrogSwimEnv):
        with pytest.raises(ValueError, match=r"render_mode must be one of \['rgb_array'\] or None"):
            env(render_mode=0)
    # gym.make reads render_mode itself before it builds the env (its manual says so).
    with pytest.raises(AttributeError, match="endswith"):
        gym.make("FrogSwim-v0", render_mode=0)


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
    assert results[1][4]["trans"].tolist() == [0.8, 0.0]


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


@pytest.mark.parametrize(
    "kwargs", [dict(), dict(strokes=3, glide_duration=0.1), dict(strokes=4, max_episode_steps=2)]
)
def test_gymnasium_vector_wrappers_on_the_default_mode(kwargs):
    """The wrappers take the env as made (NEXT_STEP) and give what they give over
    SyncVectorEnv; they refuse SAME_STEP (Gymnasium's check)."""
    with pytest.raises(ValueError, match="Expected autoreset_mode to be NEXT_STEP or DISABLED"):
        wrapped(FrogSwimVectorEnv(num_envs=2, autoreset_mode="SameStep", **kwargs))
    native = wrapped(
        gym.make_vec("FrogSwim-v0", 3, vectorization_mode="vector_entry_point", **kwargs)
    )
    sync = wrapped(gym.make_vec("FrogSwim-v0", 3, vectorization_mode="sync", **kwargs))
    np.testing.assert_allclose(native.reset(seed=0)[0], sync.reset(seed=0)[0], rtol=1e-6)
    rng = np.random.default_rng(0)
    for _ in range(12):
        actions = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        (obs_a, r_a, *_), (obs_b, r_b, *_) = native.step(actions), sync.step(actions)
        np.testing.assert_allclose(obs_a, obs_b, rtol=1e-6, atol=1e-7)
        np.testing.assert_array_equal(r_a, r_b)
    assert np.abs(obs_a).max() > 0.1 and np.abs(obs_a).max() <= 5  # normalised, clipped


def test_sb3_adapter_truncates_as_dummy_vec_env_with_a_time_limit():
    """SB3's adapter with `max_episode_steps`: the episodes SB3's DummyVecEnv over
    `gym.make(..., max_episode_steps=N)` gives, `TimeLimit.truncated` where cut short."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv

    from frog_env.env.sb3 import FrogSwimVecEnv

    kwargs = dict(strokes=5, glide_duration=0.1, start_speed=(0.0, 0.3))
    ours = FrogSwimVecEnv(3, max_episode_steps=2, **kwargs)
    dummy = DummyVecEnv(
        [lambda: gym.make("FrogSwim-v0", max_episode_steps=2, **kwargs) for _ in range(3)]
    )
    assert ours.seed(4) == dummy.seed(4)
    np.testing.assert_array_equal(ours.reset(), dummy.reset())
    rng = np.random.default_rng(0)
    for _ in range(4):  # two episodes, each cut after 2 of its 5 strokes
        actions = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ours.step(actions), dummy.step(actions)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(d1, d2)
        np.testing.assert_allclose(r1, r2, rtol=1e-6)
        for a, b in zip(i1, i2, strict=True):
            assert a["TimeLimit.truncated"] == b["TimeLimit.truncated"]
            if "terminal_observation" in b:
                np.testing.assert_array_equal(a["terminal_observation"], b["terminal_observation"])
    assert d1.any() and all(info["TimeLimit.truncated"] for info in i1)
    with pytest.raises(ValueError, match="takes no options"):
        ours.set_options({"reset_mask": None})
