"""The stroke-cost rewards and the stroke-and-glide rhythm option of FrogSwim-v0, checked
against `model.simulate`, the glide's closed form and the objectives' definitions written
out by hand (docs/biology.md)."""

import os
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import frog_env  # noqa: F401  (registers FrogSwim-v0)
from frog_env.env import FrogSwimEnv

NEW_REWARDS = [
    "cost_peak_velocity",
    "cost_glide_velocity",
    "economy",
    "power_limited_peak_velocity",
    "distance_per_time",
    "distance_per_work",
]


@pytest.mark.parametrize("reward", NEW_REWARDS)
@pytest.mark.parametrize(
    "kwargs",
    [
        dict(),
        dict(strokes=4, glide_duration=0.1),
        dict(strokes=3, glide_action=True, max_glide=0.4),
    ],
)
def test_check_env_passes_without_warnings(reward, kwargs):
    env = gym.make("FrogSwim-v0", reward=reward, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def glide_by_hand(model, v, t):
    """Closed-form glide under quadratic drag: (end speed, distance)."""
    cfg = model.config
    k = 0.5 * cfg.fluid.density * cfg.body.frontal_area * cfg.body.drag_coefficient
    m_eff = cfg.body.mass * (1 + cfg.body.added_mass_coefficient)
    return v / (1 + k * v * t / m_eff), m_eff / k * np.log1p(k * v * t / m_eff)


@pytest.mark.parametrize(
    "reward, speed",
    [("cost_peak_velocity", "peak_velocity"), ("cost_glide_velocity", "glide_velocity")],
)
def test_cost_weighted_speed_is_speed_less_weighted_relative_work(model, reward, speed):
    env = FrogSwimEnv(reward=reward, cost_weight=0.7)
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.array([0.2, 0.5, -0.4], np.float32))
    stroke = model.simulate(info["trans"], info["rot"], info["phase"])
    reference = model.simulate(0.8, 60.0, 0.0).joint_work  # the paper's maximal stroke
    assert r == pytest.approx(float(stroke[speed] - 0.7 * stroke.joint_work / reference), rel=1e-12)
    # A zero weight is the speed itself; a larger weight prefers weaker strokes.
    env0 = FrogSwimEnv(reward=reward, cost_weight=0.0)
    env0.reset(seed=0)
    assert env0.step(np.array([0.2, 0.5, -0.4], np.float32))[1] == info[speed]
    heavy = FrogSwimEnv(reward=reward, cost_weight=5.0)
    returns = heavy.episode_returns(np.array([0.2, 0.8]), np.array([15.0, 60.0]), 0.0)
    assert returns[0] > returns[1]


def test_economy_is_distance_per_joint_work(model):
    env = FrogSwimEnv(reward="economy", strokes=2, glide_duration=0.2)
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.array([1.0, 1.0, 0.0], np.float32))
    stroke = model.simulate(0.8, 60.0, 0.0)
    _, glide_distance = glide_by_hand(model, float(stroke.end_velocity), 0.2)
    assert r == pytest.approx(
        (float(stroke.distance) + glide_distance) / float(stroke.joint_work), rel=1e-9
    )
    env.reset(seed=0)
    assert env.step(np.array([-1.0, -1.0, 0.0], np.float32))[1] == 0.0  # no work, no ratio


def test_power_limited_speed_is_the_peak_within_the_cap(model):
    power = float(model.simulate(0.8, 60.0).peak_joint_power)
    below = FrogSwimEnv(reward="power_limited_peak_velocity", power_cap=2 * power)
    above = FrogSwimEnv(reward="power_limited_peak_velocity", power_cap=power / 2)
    for env in (below, above):
        env.reset(seed=0)
    peak = float(model.simulate(0.8, 60.0).peak_velocity)
    assert below.step(np.array([1, 1, 0], np.float32))[1] == pytest.approx(peak, rel=1e-12)
    assert above.step(np.array([1, 1, 0], np.float32))[1] == pytest.approx(peak * 0.5**8, rel=1e-9)
    # The default cap is half the reference (maximal) stroke's peak joint power.
    default = FrogSwimEnv(reward="power_limited_peak_velocity")
    default.reset(seed=0)
    assert default.step(np.array([1, 1, 0], np.float32))[1] == pytest.approx(
        peak * 0.5**8, rel=1e-9
    )


