"""The torch twin and the gradient tools, in one run.

0. Agreement: the largest difference between the twin's and the compiled model's summaries
   over 1000 random strokes of the whole box (phase in [-1, 1], v0 in [-0.3, 1.2] m/s), under
   every reading switch, relative to max(|compiled value|, 1e-3 x the field's largest
   |value|).
1. Strokes/s of `TorchFrogModel.simulate` (no gradients, float64, on --device) and of the
   compiled `FrogModel.simulate` (series=False, work included), at batch 1 and 1089.
2. Env-steps/s of the tensor env (frog_env.env.tensor, on --device) and of the compiled
   vector env, at 1, 256 and 4096 envs (sprint's 5-stroke episodes, random actions).
3. The commands' wall time, each in a fresh process, as a user runs them (start-up, imports
   and compiled-code loads included): `frogswim optimize --reward R` for every reward of a
   one-stroke episode (target <= 3 s, and >= 0.999 of the grid optimum), `frogswim
   sensitivity` (<= 5 s), `frogswim evaluate` of a short PPO run (<= 20 s). The machine's
   load average is printed beside them.

Each pair of 1-2 is timed alternately, medians reported (the machine's load hits both).

    python benchmarks/bench_torch.py [--device cuda] [--no-commands] [--repeats 5]
"""

import argparse
import functools
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

import frog_env
from frog_env.env import FrogSwimVectorEnv
from frog_env.env.rewards import REWARDS
from frog_env.env.tensor import TensorFrogSwimEnv
from frog_env.model import SUMMARY_FIELDS
from frog_env.torch_model import load_torch_model

SWITCHES = {
    "shipped": {},
    "work net": {"readings": {"work": "net"}},
    "widths full": {"readings": {"widths": "full"}},
    "eq1_feet both_feet": {"readings": {"eq1_feet": "both_feet"}},
    "rotational_added_mass strip": {"readings": {"rotational_added_mass": "strip"}},
    "segment_inertia paper": {"leg": {"segment_inertia": "paper"}},
    "velocity_reference body": {"readings": {"velocity_reference": "body"}},
}
# Every step a stroke (SAME_STEP: no reset-only steps in either env's count).
SPRINT = dict(reward="target_speed", strokes=5, glide_duration=0.1, autoreset_mode="SameStep")


def alternate(runs, repeats, n):
    """Per second of each of `runs` (name -> function of no arguments doing n items), the
    runs timed alternately, medians of `repeats`."""
    times = {name: [] for name in runs}
    for run in runs.values():
        run()  # compile and warm up
    for _ in range(repeats):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    return {name: n / float(np.median(t)) for name, t in times.items()}


def twin_strokes(twin, tensors):
    with torch.no_grad():
        twin.simulate(*tensors)
    if tensors[0].device.type == "cuda":
        torch.cuda.synchronize()


def tensor_steps(envs, actions):
    with torch.no_grad():
        envs.step(actions)
    if actions.device.type == "cuda":
        torch.cuda.synchronize()


def agreement(n=1000):
    rng = np.random.default_rng(1)
    strokes = (
        rng.uniform(0, 0.8, n),
        rng.uniform(0, 60, n),
        rng.uniform(-1, 1, n),
        rng.uniform(-0.3, 1.2, n),
    )
    out = {}
    for name, config in SWITCHES.items():
        expected = frog_env.load_model(config).simulate(*strokes, series=False)
        with torch.no_grad():
            got = load_torch_model(config).simulate(*(torch.tensor(x) for x in strokes))
        worst = {}
        for field in SUMMARY_FIELDS:
            e, g = expected[field], got[field].numpy()
            scale = np.maximum(np.abs(e), 1e-3 * np.abs(e).max())
            worst[field] = float(np.max(np.abs(e - g) / scale))
        top = max(worst, key=worst.get)
        out[name] = {"field": top, "relative": worst[top]}
        print(f"agreement, {name}: largest relative difference {worst[top]:.1e} ({top})")
    return out


