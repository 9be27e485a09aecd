"""The work of each `frogswim` command: `cmd_<name>(args)` runs it from its parsed
arguments (`frog_env.cli.parser`). Each imports what it needs when it runs, so that a
command loads only its own dependencies (no torch for `stroke`)."""

from __future__ import annotations

import csv
import math
import textwrap
from pathlib import Path

import numpy as np

from .. import io, progress
from ..config import key_reference, shipped_configs
from ..model import SUMMARY_FIELDS, field_reference, load_model
from .checks import UsageError, output_file, output_folder

SERIES_COLUMNS = (
    "t",
    "velocity",
    "thrust",
    "thrust_drag",
    "thrust_added_mass",
    "thrust_translational",
    "thrust_rotational",
    "foot_translational_velocity",
    "foot_rotational_velocity",
    "foot_angle",
)


IMPULSE_PARTS = ("total", "translational", "rotational", "drag", "added_mass")


def stroke_json(summary: dict) -> dict:
    """One stroke's summaries as `frogswim stroke --json` prints them."""
    out = dict(summary)
    out["impulse"] = {part: summary[f"impulse_{part}"] for part in IMPULSE_PARTS}
    if "joint_work" in summary:
        out["joint_work_by_joint"] = {
            j: summary[f"joint_work_{j}"] for j in ("hip", "knee", "ankle")
        }
    return out


def write_series(path: str, res) -> None:
    columns = [res.t] + [res[name] for name in SERIES_COLUMNS[1:]]
    with io.atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(SERIES_COLUMNS)
        writer.writerows(np.column_stack(columns).tolist())


def _table(summary: dict) -> str:
    inputs = (
        ("trans", "m/s", "peak foot translational velocity"),
        ("rot", "rad/s", "peak foot rotational velocity"),
        ("phase", "1", "rotation lag, fraction of the stroke"),
        ("v0", "m/s", "initial body velocity"),
    )
    rows = list(inputs) + [(k, u, d) for k, (u, d) in SUMMARY_FIELDS.items() if k in summary]
    width = max(len(k) for k, _, _ in rows)
    return "\n".join(f"{k:<{width}}  {summary[k]:>12.6g}  {u:<6} {d}" for k, u, d in rows)


def cmd_stroke(args) -> None:
    output_file(args.series, "--series")
    model = load_model(args.config)
    res = model.simulate(
        args.trans, args.rot, args.phase, args.v0, series=bool(args.series), work=not args.no_work
    )
    summary = res.summary()
    text = io.json_text(stroke_json(summary)) if args.json else _table(summary)
    if args.series:
        write_series(args.series, res)
    print(text)


def cmd_animate(args) -> None:
    from ..env.rendering import save_animation, stroke_frames

    output_file(args.out)
    model = load_model(args.config)
    model.simulate(args.trans, args.rot, args.phase)  # validates the stroke (and its reach)
    progress.note(f"animate: drawing {args.frames} frames ...")
    save_animation(stroke_frames(model, args.trans, args.rot, args.phase, args.frames), args.out)
    print(f"wrote {args.out} ({args.frames} frames)")


def _distinct_phases(phases: list[float]) -> list[float]:
    """--phase values, each named differently in the map file names (`phase{p:g}`)."""
    names = [f"{p:g}" for p in phases]
    for p, name in zip(phases, names, strict=True):
        if not math.isfinite(p) or not -1 <= p <= 1:
            raise UsageError(f"--phase must lie in [-1, 1] (got {p})")
        if names.count(name) > 1:
            raise UsageError(f"--phase {name} is given twice")
    return phases


def cmd_sweep(args) -> None:
    from ..research import figures, sweeps

    output_folder(args.out)
    phases = _distinct_phases(args.phase)
    model = load_model(args.config)
    progress.note(f"sweep: {args.n} x {args.n} strokes at {len(phases)} phase(s) ...")
    table = sweeps.sweep(model, n=args.n, phases=phases)
    out = Path(args.out)
    sweeps.write_sweep_csv(out / "sweep.csv", table)
    for phase in progress.bar(args.phase, desc="maps", unit="phase"):
        for column in figures.MAPS:
            figures.sweep_map(table, column, out / f"map_{column}_phase{phase:g}.png", phase=phase)
    print(f"wrote {out / 'sweep.csv'} ({len(table['peak_velocity'])} strokes) and maps")