def constant_rhythm_episode(env, action):
    env.reset(seed=0)
    total, infos, terminated = 0.0, [], False
    while not terminated:
        _, r, terminated, _, info = env.step(action)
        total += r
        infos.append(info)
    return total, infos


@pytest.mark.parametrize("reward", ["distance_per_time", "distance_per_work"])
def test_episode_ratio_rewards_sum_to_the_episodes_ratio(model, reward):
    """Constant stroke and glide, by hand: strokes from the previous glide's end speed."""
    strokes, glide_time = 4, 0.25
    env = FrogSwimEnv(reward=reward, strokes=strokes, glide_action=True, max_glide=0.5)
    action = np.array([0.5, 0.25, 0.125, 0.0], np.float32)  # glide 0.25 s: half of max_glide
    total, infos = constant_rhythm_episode(env, action)
    trans, rot, phase = 0.8 * 0.75, 60 * 0.625, 0.0625
    v, distance, time, work = 0.0, 0.0, 0.0, 0.0
    for k in range(strokes):
        res = model.simulate(trans, rot, phase, v)
        distance += float(res.distance)
        time += model.config.stroke.duration
        work += float(res.joint_work)
        v = float(res.end_velocity)  # the COM glides on
        if k < strokes - 1:  # the last stroke ends the episode, without a glide
            v, glided = glide_by_hand(model, v, glide_time)
            distance, time = distance + glided, time + glide_time
    expected = distance / time if reward == "distance_per_time" else distance / work
    assert total == pytest.approx(expected, rel=1e-9)
    assert [i["glide_duration"] for i in infos] == [0.25] * (strokes - 1) + [0.0]
    assert infos[-1]["episode_distance"] == pytest.approx(distance, rel=1e-9)
    assert infos[-1]["episode_time"] == pytest.approx(time, rel=1e-12)
    # Scripted constant rhythms earn the same through the batched rules.
    batched = env.episode_returns(trans, rot, phase, glide_time)
    assert batched == pytest.approx(total, rel=1e-12)


def test_glide_action_maps_to_zero_through_max_glide():
    env = FrogSwimEnv(strokes=3, glide_action=True, max_glide=0.4, reward="distance")
    assert env.action_space.shape == (4,)
    env.reset(seed=0)
    glides = [
        env.step(np.array([0.5, 0.5, 0.0, a], np.float32))[4]["glide_duration"] for a in (-1.0, 1.0)
    ]
    assert glides == [0.0, pytest.approx(0.4)]
    info = env.step(np.array([0.5, 0.5, 0.0, 3.0], np.float32))[4]
    assert info["action_clipped"] and info["glide_duration"] == 0.0  # the last stroke
    np.testing.assert_allclose(env.stroke_to_action(0.4, 30.0, 0.0, 0.3), [0, 0, 0, 0.5], atol=1e-7)
    trans, rot, phase, glide = env.action_to_stroke(np.array([[0, 0, 0, 0.5]]))
    assert glide[0] == pytest.approx(0.3) and trans[0] == pytest.approx(0.4)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(glide_action=True, max_glide=0.0), r"max_glide must be a duration in \(0, 10\] s"),
        (dict(glide_action=True, max_glide=11), r"max_glide must be a duration in \(0, 10\] s"),
        (dict(glide_action="yes"), "glide_action must be True or False"),
        (dict(glide_action=True, glide_duration=0.1), "glide_duration must be 0 with glide_action"),
        (dict(reward="cost_peak_velocity", cost_weight=float("nan")), "cost_weight must be finite"),
        (
            dict(reward="power_limited_peak_velocity", power_cap=-1.0),
            "power_cap must be positive and finite",
        ),
    ],
)
def test_bad_reward_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FrogSwimEnv(**kwargs)


