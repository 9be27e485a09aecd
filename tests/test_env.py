"""FrogSwim-v0: Gymnasium API, rewards from the model, vector env, SB3 adapter, rendering."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import frog_env  # noqa: F401  (registers FrogSwim-v0)
from frog_env.env import FrogSwimEnv, FrogSwimVectorEnv

REWARDS = ("peak_velocity", "glide_velocity", "efficiency", "distance")


@pytest.mark.parametrize("reward", REWARDS)
@pytest.mark.parametrize("strokes", [1, 5])
def test_check_env_passes_without_warnings(reward, strokes):
    env = gym.make("FrogSwim-v0", reward=reward, strokes=strokes, glide_duration=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def test_module_prefixed_id():
    env = gym.make("frog_env:FrogSwim-v0")
    assert isinstance(env.unwrapped, FrogSwimEnv)


@pytest.mark.parametrize("reward", ["peak_velocity", "glide_velocity", "efficiency"])
def test_reward_is_the_models_summary_for_the_same_stroke(model, reward):
    env = gym.make("FrogSwim-v0", reward=reward)
    env.reset(seed=0)
    action = np.array([0.4, -0.2, 0.3], np.float32)
    _, r, terminated, truncated, info = env.step(action)
    trans, rot, phase = env.unwrapped.action_to_stroke(action)
    expected = model.simulate(float(trans), float(rot), float(phase)).summary()
    assert r == expected[reward] and terminated and not truncated
    assert info["trans"] == pytest.approx(0.56) and info["rot"] == pytest.approx(24.0)
    assert info["phase"] == pytest.approx(0.15) and info["v0"] == 0.0
    for key in ("peak_velocity", "glide_velocity", "impulse_total", "deceleration_pct"):
        assert info[key] == expected[key]


def test_multi_stroke_episode_carries_the_glide_speed(model):
    """Each stroke starts from the previous one's glide end: v / (1 + k v t / m_eff)."""
    glide = 0.15
    env = gym.make("FrogSwim-v0", strokes=3, glide_duration=glide, reward="distance")
    obs, _ = env.reset(seed=0)
    assert obs.tolist() == [0.0, 1.0, 0.0, 0.0]
    cfg = model.config
    k = 0.5 * cfg.fluid.density * cfg.body.frontal_area * cfg.body.drag_coefficient
    m_eff = cfg.body.mass * (1 + cfg.body.added_mass_coefficient)
    speed, action = 0.0, np.array([1.0, 1.0, 0.0], np.float32)
    for stroke in range(3):
        obs, r, terminated, _, info = env.step(action)
        assert info["v0"] == pytest.approx(speed)
        expected = model.simulate(0.8, 60.0, 0.0, speed).summary()
        assert info["peak_velocity"] == pytest.approx(expected["peak_velocity"], rel=1e-12)
        v = expected["glide_velocity"]
        last = stroke == 2
        speed = v if last else v / (1 + k * v * glide / m_eff)
        distance = 0.0 if last else m_eff / k * np.log1p(k * v * glide / m_eff)
        assert info["glide_end_speed"] == pytest.approx(speed, rel=1e-12)
        assert r == pytest.approx(expected["distance"] + distance, rel=1e-12)
        assert obs[0] == pytest.approx(speed, rel=1e-6) and obs[1] == pytest.approx(
            (2 - stroke) / 3
        )
        assert terminated == last
    # Carrying speed in changes the stroke: the second started faster than from rest.
    assert info["v0"] > 0


def test_seeded_start_speed_is_deterministic():
    def episode(seed):
        env = gym.make("FrogSwim-v0", start_speed=(0.0, 0.5), strokes=2)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(2):
            out.append(env.step(np.array([0.1, 0.2, 0.3], np.float32))[0])
        return np.array(out)

    np.testing.assert_array_equal(episode(7), episode(7))
    assert not np.array_equal(episode(7), episode(8))
    assert 0.0 <= episode(3)[0, 0] <= 0.5


