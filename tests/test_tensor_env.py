"""The tensor env on the torch twin (frog_env.env.tensor) against the numba vector env, step
for step in each autoreset mode, and its torch builds of the env's formulas against the
compiled ones."""

import subprocess
import sys

import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode

torch = pytest.importorskip("torch")

from frog_env.env import FrogSwimVectorEnv  # noqa: E402
from frog_env.env.rewards import REWARDS, RewardTerms, Step  # noqa: E402
from frog_env.env.tensor import TensorFrogSwimEnv  # noqa: E402
from frog_env.env.torch_builds import torch_build  # noqa: E402
from frog_env.model import glide, load_model  # noqa: E402

torch.set_num_threads(1)
MODES = [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED]
TASKS = {  # sprint, rhythm, and the rewards that read the leg's work
    "sprint": dict(reward="target_speed", strokes=5, glide_duration=0.1, start_speed=(0.0, 0.3)),
    "rhythm": dict(reward="distance_per_time", strokes=5, glide_action=True, max_glide=0.5),
    "work": dict(reward="distance_per_work", strokes=3, glide_duration=0.1),
    "capped": dict(reward="power_limited_peak_velocity", strokes=2, fixed_phase=0.1),
    # Gymnasium's TimeLimit: episodes truncated before their last stroke.
    "truncated": dict(
        reward="target_speed",
        strokes=5,
        glide_duration=0.1,
        start_speed=(0.0, 0.3),
        max_episode_steps=3,
    ),
    # Domain randomisation: frogs drawn per episode (the glide's parameters among them),
    # observed; and frogs set by set_params.
    "randomized": dict(
        reward="distance_per_time",
        strokes=3,
        glide_action=True,
        start_speed=(0.0, 0.2),
        randomize={
            "foot.length": (0.032, 0.04),
            "body.mass": (0.02, 0.03),
            "body.drag_coefficient": (0.1, 0.3),
            "stroke.duration": (0.036, 0.0407),
        },
        observe_params=True,
    ),
    "set_params": dict(reward="distance", strokes=2, glide_duration=0.05),
}
SET_PARAMS = {"foot.length": [0.033, 0.035, 0.037, 0.04], "fluid.density": 1010.0}
TOLERANCE = 1e-9


def assert_close(ours, theirs, what):
    ours = ours.detach().cpu().numpy() if isinstance(ours, torch.Tensor) else np.asarray(ours)
    theirs = np.asarray(theirs)
    if theirs.dtype == np.bool_:
        np.testing.assert_array_equal(ours, theirs, err_msg=what)
    elif theirs.dtype == np.float32:  # the numba env's observations: float32 of the same value
        np.testing.assert_allclose(ours, theirs, rtol=2e-7, atol=1e-12, err_msg=what)
    else:
        np.testing.assert_allclose(ours, theirs, rtol=TOLERANCE, atol=TOLERANCE, err_msg=what)


def assert_same_info(ours, theirs, path="info"):
    """Every key of the numba env's info is the tensor env's, with the same values."""
    missing = sorted(set(theirs) - set(ours))
    assert not missing, (path, missing)
    for key, value in theirs.items():
        if isinstance(value, dict):
            assert_same_info(ours[key], value, f"{path}[{key!r}]")
        elif key == "final_obs":
            final = np.asarray(theirs["_final_obs"])
            assert_close(ours[key][torch.as_tensor(final.copy())], value[final], f"{path}[{key!r}]")
        else:
            assert_close(ours[key], value, f"{path}[{key!r}]")


def run_both(task, mode, steps, n=6, seed=3):
    """`steps` steps of both envs on the same actions (some outside the box), resets where
    DISABLED needs them; every result compared."""
    options = TASKS[task]
    numba_env = FrogSwimVectorEnv(n, autoreset_mode=mode, **options)
    tensor_env = TensorFrogSwimEnv(n, autoreset_mode=mode, **options)
    if task == "set_params":  # the first n frogs' values, the rest the model's
        values = {k: v if np.isscalar(v) else v[:n] for k, v in SET_PARAMS.items()}
        numba_env.set_params(values, indices=np.arange(min(n, 4)))
        tensor_env.set_params(values, indices=np.arange(min(n, 4)))
    rng = np.random.default_rng(seed)
    obs, info = numba_env.reset(seed=seed)
    t_obs, t_info = tensor_env.reset(seed=seed)
    assert_close(t_obs, obs, "reset obs")
    assert_same_info(t_info, info)
    for k in range(steps):
        if mode == AutoresetMode.DISABLED and k % 4 == 3:  # reset some envs by mask
            mask = rng.random(n) < 0.5
            mask[0] = True
            obs, info = numba_env.reset(options={"reset_mask": mask})
            t_obs, t_info = tensor_env.reset(options={"reset_mask": torch.as_tensor(mask)})
            assert_close(t_obs, obs, f"step {k}: masked reset obs")
            assert_same_info(t_info, info)
            continue
        actions = rng.uniform(-1.2, 1.2, numba_env.action_space.shape)
        if mode == AutoresetMode.DISABLED:
            actions[numba_env._ended] = 0.0
            if numba_env._ended.any():
                with pytest.raises(ResetNeeded):
                    numba_env.step(actions)
                with pytest.raises(ResetNeeded):
                    tensor_env.step(torch.as_tensor(actions))
                mask = numba_env._ended.copy()
                obs, info = numba_env.reset(options={"reset_mask": mask})
                t_obs, _ = tensor_env.reset(options={"reset_mask": torch.as_tensor(mask)})
                assert_close(t_obs, obs, f"step {k}: reset of the ended envs")
        result = numba_env.step(actions)
        t_result = tensor_env.step(torch.as_tensor(actions))
        for name, ours, theirs in zip(
            ("obs", "reward", "terminated", "truncated"), t_result[:4], result[:4], strict=True
        ):
            assert_close(ours, theirs, f"step {k}: {name}")
        assert_same_info(t_result[4], result[4], f"step {k}: info")
        assert_close(tensor_env.speeds, numba_env.speeds, f"step {k}: speeds")
        for key, values in numba_env.params.items():
            assert_close(tensor_env.params[key], values, f"step {k}: params[{key!r}]")


