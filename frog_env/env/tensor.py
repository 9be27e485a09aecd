"""`TensorFrogSwimEnv`: FrogSwim-v0's vector env on the torch twin, tensors in and out.

Every stroke is `frog_env.torch_model`'s, on the env's torch device (CPU or CUDA), and
everything a step returns is a tensor there, differentiable with respect to the actions:
the speed each env hands on and the episode's totals keep their graph from step to step,
so a training loop can backpropagate an episode's return through its strokes (analytic
policy gradients, `frog_env.agents.apg`), as Brax's and Isaac's loops stay on the GPU.
It behaves as `FrogSwimVectorEnv` step for step (tests/test_tensor_env.py): the same
options, autoreset modes, start speeds from the same seeds, rewards, observations and
`info` keys, up to the twin's round-off (1e-12).

The env's formulas keep their one definition: the reward registry (`rewards.REWARDS`), the
objectives they call and the glide (`frog_env.model.glide`) are run here as their own code,
with `np` bound to torch (`torch_build`), as `frog_env.kernel.builds` runs the same code
compiled by numba. What is control flow of one stroke in the compiled rules, `rules`
`stroke_of_action`, `after_stroke` and `observe` (a branch per env), is written below in
tensor form (`_strokes`, `_after`), and tests/test_tensor_env.py holds the two equal.
Importing this module imports torch; `import frog_env` and `frog_env.env` do not.

    envs = TensorFrogSwimEnv(64, device="cuda", reward="target_speed", strokes=5)
    obs, info = envs.reset(seed=0)
    obs, reward, terminated, truncated, info = envs.step(actions)   # tensors
"""

from __future__ import annotations

import ast
import inspect
import textwrap
import types
from typing import Any

import numpy as np
import torch
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..model import Parameters, glide
from ..torch_model import load_torch_model
from .rewards import REWARDS, RewardTerms, Step
from .rules import PHASE_RANGE, SPEED_BOUND, ActionRules, StrokeOutcome, Task
from .task import FrogSwimTask


def _elementwise(tensor_function, number_function):
    """`tensor_function` where an argument is a tensor (numbers joining it as tensors of its
    device and float dtype), else `number_function`."""

    def apply(*args):
        like = next((a for a in args if isinstance(a, torch.Tensor)), None)
        if like is None:
            return number_function(*args)
        dtype = like.dtype if like.is_floating_point() else torch.float64
        return tensor_function(
            *(
                a
                if isinstance(a, torch.Tensor)
                else torch.tensor(a, dtype=dtype, device=like.device)
                for a in args
            )
        )

    return apply


# The numpy functions the env's formulas call, on tensors (and on plain numbers).
TORCH_NUMPY = types.SimpleNamespace(
    abs=_elementwise(torch.abs, np.abs),
    sign=_elementwise(torch.sign, np.sign),
    log1p=_elementwise(torch.log1p, np.log1p),
    maximum=_elementwise(torch.maximum, np.maximum),
    where=_elementwise(torch.where, np.where),
)
_BUILDS: dict = {}


class _IfToWhere(ast.NodeTransformer):
    """`a if c else b` as `np.where(c, a, b)`: both sides are evaluated, elementwise."""

    def visit_IfExp(self, node):
        self.generic_visit(node)
        where = ast.Attribute(ast.Name("np", ast.Load()), "where", ast.Load())
        return ast.copy_location(ast.Call(where, [node.test, node.body, node.orelse], []), node)


class _TorchModule:
    """A module whose functions are read as their torch builds."""

    def __init__(self, module):
        self._module = module

    def __getattr__(self, name):
        value = getattr(self._module, name)
        return torch_build(value) if _is_formula(value) else value


def _is_formula(value) -> bool:
    """A function of the package, plain or compiled by numba (its `py_func`)."""
    function = getattr(value, "py_func", value)
    return isinstance(function, types.FunctionType) and function.__module__.startswith("frog_env")