def test_out_of_box_actions_are_clipped_and_reported():
    env = gym.make("FrogSwim-v0")
    env.reset(seed=0)
    _, r_out, _, _, info_out = env.step(np.array([3.0, -2.0, 0.5], np.float32))
    env.reset(seed=0)
    _, r_in, _, _, info_in = env.step(np.array([1.0, -1.0, 0.5], np.float32))
    assert info_out["action_clipped"] and not info_in["action_clipped"]
    assert r_out == r_in and info_out["trans"] == 0.8 and info_out["rot"] == 0.0


@pytest.mark.parametrize(
    "action, message",
    [
        ([np.nan, 0, 0], "action must be finite"),
        ([0, np.inf, 0], "action must be finite"),
        ([0, 0], r"action must have shape \(3,\)"),
    ],
)
def test_bad_actions(action, message):
    env = gym.make("FrogSwim-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.unwrapped.step(np.array(action, dtype=float))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            dict(reward="speed"),
            "reward must be one of peak_velocity, glide_velocity, efficiency, distance",
        ),
        (dict(strokes=0), r"strokes must be an integer in \[1, 1e\+09\] \(got 0\)"),
        (dict(strokes=2.5), r"strokes must be an integer in \[1, 1e\+09\] \(got 2.5\)"),
        (dict(strokes=2**63), r"strokes must be an integer in \[1, 1e\+09\] \(got 92233720"),
        (
            dict(glide_duration=-1.0),
            r"glide_duration must be a duration in \[0, 10\] s \(got -1.0\)",
        ),
        (
            dict(glide_duration=10**300),
            r"glide_duration must be a duration in \[0, 10\] s \(got 1000",
        ),
        (dict(config=[None, None]), r"config must be None, a YAML path, .* \(got a list\)"),
        (dict(start_speed=(0.5, 0.1)), "start_speed must be"),
        (dict(config={"foot": {"length": -1}}), r"foot.length must be > 0 \(got -1\)"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("FrogSwim-v0", **kwargs)


def test_bad_render_mode():
    with pytest.raises(ValueError, match="render_mode must be one of"):
        FrogSwimEnv(render_mode="human")  # gym.make wraps "human" in HumanRendering itself


def test_action_helpers_round_trip():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (50, 3)).astype(np.float32)
    env = gym.make("FrogSwim-v0").unwrapped
    trans, rot, phase = env.action_to_stroke(actions)
    assert trans.min() >= 0 and trans.max() <= 0.8 and np.abs(phase).max() <= 0.5
    np.testing.assert_allclose(env.stroke_to_action(trans, rot, phase), actions, atol=1e-6)
    np.testing.assert_allclose(env.stroke_to_action(0.4, 30.0, 0.0), [0.0, 0.0, 0.0], atol=1e-7)


def test_vector_env_bad_num_envs_and_actions():
    with pytest.raises(ValueError, match=r"num_envs must be an integer >= 1 \(got 0\)"):
        FrogSwimVectorEnv(num_envs=0)
    vec = FrogSwimVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="action must be finite"):
        vec.step(np.array([[0, 0, 0], [np.nan, 0, 0]], np.float32))
    with pytest.raises(ValueError, match=r"action must have shape \(2, 3\)"):
        vec.step(np.zeros((3, 3), np.float32))


def test_sb3_adapter_behaves_like_dummy_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from frog_env.env.sb3 import FrogSwimVecEnv

    kwargs = dict(strokes=3, glide_duration=0.1, reward="glide_velocity", start_speed=(0.0, 0.3))
    ours = FrogSwimVecEnv(4, **kwargs)
    dummy = DummyVecEnv([lambda: gym.make("FrogSwim-v0", **kwargs) for _ in range(4)])
    ours.seed(5)
    dummy.seed(5)
    np.testing.assert_array_equal(ours.reset(), dummy.reset())
    assert ours.reset_infos == dummy.reset_infos
    rng = np.random.default_rng(0)
    for _ in range(7):
        actions = rng.uniform(-1.2, 1.2, (4, 3)).astype(np.float32)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ours.step(actions), dummy.step(actions)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        assert r1.dtype == r2.dtype
        for a, b in zip(i1, i2, strict=True):
            assert a.keys() == b.keys()
            for key in b:
                if key == "terminal_observation":
                    np.testing.assert_array_equal(a[key], b[key])
                else:
                    assert a[key] == b[key], key
        assert ours.reset_infos == dummy.reset_infos


