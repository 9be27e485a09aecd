"""Domain randomisation (`randomize`, `observe_params`, `set_params`): each frog draws its
physical parameters at reset from its env's seeded generator. The native vector env equals
Gymnasium's SyncVectorEnv over single envs in every autoreset mode, the SB3 adapter SB3's
DummyVecEnv, and each stroke's reward is that of a model made for the frog's parameters."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import frog_env
from frog_env.env import FrogSwimVectorEnv

RANGES = {"foot.length": (0.03, 0.045), "body.mass": (0.02, 0.03), "stroke.duration": (0.035, 0.05)}
KWARGS = [
    dict(randomize=RANGES),
    dict(randomize=RANGES, observe_params=True, strokes=3, glide_duration=0.1),
    dict(
        randomize={"foot.drag_coefficient": [1.1, 2.0]},
        observe_params=True,
        reward="distance_per_time",
        strokes=2,
        glide_action=True,
        start_speed=(0.0, 0.3),
    ),
    dict(randomize={"leg.thigh_mass": (0.0005, 0.001)}, reward="efficiency", strokes=2),
]
MODES = [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED]


def _assert_same(ours, theirs, path="info"):
    assert ours.keys() == theirs.keys(), (path, sorted(ours.keys() ^ theirs.keys()))
    for key, value in theirs.items():
        if isinstance(value, dict):
            _assert_same(ours[key], value, f"{path}[{key!r}]")
        elif key == "final_obs":
            for i in np.flatnonzero(theirs["_final_obs"]):
                np.testing.assert_array_equal(ours[key][i], value[i])
        else:
            np.testing.assert_array_equal(ours[key], value, err_msg=f"{path}[{key!r}]")


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("kwargs", KWARGS)
def test_a_randomised_vector_env_equals_sync_vector_env(mode, kwargs):
    """Same seeds and actions: the same frogs, observations, rewards and infos as
    SyncVectorEnv over single randomised envs, through resets of all and some envs."""
    n = 4
    native = gym.make_vec(
        "FrogSwim-v0", n, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs
    )
    sync = gym.make_vec(
        "FrogSwim-v0",
        n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
        **kwargs,
    )
    assert native.observation_space == sync.observation_space
    (obs_a, info_a), (obs_b, info_b) = native.reset(seed=3), sync.reset(seed=3)
    np.testing.assert_array_equal(obs_a, obs_b)
    _assert_same(info_a, info_b)
    rng = np.random.default_rng(1)
    ended = np.zeros(n, dtype=bool)
    lengths = set()
    for step in range(8):
        if step == 3:
            mask = np.array([True, False, True, False])
            outs = [env.reset(options={"reset_mask": mask}) for env in (native, sync)]
            np.testing.assert_array_equal(outs[0][0], outs[1][0])
            _assert_same(outs[0][1], outs[1][1])
            ended &= ~mask
        if mode == AutoresetMode.DISABLED and ended.any():
            outs = [env.reset(options={"reset_mask": ended.copy()}) for env in (native, sync)]
            _assert_same(outs[0][1], outs[1][1])
        actions = rng.uniform(-1.2, 1.2, native.action_space.shape).astype(np.float32)
        out_a, out_b = native.step(actions), sync.step(actions)
        for a, b in zip(out_a[:4], out_b[:4], strict=True):
            np.testing.assert_array_equal(a, b)
        _assert_same(out_a[4], out_b[4])
        assert native.observation_space.contains(out_a[0])
        ended = out_a[2] | out_a[3]
        key = next(iter(kwargs["randomize"]))
        lengths.update(out_a[4].get(key, np.array([]))[out_a[4].get(f"_{key}", [])].tolist())
    assert len(lengths) > n  # new frogs at every reset


@pytest.mark.parametrize("kwargs", KWARGS[:3])
def test_check_env_passes_with_randomize(kwargs):
    env = gym.make("FrogSwim-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def test_seeded_runs_repeat_exactly():
    def run(seed):
        vec = FrogSwimVectorEnv(num_envs=3, randomize=RANGES, observe_params=True, strokes=2)
        out = [vec.reset(seed=seed)[0]]
        rng = np.random.default_rng(0)
        for _ in range(5):
            obs, reward, *_ = vec.step(rng.uniform(-1, 1, (3, 3)).astype(np.float32))
            out += [obs, reward]
        return out

    first, again, other = run(7), run(7), run(8)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(first[0], other[0])


def test_each_frogs_reward_is_its_own_models():
    """The info reports the frog's parameters, and a model made with them gives the stroke's
    reward (peak velocity) and its glide (the next stroke's start speed)."""
    env = gym.make("FrogSwim-v0", randomize=RANGES, strokes=2, glide_duration=0.1)
    _, info = env.reset(seed=11)
    frog = {key: info[key] for key in RANGES}
    assert all(low <= frog[key] <= high for key, (low, high) in RANGES.items())
    _, reward, _, _, step_info = env.step(np.array([0.5, 1.0, 0.0], np.float32))
    overrides = {}
    for key, value in frog.items():
        section, name = key.split(".")
        overrides.setdefault(section, {})[name] = value
    own = frog_env.load_model(overrides)
    res = own.simulate(step_info["trans"], step_info["rot"], step_info["phase"], 0.0)
    assert reward == res.peak_velocity and step_info["foot.length"] == frog["foot.length"]
    end_speed, _ = frog_env.model.glide(res.glide_velocity, 0.1, own.params)
    assert step_info["glide_end_speed"] == pytest.approx(end_speed, rel=1e-15)


def test_observed_parameters_are_normalised_to_their_ranges():
    env = gym.make("FrogSwim-v0", randomize=RANGES, observe_params=True)
    obs, info = env.reset(seed=2)
    for j, (key, (low, high)) in enumerate(RANGES.items()):
        assert obs[4 + j] == pytest.approx(2 * (info[key] - low) / (high - low) - 1, abs=1e-6)
    assert env.observation_space.shape == (4 + len(RANGES),)


def test_set_params_holds_across_resets_until_released():
    vec = FrogSwimVectorEnv(num_envs=3, randomize=RANGES, autoreset_mode="SameStep")
    vec.reset(seed=0)
    vec.set_params({"foot.length": 0.04, "leg.foot_mass": [0.0001, 0.0003]}, indices=[0, 2])
    for _ in range(2):  # one-stroke episodes: every step resets every env
        _, _, _, _, info = vec.step(np.zeros((3, 3), np.float32))
        assert info["final_info"]["foot.length"][[0, 2]].tolist() == [0.04, 0.04]
        assert info["final_info"]["leg.foot_mass"].tolist()[::2] == [0.0001, 0.0003]
        assert info["final_info"]["foot.length"][1] != 0.04
    vec.set_params(None, indices=[0])  # in force until env 0's next reset, then drawn
    for drawn in (False, True):
        _, _, _, _, info = vec.step(np.zeros((3, 3), np.float32))
        assert bool(info["final_info"]["foot.length"][0] != 0.04) is drawn
        assert info["final_info"]["foot.length"][2] == 0.04


def test_sb3_adapter_equals_dummy_vec_env_with_randomize():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from frog_env.env.sb3 import FrogSwimVecEnv

    kwargs = dict(randomize=RANGES, observe_params=True, strokes=2, glide_duration=0.1)
    ours = FrogSwimVecEnv(3, **kwargs)
    dummy = DummyVecEnv([lambda: gym.make("FrogSwim-v0", **kwargs) for _ in range(3)])
    ours.seed(5)
    dummy.seed(5)
    np.testing.assert_array_equal(ours.reset(), dummy.reset())
    assert ours.reset_infos == dummy.reset_infos
    rng = np.random.default_rng(0)
    for _ in range(5):
        actions = rng.uniform(-1, 1, (3, 3)).astype(np.float32)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ours.step(actions), dummy.step(actions)
        np.testing.assert_array_equal(d1, d2)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        for a, b in zip(i1, i2, strict=True):
            assert a.keys() == b.keys()
            for key in b:
                np.testing.assert_array_equal(a[key], b[key])
        assert ours.reset_infos == dummy.reset_infos
    ours.set_params({"body.mass": 0.025}, indices=[1])
    assert ours.vector_env.params["body.mass"][1] == 0.025


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(randomize={"foot.length": (0.05, 0.03)}), r"must have low <= high"),
        (dict(randomize={"foot.length": (-0.01, 0.03)}), r"foot.length\[0\] must be > 0"),
        (dict(randomize={"foot.lenght": (0.03, 0.04)}), r"unknown physical key 'foot.lenght'"),
        (dict(randomize={"readings.widths": (1, 2)}), r"holds for a whole model"),
        (dict(randomize={"foot.length": 0.03}), r"must be a \(low, high\) pair"),
        (dict(randomize={"stroke.max_rotational_velocity": (50, 60)}), r"sets the action box"),
        (dict(randomize=[("foot.length", (0.03, 0.04))]), r"randomize must be a mapping"),
        (dict(observe_params=True), r"observe_params=True needs parameters to observe"),
        (dict(randomize={"stroke.duration": (0.04, 0.5)}), r"beyond the model for a frog"),
    ],
)
def test_bad_randomize_options_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("FrogSwim-v0", **kwargs)


def test_set_params_refuses_an_observed_value_outside_its_range():
    env = gym.make("FrogSwim-v0", randomize=RANGES, observe_params=True)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"foot.length is observed .* \[0.03, 0.045\]"):
        env.unwrapped.set_params({"foot.length": 0.05})
    with pytest.raises(ValueError, match=r"body.mass must be > 0"):
        env.unwrapped.set_params({"body.mass": -1.0})