def test_steps_match_the_numba_vector_env_briefly():
    run_both("rhythm", AutoresetMode.NEXT_STEP, steps=6, n=3)


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("task", list(TASKS))
def test_steps_match_the_numba_vector_env_over_100_steps(task, mode):
    run_both(task, mode, steps=100, n=4 if task in ("work", "capped", "set_params") else 6)


def test_torch_builds_of_the_formulas_match_the_compiled_ones():
    """Every reward of the registry and the glide, run by torch on tensors (their own code,
    np bound to torch), against their numba builds, over random steps; the rewards' running
    ratios (a conditional expression on the totals) included at a zero total."""
    rng = np.random.default_rng(0)
    n = 50
    fields = {name: rng.uniform(0.0, 1.0, n) for name in Step._fields}
    fields["episode_time"][:5] = 0.0  # a first step: the running ratio's 0 / 0 branch
    fields["episode_joint_work"][:5] = 0.0
    fields["joint_work"][5:8] = 0.0  # no work: economy's 0 branch
    terms = RewardTerms(0.5, 0.7, 0.03, 0.4)
    for name, entry in REWARDS.items():
        built = torch_build(entry.formula)
        got = built(Step(*(torch.tensor(v) for v in fields.values())), terms).numpy()
        expected = [
            entry.formula(Step(*(float(v[i]) for v in fields.values())), terms) for i in range(n)
        ]
        np.testing.assert_allclose(got, expected, rtol=1e-15, atol=1e-15, err_msg=name)
    params = load_model().params
    velocity, duration = rng.uniform(-0.5, 1.5, n), rng.uniform(0.0, 0.5, n)
    speed, distance = torch_build(glide)(torch.tensor(velocity), torch.tensor(duration), params)
    expected = glide(velocity, duration, params)
    np.testing.assert_allclose(speed.numpy(), expected[0], rtol=1e-15)
    np.testing.assert_allclose(distance.numpy(), expected[1], rtol=1e-15, atol=1e-18)


@pytest.mark.slow
def test_returns_are_differentiable_through_the_episode():
    """The return of a 5-stroke sprint is a differentiable function of every action: the
    gradient of the episode's return with respect to the first stroke's action equals its
    central difference (the first stroke sets the speed every later stroke starts from).
    Env 0 carries the gradient, envs 1-6 the first action moved by +-step along each axis."""
    step = 1e-5
    first = torch.tensor([0.3, 0.4, 0.1], dtype=torch.float64, requires_grad=True)
    moves = torch.cat((torch.zeros(1, 3), step * torch.eye(3).repeat_interleave(2, 0)))
    moves[2::2] *= -1.0
    envs = TensorFrogSwimEnv(7, reward="target_speed", strokes=5, glide_duration=0.1)
    envs.reset(seed=0)
    total = 0.0
    for k in range(5):
        action = first + moves if k == 0 else torch.tensor([0.2, 0.1, 0.0]).expand(7, 3)
        _, reward, *_ = envs.step(action)
        total = total + reward
    (gradient,) = torch.autograd.grad(total[0], first)
    central = (total[1::2] - total[2::2]).detach() / (2 * step)
    np.testing.assert_allclose(gradient.numpy(), central.numpy(), rtol=1e-5, atol=1e-9)


def test_truncation_and_frogs_match_the_numba_vector_env_briefly():
    run_both("truncated", AutoresetMode.SAME_STEP, steps=8, n=3)
    run_both("randomized", AutoresetMode.NEXT_STEP, steps=8, n=3)
    run_both("set_params", AutoresetMode.DISABLED, steps=8, n=3)


def test_a_frog_the_twin_cannot_vary_is_refused():
    with pytest.raises(ValueError, match="randomize: body.length is not one the torch twin"):
        TensorFrogSwimEnv(2, randomize={"body.length": (0.04, 0.05)})
    envs = TensorFrogSwimEnv(2)
    with pytest.raises(ValueError, match="set_params: leg.hip_lateral_offset is not one"):
        envs.set_params({"leg.hip_lateral_offset": 0.01})


def test_bad_actions_get_one_line_errors():
    envs = TensorFrogSwimEnv(2)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(2, 3\)"):
        envs.step(torch.zeros(3, 3))
    with pytest.raises(ValueError, match="action must be finite"):
        envs.step(torch.tensor([[0.0, 0.0, float("nan")], [0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="reward must be one of"):
        TensorFrogSwimEnv(2, reward="speed")


def test_the_env_package_does_not_import_torch():
    code = "import sys, frog_env, frog_env.env; sys.exit('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no GPU")
def test_steps_on_cuda_match_cpu():
    options = TASKS["sprint"]
    on_cpu, on_gpu = TensorFrogSwimEnv(8, **options), TensorFrogSwimEnv(8, "cuda", **options)
    on_cpu.reset(seed=1)
    on_gpu.reset(seed=1)
    actions = torch.rand(8, 3, dtype=torch.float64) * 2 - 1
    cpu_result, gpu_result = on_cpu.step(actions), on_gpu.step(actions.cuda())
    assert gpu_result[0].device.type == "cuda"
    for ours, theirs in zip(gpu_result[:3], cpu_result[:3], strict=True):
        torch.testing.assert_close(ours.cpu(), theirs, rtol=1e-12, atol=1e-12)