def test_sb3_adapter_attributes_honour_indices():
    from frog_env.env.sb3 import FrogSwimVecEnv

    env = FrogSwimVecEnv(3, reward="distance")
    assert env.get_attr("strokes_per_episode", indices=[0, 2]) == [1, 1]
    assert env.get_attr("render_mode", indices=1) == [None]
    with pytest.raises(IndexError, match="env index 3 out of range for 3 envs"):
        env.get_attr("render_mode", indices=[3])
    with pytest.raises(
        ValueError, match=r"set_attr\('render_mode', indices=\[1\]\): the 3 envs share"
    ):
        env.set_attr("render_mode", "rgb_array", indices=[1])
    assert env.get_attr("render_mode") == [None] * 3  # the refused call changed nothing
    env.set_attr("render_mode", "rgb_array", indices=[0, 1, 2])
    assert env.get_attr("render_mode", indices=[2]) == ["rgb_array"]


def test_sb3_adapter_trains_ppo_for_a_few_hundred_steps():
    from stable_baselines3 import PPO

    from frog_env.env.sb3 import FrogSwimVecEnv

    env = FrogSwimVecEnv(4)
    agent = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu")
    agent.learn(total_timesteps=512)
    assert agent.num_timesteps >= 512
    action, _ = agent.predict(env.reset(), deterministic=True)
    assert action.shape == (4, 3)


def test_render_rgb_array_shows_the_stroke():
    env = gym.make("FrogSwim-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([1.0, 1.0, 0.0], np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.reset()
    env.step(np.array([-1.0, -1.0, 0.0], np.float32))
    assert not np.array_equal(frame, env.render())  # legs in another place


def test_stroke_frames_and_animate(model, tmp_path):
    from PIL import Image

    from frog_env.cli import main
    from frog_env.env.rendering import frog_pose, stroke_frames

    frames = stroke_frames(model, 0.8, 60.0, 0.0, n_frames=5)
    assert len(frames) == 5 and not np.array_equal(frames[0], frames[-1])
    pose = frog_pose(model, 0.8, 60.0, 0.0, model.t)
    leg = model.config.leg
    # The chain is connected: thigh and shank keep their lengths through the stroke.
    np.testing.assert_allclose(np.linalg.norm(pose["knee"] - pose["hip"], axis=1), leg.thigh_length)
    np.testing.assert_allclose(
        np.linalg.norm(pose["ankle"] - pose["knee"], axis=1), leg.shank_length
    )
    out = tmp_path / "stroke.gif"
    assert (
        main(["animate", "--trans", "0.8", "--rot", "60", "--frames", "6", "--out", str(out)]) == 0
    )
    assert Image.open(out).n_frames == 6


def test_fixed_phase_ignores_the_action_phase(model):
    env = gym.make("FrogSwim-v0", reward="efficiency", fixed_phase=0.0)
    rewards = []
    for phase_action in (-1.0, 0.0, 1.0):
        env.reset(seed=0)
        _, r, _, _, info = env.step(np.array([1.0, -0.4, phase_action], np.float32))
        rewards.append(r)
        assert info["phase"] == 0.0
    assert rewards[0] == rewards[1] == rewards[2]
    assert rewards[0] == pytest.approx(float(model.simulate(0.8, 18.0, 0.0).efficiency), rel=1e-6)
    with pytest.raises(ValueError, match="fixed_phase must be None or a number"):
        gym.make("FrogSwim-v0", fixed_phase=0.9)


def test_target_speed_reward_is_the_speed_error():
    env = gym.make(
        "FrogSwim-v0", reward="target_speed", target_speed=0.3, strokes=2, glide_duration=0.1
    )
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.array([0.0, 0.0, 0.0], np.float32))
    assert (
        r == pytest.approx(-abs(info["glide_end_speed"] - 0.3)) and r == info["reward_target_speed"]
    )
    with pytest.raises(ValueError, match="target_speed must be a speed"):
        gym.make("FrogSwim-v0", reward="target_speed", target_speed=-1.0)


