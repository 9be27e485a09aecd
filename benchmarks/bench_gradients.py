"""Gradients against PPO: env-steps and wall time to 98 % of the best known return, on five
tasks, for gradient ascent, APG and PPO (3 seeds each).

Tasks (the shipped configs' envs): peak_velocity, glide_velocity, efficiency (one stroke
from rest), sprint and rhythm (5-stroke episodes from rest: ppo_sprint, ppo_rhythm).
- gradient ascent: `frog_env.research.optimize.maximize` (Newton steps on central differences
  of the compiled model) from 4 seeded random starts: over the stroke (trans, rot, phase) for
  the one-stroke tasks, over the open-loop sequence of the episode's 5 actions for sprint
  and rhythm (every episode starts from rest, so the best sequence is the best policy).
  Env-steps: the strokes of every episode simulated, stencils included.
- APG: `frogswim train` with configs/apg_<task>.yaml (frog_env.agents.apg, the torch twin).
  Env-steps: training strokes.
- PPO: `frogswim train` with configs/ppo_<task>.yaml. Env-steps: timesteps.
APG and PPO are evaluated every `--every` env-steps (APG) or 2048 timesteps (PPO) by one
deterministic episode in the compiled env (not counted in the wall time), and stop at 98 %.

The best known return is the highest of the grid's best constant stroke (and glide), the
best open-loop sequence found from it (multi-stroke tasks), the gradient-ascent optima and
every run's returns. A return R scores
(R - floor) / (best - floor): floor 0 for the tasks whose returns are positive, and for
sprint (returns <= 0, best about 0) the best constant stroke's return, so that 98 % means
closing 98 % of the gap from the best constant stroke to the best known.

    python benchmarks/bench_gradients.py [--seeds 0 1 2] [--tasks sprint ...] [--out FILE.json]
    python benchmarks/bench_gradients.py --bias   # autograd against differences where the
                                                  # return is not smooth
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

from frog_env import objectives
from frog_env.agents.train import load_run_config, train
from frog_env.config import read_yaml
from frog_env.env import FrogSwimVectorEnv
from frog_env.env.task import POWER_CAP_FRACTION
from frog_env.io import write_json
from frog_env.research.optimize import episode_objective, episode_optimum, maximize, stroke_box

CONFIGS = Path(__file__).resolve().parents[1] / "frog_env" / "configs"
TASKS = ("peak_velocity", "glide_velocity", "efficiency", "sprint", "rhythm")
FRACTION = 0.98
PPO_CHUNK = 2048


def env_kwargs(task):
    return load_run_config(CONFIGS / f"ppo_{task}.yaml").get("env_kwargs", {})


def sequence_objective(kwargs):
    """Points (m, strokes x actions) -> the returns of m episodes of those open-loop actions,
    stepped in the compiled vector env (m envs)."""
    probe = FrogSwimVectorEnv(1, **kwargs)
    strokes, size = probe.strokes_per_episode, probe.single_action_space.shape[0]

    def objective(points):
        envs = FrogSwimVectorEnv(len(points), autoreset_mode=AutoresetMode.DISABLED, **kwargs)
        envs.reset(seed=0)
        actions = points.reshape(len(points), strokes, size)
        total = np.zeros(len(points))
        for k in range(strokes):
            total += envs.step(actions[:, k])[1]
        return total

    return objective, strokes, size


def gradient_ascent(task, seed, starts=4):
    """`maximize` from seeded random starts: (trace of (seconds, env-steps, best), best x)."""
    kwargs = env_kwargs(task)
    env = gym.make("FrogSwim-v0", **kwargs).unwrapped
    rng = np.random.default_rng(seed)
    if env.strokes_per_episode == 1:
        low, high = stroke_box(env)
        objective, per_point = episode_objective(env), 1
    else:
        objective, strokes, size = sequence_objective(kwargs)
        low, high = -np.ones(strokes * size), np.ones(strokes * size)
        per_point = strokes
    initial = rng.uniform(low, high, (starts, len(low)))
    found = maximize(objective, low, high, initial=initial)
    trace = [(t, n * per_point, best) for t, n, best in found["trace"]]
    return trace, found["value"]


def constant_baseline(task):
    """The grid's best constant stroke (and glide), polished (the floor of sprint's score),
    and for a multi-stroke task the best open-loop sequence from it (a candidate for the
    best known return, not a method timed here): (constant's return, sequence's return)."""
    kwargs = env_kwargs(task)
    env = gym.make("FrogSwim-v0", **kwargs).unwrapped
    grid = (17, 17, 11, 11) if env.options.glide_action else (33, 33, 21)
    found = episode_optimum(env, starts=4, grid=grid)
    if env.strokes_per_episode == 1:
        return found["reward"], found["reward"]
    action = np.clip(env.stroke_to_action(**found["stroke"]), -1.0, 1.0)
    objective, strokes, size = sequence_objective(kwargs)
    bound = np.ones(strokes * size)
    sequence = maximize(objective, -bound, bound, initial=np.tile(action, strokes))
    return found["reward"], sequence["value"]


class Recorder:
    """Evaluates a run every so many env-steps (one deterministic episode in the compiled
    env), and records (learning seconds, env-steps, return); stops it at `target`."""

    def __init__(self, task, target, every):
        self.env = gym.make("FrogSwim-v0", **env_kwargs(task))
        self.target, self.every, self.trace = target, every, []
        self.learning, self.mark, self.next = 0.0, time.perf_counter(), every

    def evaluate(self, policy, steps) -> bool:
        """Record at `steps`; False once the target is reached."""
        self.learning += time.perf_counter() - self.mark
        obs, _ = self.env.reset(seed=0)
        total, done = 0.0, False
        while not done:
            action, _ = policy.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = self.env.step(action)
            total, done = total + float(reward), terminated or truncated
        self.trace.append((self.learning, steps, total))
        self.mark = time.perf_counter()
        return total < self.target

    def apg(self, policy):
        if policy.num_timesteps < self.next:
            return True
        self.next += self.every
        return self.evaluate(policy, policy.num_timesteps)

    def ppo(self):
        from stable_baselines3.common.callbacks import BaseCallback

        recorder = self

        class Stop(BaseCallback):
            def _on_step(self):
                if self.num_timesteps % PPO_CHUNK:
                    return True
                return recorder.evaluate(self.model, self.num_timesteps)

        return Stop()


def learner_run(algo, task, seed, target, every):
    """One `frogswim train` run of configs/<algo>_<task>.yaml, stopped at `target`."""
    config = read_yaml(CONFIGS / f"{algo}_{task}.yaml", "training config")
    config["frogswim"] = {**config["frogswim"], "eval_freq": 10**9, "checkpoint_freq": 10**9}
    recorder = Recorder(task, target, every if algo == "apg" else PPO_CHUNK)
    callback = recorder.apg if algo == "apg" else recorder.ppo()
    with tempfile.TemporaryDirectory() as out:
        train(config, Path(out) / "run", seed=seed, progress=False, callback=callback)
    return recorder.trace


def first_reaching(trace, target):
    """(seconds, env-steps) of the first entry of `trace` at or above `target`, or None."""
    return next(((t, n) for t, n, value in trace if value >= target), None)


def tensor_returns(kwargs, actions, grad=False):
    """Returns (m,) of episodes of open-loop `actions` (m, strokes, action size) in the
    tensor env (the twin), with their graph when `grad`."""
    import torch

    from frog_env.env.tensor import TensorFrogSwimEnv

    envs = TensorFrogSwimEnv(actions.shape[0], autoreset_mode=AutoresetMode.DISABLED, **kwargs)
    envs.reset(seed=0)
    total = 0.0
    with torch.set_grad_enabled(grad):
        for k in range(actions.shape[1]):
            total = total + envs.step(actions[:, k])[1]
    return total


BIAS_CASES = {
    # name: (env kwargs, the stroke's actions, the component moved, what is not smooth there)
    "power cap": (
        dict(reward="power_limited_peak_velocity"),
        None,
        (0, 2),
        "a stroke on the cap, where (cap / power)^8 starts",
    ),
    "glide-or-stroke": (
        dict(reward="distance_per_time", strokes=2, glide_action=True, max_glide=0.5),
        [[0.9, 0.9, 0.0, -1.0], [0.9, 0.9, 0.0, 0.0]],
        (0, 3),
        "the first glide at 0 s (action -1): no glide below it",
    ),
    "action box": (
        dict(reward="peak_velocity"),
        [[1.0, 0.5, 0.0]],
        (0, 0),
        "trans at its bound: clipped above it",
    ),
    "target kink": (
        dict(reward="target_speed", strokes=1),
        None,
        (0, 0),
        "|v - target| at v = target, v the speed handed on",
    ),
}


def gradient_bias(steps=(1e-2, 1e-3, 1e-4)):
    """Autograd through the tensor env against central differences of the same return, at
    each non-smooth point of BIAS_CASES: (autograd, {step: difference quotient})."""
    import torch

    out = {}
    for name, (kwargs, actions, (stroke, component), why) in BIAS_CASES.items():
        if actions is None:
            actions = [_on_the_kink(name, gym.make("FrogSwim-v0", **kwargs).unwrapped).tolist()]
        a = torch.tensor([actions], dtype=torch.float64, requires_grad=True)
        (gradient,) = torch.autograd.grad(tensor_returns(kwargs, a, grad=True).sum(), a)
        autograd = float(gradient[0, stroke, component])
        quotients = {}
        for h in steps:
            moved = a.detach().repeat(2, 1, 1)
            moved[0, stroke, component] += h
            moved[1, stroke, component] -= h
            plus, minus = tensor_returns(kwargs, moved).tolist()
            quotients[h] = (plus - minus) / (2 * h)
        out[name] = {"why": why, "autograd": autograd, "central": quotients}
        print(
            f"{name} ({why}): autograd {autograd:+.6g}; central "
            + ", ".join(f"h={h:g}: {q:+.6g}" for h, q in quotients.items()),
            flush=True,
        )
    return out


def _on_the_kink(name, env):
    """The action of the stroke on the kink of case `name`, at the largest rotation: for the
    power cap, at the largest translation too (just inside the box's corner, off its clip),
    the phase where the peak joint power, falling with the phase, is the env's default cap;
    for the target, at phase 0, the translation where the speed handed on, rising with it,
    is the target. Each by bisection."""
    s = env.model.config.stroke
    trans, rot = (1 - 1e-9) * s.max_translational_velocity, s.max_rotational_velocity
    if name == "power cap":
        rot *= 1 - 1e-9
        cap = POWER_CAP_FRACTION * float(objectives.reference_stroke(env.model).peak_joint_power)
        phase = _bisect(lambda x: _power(env, trans, rot, x) > cap, 0.0, 0.5)
        print(f"{name}: trans {trans:.4g} m/s, rot {rot:.4g} rad/s, phase {phase:.4f}")
        return env.stroke_to_action(trans, rot, phase)
    if name != "target kink":
        raise ValueError(f"no kink is found for the case {name!r}")
    trans = _bisect(lambda x: _handed_on(env, x, rot) < env.options.target_speed, 0.0, trans)
    print(f"{name}: trans {trans:.4f} m/s, rot {rot:.4g} rad/s, phase 0")
    return env.stroke_to_action(trans, rot, 0.0)


def _bisect(below_root, lo, hi, rounds=60):
    """The point in [lo, hi] where `below_root` (True below it) turns False."""
    if not below_root(lo) or below_root(hi):
        raise ValueError(f"no root between {lo:g} and {hi:g}: the kink lies outside the box")
    for _ in range(rounds):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if below_root(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def _power(env, trans, rot, phase):
    return float(env.model.simulate(trans, rot, phase, series=False).peak_joint_power)


def _handed_on(env, trans, rot):
    return float(env.model.simulate(trans, rot, 0.0, series=False).end_velocity)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument("--methods", nargs="+", default=["gradient", "apg", "ppo"])
    parser.add_argument("--every", type=int, default=1, help="APG: env-steps between checks")
    parser.add_argument("--out", default="bench_gradients.json")
    parser.add_argument("--bias", action="store_true", help="only the gradients' bias")
    args = parser.parse_args()
    if args.bias:
        write_json(args.out, {"bias": gradient_bias()})
        return
    results = {}
    for task in args.tasks:
        constant, sequence = constant_baseline(task)
        floor = constant if task == "sprint" else 0.0
        runs = {"gradient": {s: gradient_ascent(task, s) for s in args.seeds}}
        best = max([constant, sequence] + [value for _, value in runs["gradient"].values()])
        # APG and PPO stop at 98 % of the best known so far, then the best is updated.
        target = floor + FRACTION * (best - floor)
        for algo in ("apg", "ppo"):
            if algo in args.methods:
                runs[algo] = {
                    s: (learner_run(algo, task, s, target, args.every), None) for s in args.seeds
                }
                for trace, _ in runs[algo].values():
                    best = max([best] + [value for _, _, value in trace])
        target = floor + FRACTION * (best - floor)
        results[task] = {
            "best_known": best,
            "best_constant": constant,
            "best_sequence_from_constant": sequence,
            "floor": floor,
            "target": target,
            "methods": {},
        }
        for method, by_seed in runs.items():
            reached = {s: first_reaching(trace, target) for s, (trace, _) in by_seed.items()}
            finals = {s: trace[-1][2] for s, (trace, _) in by_seed.items()}
            results[task]["methods"][method] = {
                "seconds": {s: r and r[0] for s, r in reached.items()},
                "env_steps": {s: r and r[1] for s, r in reached.items()},
                "budget_steps": {s: by_seed[s][0][-1][1] for s in by_seed},
                "final_score": {s: (v - floor) / (best - floor) for s, v in finals.items()},
            }
        print(json.dumps({task: results[task]}, indent=1), flush=True)
        write_json(args.out, results)
    print(markdown(results))


def markdown(results) -> str:
    def cell(values, missing, fmt):
        """`values` by seed; where the run did not reach 98 %, `missing(seed)`."""
        return " / ".join(fmt(v) if v is not None else missing(s) for s, v in values.items())

    lines = [
        "| task | best known | method | env-steps to 98 % (seeds) | seconds to 98 % "
        "| final score |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for task, r in results.items():
        for method, m in r["methods"].items():
            budget = m["budget_steps"]
            lines.append(
                f"| {task} | {r['best_known']:.5g} | {method} | "
                f"{cell(m['env_steps'], lambda s, b=budget: f'>{b[s]}', str)} | "
                f"{cell(m['seconds'], lambda s: 'not reached', lambda v: f'{v:.1f}')} | "
                + " / ".join(f"{v:.4f}" for v in m["final_score"].values())
                + " |"
            )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