def cmd_train(args) -> None:
    progress.note(f"train: {args.algo or 'the algorithm'} of {args.config} into {args.out} ...")
    from frog_env.agents.curves import learning_curve
    from frog_env.agents.train import train

    model = train(
        args.config,
        args.out,
        timesteps=args.timesteps,
        seed=args.seed,
        resume=args.resume,
        overwrite=args.overwrite,
        progress=progress.enabled(),
        algo=args.algo,
    )
    curve = learning_curve(args.out)
    saved = "model.zip" if (Path(args.out) / "model.zip").exists() else "model.pt"
    print(f"trained {model.num_timesteps} timesteps; model in {Path(args.out) / saved}")
    if curve is not None:
        print(f"learning curve: {curve}")
    print(f"TensorBoard logs: tensorboard --logdir {Path(args.out) / 'tensorboard'}")


def cmd_evaluate(args) -> None:
    run = Path(args.run_dir)
    if not run.is_dir():
        raise UsageError(f"{run}: no such folder (a run folder of frogswim train --out)")
    if not any((run / name).is_file() for name in ("model.zip", "model.pt")):
        raise UsageError(f"{run} holds no model.zip: is it a finished frogswim train run?")
    progress.note(f"evaluate {run}: the learned stroke, the grid and gradient optima ...")
    from frog_env.agents.evaluate import evaluate

    result = evaluate(args.run_dir)
    if args.json:
        print(io.json_text(result))
    else:
        print((Path(args.run_dir) / "evaluation.md").read_text())


def config_summary(path: Path, width: int = 90) -> str:
    """A shipped config's opening comment, shortened to `width`."""
    comment = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        comment.append(line.lstrip("# ").strip())
    return textwrap.shorten(" ".join(comment), width, placeholder=" ...")


def cmd_configs(args) -> None:
    configs = shipped_configs()
    if args.keys:
        print(key_reference(), end="")
        return
    if args.fields:
        print(field_reference(), end="")
        return
    if args.name:
        if args.name.removesuffix(".yaml") not in configs:
            raise UsageError(f"no shipped config {args.name!r} (shipped: {', '.join(configs)})")
        print(configs[args.name.removesuffix(".yaml")].read_text(), end="")
        return
    width = max(len(name) for name in configs)
    for name, path in configs.items():
        print(f"{name:<{width}}  {config_summary(path)}")


def cmd_warmup(args) -> None:
    """Compile (or load from the cache) the kernels of every public call: one stroke and a
    batch (the serial and the threaded kernel), the env and the vector env, one step each;
    say whether the ahead-of-time kernels (frog_env.compile.precompiled) serve the single env."""
    import time

    import gymnasium as gym

    from ..compile import precompiled
    from ..compile.jit import cache_in_use, compile_counts

    batch = 256  # strokes, past the size from which the threaded kernel runs
    progress.note("warmup: compiling (or loading) every kernel ...")
    start = time.perf_counter()
    model = load_model()
    model.simulate(0.5, 30.0)
    model.simulate([0.5] * batch, 30.0)
    env = gym.make("FrogSwim-v0")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    for n in (1, batch):
        envs = gym.make_vec("FrogSwim-v0", num_envs=n, vectorization_mode="vector_entry_point")
        envs.reset(seed=0)
        envs.step(envs.action_space.sample())
        envs.close()
    compiled, loaded = compile_counts()
    print(
        f"compiled {compiled} and loaded {loaded} kernels in "
        f"{time.perf_counter() - start:.1f} s; cache: {cache_in_use() or 'none (in memory)'}"
    )
    if precompiled.in_use():
        print("ahead-of-time kernels: in use (a single env starts without compiling)")
    else:
        print(
            "ahead-of-time kernels: not in use (not built, or built from other sources: "
            "reinstall to rebuild them); a fresh cache compiles before the first step"
        )


def cmd_experiment(args) -> None:
    progress.note(f"experiment {args.config}: trials on Ray Tune ...")
    from frog_env.agents.experiment import run_experiment

    summary = run_experiment(
        args.config,
        args.out,
        address=args.address,
        num_cpus=args.num_cpus,
        dashboard=args.dashboard,
    )
    print(
        f"{summary['finished']} of {summary['trials']} trials finished; "
        f"wrote {Path(args.out) / 'results.csv'} and summary.md"
    )