def test_vector_env_renders_one_frame_per_env():
    vec = FrogSwimVectorEnv(num_envs=2, render_mode="rgb_array")
    vec.reset(seed=0)
    vec.step(np.array([[1, 1, 0], [-1, -1, 0]], np.float32))
    frames = vec.render()
    assert len(frames) == 2 and not np.array_equal(frames[0], frames[1])
    vec.close()


@pytest.mark.parametrize("dtype", [np.float16, np.float32, np.float64, np.int8, np.int64])
def test_single_env_accepts_any_real_dtype(dtype):
    env = gym.make("FrogSwim-v0").unwrapped
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.array([1, 0, 0], dtype=dtype))
    assert info["trans"] == 0.8 and info["rot"] == 30.0 and info["phase"] == 0.0 and r > 0


@pytest.mark.parametrize(
    "action",
    [np.array([True, False, True]), ["0.5", "0", "0"], np.array([0.5, None, 0.0], dtype=object)],
)
def test_single_env_refuses_bool_str_and_object_actions(action):
    env = gym.make("FrogSwim-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be real numbers, not (bool|<U3|object)"):
        env.step(action)


def test_step_after_termination_needs_a_reset():
    """Stepping on would return an observation outside the space (episode fraction < 0)."""
    env = FrogSwimEnv(strokes=2)
    env.reset(seed=0)
    for _ in range(2):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(gym.error.ResetNeeded, match=r"ended after its 2 stroke\(s\); call reset"):
        env.step(np.zeros(3, np.float32))
    obs, _ = env.reset()
    assert env.observation_space.contains(obs)
    assert env.observation_space.contains(env.step(np.zeros(3, np.float32))[0])


@pytest.mark.parametrize("start_speed", [(0.1, 0.2, 0.3), (0.1,), "0.5", (0.1, True)])
def test_start_speed_must_be_a_speed_or_a_pair(start_speed):
    with pytest.raises(
        ValueError, match=r"start_speed must be a speed in \[0, 10\] m/s or a range"
    ):
        FrogSwimEnv(start_speed=start_speed)


def test_a_config_beyond_the_models_range_is_refused_at_construction():
    for _ in range(2):  # a refusal is not remembered as a check passed
        with pytest.raises(
            ValueError, match="strongest stroke is beyond the model: rot=300 rad/s is"
        ):
            gym.make("FrogSwim-v0", config={"stroke": {"max_rotational_velocity": 300}})


def test_envs_of_one_config_share_its_model_and_check_its_strongest_strokes_once(monkeypatch):
    from frog_env import model as model_module
    from frog_env.env import task as swim_task

    simulated = []
    simulate = model_module.FrogModel.simulate

    def counting_simulate(self, *args, **kwargs):
        simulated.append(args)
        return simulate(self, *args, **kwargs)

    monkeypatch.setattr(model_module.FrogModel, "simulate", counting_simulate)
    monkeypatch.setattr(swim_task, "_STRONGEST_STROKES_CHECKED", set())
    envs = [gym.make("FrogSwim-v0") for _ in range(3)]
    assert len(simulated) == 1
    assert len({id(env.unwrapped.model) for env in envs}) == 1
    with pytest.raises(ValueError, match="read-only"):
        envs[0].unwrapped.model.t[0] = 1.0
    gym.make("FrogSwim-v0", start_speed=0.1)  # another case: the strokes from another speed
    gym.make("FrogSwim-v0", reward="efficiency")  # and with the leg's work
    assert len(simulated) == 3

    class Refusing(model_module.FrogModel):  # a model of another kind is checked anew
        def simulate(self, *args, **kwargs):
            raise ValueError("refused")

    with pytest.raises(ValueError, match="strongest stroke is beyond the model: refused"):
        gym.make("FrogSwim-v0", config=Refusing(envs[0].unwrapped.model.config))