def stroke_speed(device, repeats):
    rng = np.random.default_rng(0)
    compiled, twin = frog_env.load_model(), load_torch_model(device=device)
    out = {}
    for n in (1, 1089):
        strokes = (rng.uniform(0, 0.8, n), rng.uniform(0, 60, n), rng.uniform(-0.5, 0.5, n))
        tensors = tuple(torch.tensor(x, device=device) for x in strokes)
        runs = {
            "compiled": functools.partial(compiled.simulate, *strokes, series=False),
            "torch": functools.partial(twin_strokes, twin, tensors),
        }
        rate = alternate(runs, repeats, n)
        out[n] = {**rate, "torch_over_compiled": rate["torch"] / rate["compiled"]}
        print(
            f"strokes/s at batch {n:>5}: compiled {rate['compiled']:12.0f}, torch on {device} "
            f"{rate['torch']:10.0f}, torch / compiled {out[n]['torch_over_compiled']:.2e}"
        )
    return out


def env_speed(device, repeats):
    out = {}
    for n in (1, 256, 4096):
        compiled = FrogSwimVectorEnv(n, **SPRINT)
        tensor = TensorFrogSwimEnv(n, device=device, **SPRINT)
        compiled.reset(seed=0)
        tensor.reset(seed=0)
        actions = np.random.default_rng(0).uniform(-1, 1, (n, 3))
        runs = {
            "compiled": functools.partial(compiled.step, actions),
            "tensor": functools.partial(tensor_steps, tensor, torch.tensor(actions, device=device)),
        }
        rate = alternate(runs, repeats, n)
        out[n] = {**rate, "tensor_over_compiled": rate["tensor"] / rate["compiled"]}
        print(
            f"env-steps/s with {n:>4} envs: compiled vector env {rate['compiled']:10.0f}, "
            f"tensor env on {device} {rate['tensor']:9.0f}, "
            f"tensor / compiled {out[n]['tensor_over_compiled']:.2e}"
        )
    return out


def command_seconds(*argv):
    """(wall seconds, stdout) of `frogswim ARGV` in a fresh process."""
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "frog_env.cli", *argv],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(Path(frog_env.__file__).parents[1])},
    )
    seconds = time.perf_counter() - start
    if done.returncode:
        raise RuntimeError(f"frogswim {' '.join(argv)} failed: {done.stderr.strip()[-400:]}")
    return seconds, done.stdout


def commands():
    out = {"load_average": os.getloadavg()}
    print(f"load average before the commands: {out['load_average']}")
    optimize = {}
    for reward in REWARDS:
        seconds, text = command_seconds("optimize", "--reward", reward, "--json")
        result = json.loads(text)
        optimize[reward] = {"seconds": seconds, "ratio": result.get("ratio")}
        ratio = "n/a" if result.get("ratio") is None else f"{result['ratio']:.6f}"
        print(f"frogswim optimize --reward {reward}: {seconds:.2f} s, ratio to the grid {ratio}")
    out["optimize"] = optimize
    seconds, _ = command_seconds("sensitivity", "--quiet")
    out["sensitivity"] = seconds
    print(f"frogswim sensitivity: {seconds:.2f} s")
    with tempfile.TemporaryDirectory() as folder:
        run = str(Path(folder) / "run")
        command_seconds(
            "train", "--config", "ppo_peak_velocity", "--timesteps", "2048", "--out", run
        )
        seconds, _ = command_seconds("evaluate", run)
    out["evaluate"] = seconds
    print(f"frogswim evaluate (a PPO peak_velocity run): {seconds:.2f} s")
    out["load_average_after"] = os.getloadavg()
    print(f"load average after the commands: {out['load_average_after']}")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cpu", help="torch device of the twin (cpu, cuda)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-commands", action="store_true", help="skip the command timings")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    device = torch.device(args.device)
    summary = {
        "device": str(device),
        "agreement": agreement(),
        "strokes_per_second": stroke_speed(device, args.repeats),
        "env_steps_per_second": env_speed(device, args.repeats),
    }
    if not args.no_commands:
        summary["commands"] = commands()
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