def torch_build(function):
    """The torch build of one of the env's formulas: its own code, run with `np` bound to
    `TORCH_NUMPY`, its conditional expressions read as `np.where`, and the formulas and
    compiled modules it calls read as their torch builds (numba's builds are told apart by
    their `py_func`)."""
    source_function = getattr(function, "py_func", function)
    if source_function in _BUILDS:
        return _BUILDS[source_function]
    namespace = {}
    for name, value in source_function.__globals__.items():
        if isinstance(value, types.ModuleType) and value.__name__.startswith("frog_env"):
            value = _TorchModule(value)
        elif _is_formula(value) and value is not function:
            value = _lazy(value)
        namespace[name] = value
    namespace["np"] = TORCH_NUMPY
    code = source_function.__code__
    tree = ast.parse(textwrap.dedent(inspect.getsource(source_function)))
    if any(isinstance(node, ast.IfExp) for node in ast.walk(tree)):
        tree.body[0].decorator_list = []
        tree = ast.fix_missing_locations(_IfToWhere().visit(tree))
        module = compile(tree, source_function.__code__.co_filename, "exec")
        code = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    build = types.FunctionType(code, namespace, source_function.__name__)
    namespace[source_function.__name__] = build  # a formula that calls itself, or its name
    _BUILDS[source_function] = build
    return build


def _lazy(function):
    """`torch_build(function)`, built at its first call."""

    def call(*args):
        return torch_build(function)(*args)

    return call