def test_episode_returns_take_a_glide_only_with_the_glide_action():
    with pytest.raises(ValueError, match="glide is set by the action only with glide_action=True"):
        FrogSwimEnv(strokes=2, glide_duration=0.1).episode_returns(0.5, 30.0, 0.0, glide=0.2)


ADDED_REWARD = '''

@reward(unit="m/s")
def half_peak_velocity(s, terms):
    """Half the largest body velocity in the stroke, m/s."""
    return 0.5 * s.peak_velocity
'''
STEP_WITH_ADDED_REWARD = """
import sys, gymnasium as gym, numpy as np, frog_env
single = gym.make("FrogSwim-v0", reward="half_peak_velocity", strokes=2, glide_duration=0.1)
single.reset(seed=0)
_, reward, _, _, info = single.step(np.array([0.5, 0.2, 0.1]))
vector = gym.make_vec("FrogSwim-v0", num_envs=3, vectorization_mode="vector_entry_point",
                      reward="half_peak_velocity", strokes=2)
vector.reset(seed=0)
_, rewards, _, _, infos = vector.step(np.array([[0.5, 0.2, 0.1]] * 3))
print(frog_env.__file__, reward, info["peak_velocity"], *rewards, *infos["peak_velocity"])
"""


def test_a_reward_is_one_registered_formula(tmp_path):
    """Adding a reward is one decorated function in frog_env/env/rewards.py: a copy of the
    package with only that edit steps the single and the vector env under it (numba off, as
    plain Python through the same rules, so that the copy needs no compile)."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    copy = tmp_path / "frog_env"
    shutil.copytree(
        Path(frog_env.__file__).parent, copy, ignore=shutil.ignore_patterns("__pycache__")
    )
    rewards = copy / "env" / "rewards.py"
    source = rewards.read_text()
    marker = "\n\nREWARD_NAMES = tuple(REWARDS)"
    assert source.count(marker) == 1
    rewards.write_text(source.replace(marker, ADDED_REWARD + marker))
    out = subprocess.run(
        [sys.executable, "-c", STEP_WITH_ADDED_REWARD],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(tmp_path), "NUMBA_DISABLE_JIT": "1"},
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert Path(out[0]).is_relative_to(tmp_path)
    reward, peak, *rest = map(float, out[1:])
    assert reward == 0.5 * peak > 0.0
    np.testing.assert_array_equal(np.array(rest[:3]), 0.5 * np.array(rest[3:]))


def test_the_manual_names_every_registered_reward():
    """FrogSwimEnv's Rewards section lists each reward of the registry, and no other."""
    from frog_env.env.rewards import REWARDS

    section = FrogSwimEnv.__doc__.split("## Rewards")[1].split("## Starting State")[0]
    named = set(re.findall(r'`"(\w+)"`', section))
    assert named == set(REWARDS)


def test_every_reward_has_the_unit_its_formula_documents():
    """A reward's figure label is its name in words and the unit its formula's docstring
    states (efficiency: a ratio of works)."""
    from frog_env.env.rewards import REWARDS, reward_label

    for name, entry in REWARDS.items():
        doc = getattr(entry.formula, "py_func", entry.formula).__doc__
        if name == "efficiency":
            assert entry.unit == "COM work / joint work" and "over the joint work" in doc
        else:
            assert re.search(rf", {re.escape(entry.unit)}(?![/\w])", doc), (name, entry.unit)
        assert reward_label(name) == f"{name.replace('_', ' ')} ({entry.unit})"
        assert "_" not in reward_label(name)
    with pytest.raises(
        ValueError, match=r"reward must be one of peak_velocity, .* \(got 'speed'\)"
    ):
        reward_label("speed")


def test_a_reward_that_is_no_objective_must_give_its_unit():
    from frog_env.env.rewards import reward

    def half_speed(s, terms):
        return 0.5 * s.peak_velocity

    with pytest.raises(TypeError, match=r"reward half_speed is no objective: give its unit"):
        reward(half_speed)