class TensorFrogSwimEnv(FrogSwimTask, VectorEnv):
    """`num_envs` FrogSwim-v0 envs on the torch twin: `FrogSwimVectorEnv`'s options and
    `autoreset_mode`, plus `device` and `dtype` (float64: the twin's). Actions are tensors
    (num_envs, 3 or 4) of any float dtype on any device; observations, rewards,
    terminated, truncated and every `info` value are tensors on `device`. `info` holds
    `FrogSwimVectorEnv`'s keys and masks; `final_obs` and `final_info` likewise.
    Observations are in `dtype` (the spaces say float32 for numpy users). Start speeds are
    drawn from each env's numpy generator, seeded as `FrogSwimVectorEnv` seeds them."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        device: str | torch.device = "cpu",
        dtype: torch.dtype = torch.float64,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
        **options: Any,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1 (got {num_envs!r})")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"autoreset_mode must be an AutoresetMode or one of "
                f"{[mode.value for mode in AutoresetMode]} (got {autoreset_mode!r})"
            ) from None
        self._setup(options, None)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        n = self.num_envs = num_envs
        self.device, self.dtype = torch.device(device), dtype
        self.single_action_space = self._single_action_space
        self.single_observation_space = self._single_observation_space
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.twin = load_torch_model(self._model.config, device=self.device, dtype=dtype)
        self._rule = ActionRules(*self._rules)
        self._terms = RewardTerms(*Task(*self._task)[2:6])
        self._reward = torch_build(REWARDS[self._options.reward].formula)
        self._glide = torch_build(glide)
        self._parameters = Parameters(*self._p_values)
        self._generators: list[np.random.Generator | None] = [None] * n
        self._speed = self._zeros()
        self._strokes_done = torch.zeros(n, dtype=torch.int64, device=self.device)
        self._episode = self._zeros(3)  # distance, time, joint work so far, per env
        self._ended = torch.zeros(n, dtype=torch.bool, device=self.device)
        self._everywhere = torch.ones(n, dtype=torch.bool, device=self.device)
        self._obs = self._observe(self._speed, self._strokes_done, self._speed, self._speed)

    def _zeros(self, *rows):
        return torch.zeros(*rows, self.num_envs, dtype=self.dtype, device=self.device)

    @property
    def speeds(self) -> torch.Tensor:
        """Body speed of each env at the start of its next stroke, m/s."""
        return self._speed

    def reset(self, *, seed=None, options: dict[str, Any] | None = None):
        """Reset every env, or those of `options["reset_mask"]` (a (num_envs,) bool tensor
        or array); `seed` as `FrogSwimVectorEnv.reset`. The new episodes start without a
        graph: nothing of the ones before flows into them."""
        n = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(
                    f"seed must be None, an int or {n} seeds, one per env (got {len(seeds)} seeds)"
                )
        mask = self._everywhere
        if options is not None and "reset_mask" in options:
            mask = torch.as_tensor(options["reset_mask"], device=self.device)
            if not (mask.dtype == torch.bool and mask.shape == (n,) and mask.any()):
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({n},) "
                    f"with at least one True (got {options['reset_mask']!r})"
                )
        for i in torch.nonzero(mask).flatten().tolist():
            if seeds[i] is not None:
                self._generators[i], _ = seeding.np_random(seeds[i])
        obs = self._reset_envs(mask)
        info = {"v0": torch.where(mask, self._speed, 0.0), "_v0": mask.clone()}
        return obs, info

    def step(self, actions):
        actions = torch.as_tensor(actions, device=self.device).to(self.dtype)
        if actions.shape != (self.num_envs, self._action_size):
            raise ValueError(
                f"action must have shape {(self.num_envs, self._action_size)} "
                f"(got {tuple(actions.shape)})"
            )
        if not torch.isfinite(actions.detach()).all():
            raise ValueError("action must be finite")
        mode, ended = self.autoreset_mode, self._ended
        none = torch.zeros_like(self._everywhere)
        if ended.any():
            if mode == AutoresetMode.DISABLED:
                raise ResetNeeded(
                    f"envs {torch.nonzero(ended).flatten().tolist()} ended their episodes; "
                    "reset them with reset(options={'reset_mask': mask})"
                )
            stepping = ~ended  # NEXT_STEP: reset the ended envs, step the others
            obs, rewards, terminated, columns = self.step_strokes(actions, stepping)
            reset = ended.clone()
            obs = self._reset_envs(reset)
            self._ended = terminated.clone()
            return obs, rewards, terminated, none, self._info(columns, stepping, reset)
        obs, rewards, terminated, columns = self.step_strokes(actions)
        if not terminated.any() or mode != AutoresetMode.SAME_STEP:
            self._ended = terminated.clone()
            return obs, rewards, terminated, none, self._info(columns, self._everywhere)
        final = terminated.clone()
        new_obs = self._reset_envs(terminated)
        info = self._info(columns, ~terminated, reset=final)
        info.update(
            final_obs=obs,
            _final_obs=final,
            final_info=self._info(columns, final),
            _final_info=final,
        )
        return new_obs, rewards, terminated, none, info

    def _info(self, columns, stepped, reset=None):
        """Batched info: `columns` where `stepped` (zero elsewhere), where `reset` the new
        episode's `v0`; each key with its `_key` mask."""
        info = {}
        if stepped.any():
            for key, values in columns.items():
                info[key] = torch.where(stepped, values, torch.zeros_like(values))
                info[f"_{key}"] = stepped
        if reset is not None:
            info["v0"] = torch.where(reset, self._speed, info.get("v0", 0.0))
            info["_v0"] = reset | stepped
        return info

    def step_strokes(self, actions, stepping=None):
        """One stroke in each env where `stepping` (a bool tensor; default all), without
        autoreset: (observations, rewards, terminated, info columns) over all envs, the
        others' unchanged (their rewards 0)."""
        stepping = self._everywhere if stepping is None else stepping
        trans, rot, phase, glide_time, clipped = self._strokes(actions)
        o, v0 = self._options, self._speed
        res = self.twin.simulate(trans, rot, phase, v0, work=self._with_work)
        zero = torch.zeros_like(trans)
        outcome = {
            name: zero if field is None else res[field]
            for name, field in zip(StrokeOutcome._fields, self._outcome_fields, strict=True)
        }
        after = self._after(StrokeOutcome(**outcome), glide_time)
        done, terminated, end_speed, glide_distance, glide_time, reward, swum, totals = after
        keep = stepping.logical_not()
        self._strokes_done = torch.where(stepping, done, self._strokes_done)
        self._episode = torch.where(stepping, totals, self._episode)
        self._speed = torch.where(stepping, end_speed, self._speed)
        rewards = torch.where(stepping, reward, zero)
        terminated = terminated & stepping
        obs = self._observe(self._speed, self._strokes_done, res.peak_velocity, res.glide_velocity)
        if keep.any():
            obs = torch.where(keep[:, None], self._obs, obs)
        self._obs = obs
        columns = {"trans": trans, "rot": rot, "phase": phase, "v0": v0}
        columns.update((k, v) for k, v in res.items() if k not in ("t", "velocity"))
        columns.update(
            glide_duration=glide_time,
            glide_end_speed=end_speed,
            glide_distance=glide_distance,
            action_clipped=clipped,
            reward_peak_velocity=res.peak_velocity,
            reward_glide_velocity=res.glide_velocity,
            reward_distance=swum,
            reward_target_speed=-torch.abs(end_speed - o.target_speed),
            episode_distance=totals[0],
            episode_time=totals[1],
        )
        if self._with_work:
            columns["episode_joint_work"] = totals[2]
        return obs, rewards, terminated, columns

    def _strokes(self, actions):
        """`rules.stroke_of_action` in tensor form: (trans, rot, phase, glide s, clipped)."""
        r = self._rule
        clipped_actions = actions.clamp(-1.0, 1.0)
        clipped = (clipped_actions != actions).any(-1)
        a = clipped_actions.unbind(-1)
        trans = (a[0] + 1.0) / 2.0 * r.max_trans
        rot = (a[1] + 1.0) / 2.0 * r.max_rot
        if np.isnan(r.fixed_phase):
            phase = a[2] * PHASE_RANGE
        else:
            phase = torch.full_like(trans, r.fixed_phase)
        if np.isnan(r.max_glide):
            glide_time = torch.full_like(trans, r.glide_duration)
        else:
            glide_time = (a[3] + 1.0) / 2.0 * r.max_glide
        return trans, rot, phase, glide_time, clipped

    def _after(self, s: StrokeOutcome, glide_time):
        """`rules.after_stroke` in tensor form: a glide after every stroke but the
        episode's last, the reward of the registry's formula, the episode's totals."""
        t = Task(*self._task)
        done = self._strokes_done + 1
        terminated = done >= t.strokes
        glide_time = torch.where(terminated, torch.zeros_like(glide_time), glide_time)
        end_speed, glide_distance = self._glide(s.glide_velocity, glide_time, self._parameters)
        swum = s.distance + glide_distance
        time = t.duration + glide_time
        e = self._episode
        step = Step(
            s.peak_velocity,
            s.glide_velocity,
            s.efficiency,
            s.joint_work,
            s.peak_joint_power,
            swum,
            end_speed,
            time,
            e[0],
            e[1],
            e[2],
        )
        reward = self._reward(step, self._terms)
        totals = torch.stack((e[0] + swum, e[1] + time, e[2] + s.joint_work))
        return done, terminated, end_speed, glide_distance, glide_time, reward, swum, totals

    def _observe(self, speed, strokes_done, peak_velocity, glide_velocity):
        """`rules.observe` in tensor form: speeds clipped to +-SPEED_BOUND."""
        strokes = self._options.strokes
        left = (strokes - strokes_done).to(self.dtype) / strokes
        return torch.stack(
            (
                speed.clamp(-SPEED_BOUND, SPEED_BOUND),
                left,
                peak_velocity.clamp(-SPEED_BOUND, SPEED_BOUND),
                glide_velocity.clamp(-SPEED_BOUND, SPEED_BOUND),
            ),
            -1,
        )

    def _reset_envs(self, mask):
        """Start new episodes in the envs of `mask`; the observations of all envs."""
        low, high = self._options.start_speed
        speeds = self._speed.detach().clone()
        for i in torch.nonzero(mask).flatten().tolist():
            if high == low:
                speeds[i] = low
                continue
            if self._generators[i] is None:
                self._generators[i], _ = seeding.np_random()
            speeds[i] = float(self._generators[i].uniform(low, high))
        if mask.all():  # no graph of the episodes before is kept
            self._speed, self._episode = speeds, self._zeros(3)
        else:
            self._speed = torch.where(mask, speeds, self._speed)
            self._episode = torch.where(mask, 0.0, self._episode)
        self._strokes_done = torch.where(mask, 0, self._strokes_done)
        self._ended = self._ended & ~mask
        zero = torch.zeros_like(self._speed)
        first = self._observe(self._speed, self._strokes_done, zero, zero)
        self._obs = first if mask.all() else torch.where(mask[:, None], first, self._obs)
        return self._obs
