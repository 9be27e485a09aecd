"""The work of each `frogswim` command: `cmd_<name>(args)` runs it from its parsed
arguments (`frog_env.cli.parser`). Each imports what it needs when it runs, so that a
command loads only its own dependencies (no torch for `stroke`)."""

from __future__ import annotations

import csv
import functools
import math
import os
import textwrap
from pathlib import Path

import numpy as np

from .. import io, progress
from ..config import key_reference, shipped_configs
from ..model import SUMMARY_FIELDS, field_reference, load_model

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
GRID = (33, 33, 21)  # the exhaustive grid of trans x rot x phase that optimize compares with


class UsageError(Exception):
    """A bad command-line argument; reported in one line with exit code 2."""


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


def _writable(path: Path, option: str) -> None:
    """Refuse at once, before any work, an output path that cannot be written: the nearest
    folder of it that exists must be a writable folder."""
    existing = next(p for p in (path, *path.parents) if p.exists() or p == Path(p.anchor))
    if not existing.is_dir():
        raise UsageError(f"{option} {path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: {existing} is not writable")


def _output_file(path: str | None, option: str = "--out") -> None:
    if path is not None and Path(path).is_dir():
        raise UsageError(f"{option} {path} is a directory; give a file name")
    if path is not None:
        _writable(Path(path).absolute().parent, option)


def _output_folder(path: str | None) -> None:
    if path is None:
        return
    if Path(path).exists() and not Path(path).is_dir():
        raise UsageError(f"--out {path} is a file; give a directory")
    _writable(Path(path).absolute(), "--out")


def cmd_stroke(args) -> None:
    _output_file(args.series, "--series")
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

    _output_file(args.out)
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

    _output_folder(args.out)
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


def cmd_calibrate(args) -> None:
    from ..research import calibration, crossval
    from ..research.calibration_report import calibration_text, cross_validation_text
    from ..research.calibration_spec import read_spec

    _output_file(args.out)
    if (args.cross_validate or args.row_bounds) and not args.out:
        raise UsageError("--cross-validate and --row-bounds need --out FILE.json for the record")
    spec = read_spec(args.spec)
    model = load_model(args.config)
    if args.row_bounds:
        from ..research import calibration_limits, validation

        rows = validation.table(model)["rows"]
        off = [r["id"] for r in rows if r["verdict"] == "off"]
        kept = [r["id"] for r in rows if r["verdict"] == "reproduced"]
        bounds = calibration_limits.row_bounds(model, spec, off, kept)
        bounds["_command"] = "frogswim calibrate --row-bounds" + _argument_text(args)
        io.write_json(args.out, bounds)
        for row, b in bounds.items():
            if not row.startswith("_"):
                held = b["with_the_reproduced_rows"]["error"]
                print(
                    f"{row}: alone {b['error']:.3f} ({b['closest_reading']}); with the "
                    f"reproduced rows kept {held:.3f}"
                )
        print(f"wrote {args.out}")
        return
    if args.cross_validate:
        record = crossval.cross_validate(
            model,
            spec,
            starts=args.starts,
            samples=args.samples,
            workers=args.workers,
            parts=f"{args.out}.parts",
        )
        record["command"] = "frogswim calibrate --cross-validate" + _argument_text(args)
        io.write_json(args.out, record)
        print(cross_validation_text(record))
        print(f"wrote {args.out}")
        return
    targets = args.targets or spec.shipped.targets
    progress.note(f"calibrate: fitting {'the bound' if args.bound else 'the morphology'} ...")
    if args.bound:
        fits = [
            calibration.fit(model, spec, "decisions", o, targets, bound=True, starts=args.starts)
            for o in calibration.OBJECTIVES
        ]
    else:
        fits = calibration.calibrate(
            model,
            spec,
            starts=args.starts,
            objective=args.objective,
            targets=targets,
            samples=args.samples,
        )
    print(calibration_text(fits))
    if args.out:
        io.write_json(args.out, [f.to_dict() for f in fits])
        print(f"wrote {args.out}")


def _argument_text(args) -> str:
    text = "" if args.row_bounds else f" --starts {args.starts} --samples {args.samples}"
    text += f" --out {args.out}"
    text += f" --spec {args.spec}" if args.spec else ""
    return text + (f" --config {args.config}" if args.config else "")


def cmd_validate(args) -> None:
    from ..research import validation
    from ..research.validation_report import validation_markdown, validation_text

    if args.out:
        _output_folder(args.out)
    record = validation.validate(load_model(args.config), config=args.config)
    if args.out:
        io.write_json(Path(args.out) / "validation.json", record)
        io.write_text(Path(args.out) / "validation.md", validation_markdown(record))
    print(io.json_text(record) if args.json else validation_text(record))


def cmd_reproduce(args) -> None:
    from ..research.reproduce import reproduce
    from ..research.validation_report import counts_sentence

    _output_folder(args.out)
    report = reproduce(
        load_model(args.config), args.out, n=args.n, draws=args.draws, config=args.config
    )
    print(
        f"wrote {args.out}/report.md, report.json, sweep.csv and figures in "
        f"{report['seconds']:.1f} s; {counts_sentence(report['validation']['counts'])}"
    )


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


def cmd_sensitivity(args) -> None:
    progress.note("sensitivity: the torch twin's derivatives of every output ...")
    from ..research import sensitivity

    _output_folder(args.out)
    strokes = sensitivity.select_strokes(args.config, args.stroke, args.trans, args.rot, args.phase)
    if args.draws == 1 or args.draws < 0:
        raise UsageError(f"--draws must be 0 (no C_D check) or >= 2 (got {args.draws})")
    table = sensitivity.sensitivity_table(
        args.config,
        strokes,
        cd_check=args.draws > 0,
        draws=args.draws,
        progress=lambda stage: progress.note(f"  {stage}"),
    )
    if args.out:
        io.write_json(Path(args.out) / "sensitivity.json", table)
        sensitivity.sensitivity_figure(table, Path(args.out) / "sensitivity.png")
    print(io.json_text(table) if args.json else sensitivity.sensitivity_text(table))


def cmd_optimize(args) -> None:
    progress.note(f"optimize {args.reward}: Newton steps from {args.starts} starts ...")
    import gymnasium as gym

    from ..research import optimize

    env = gym.make(
        "FrogSwim-v0", reward=args.reward, config=args.config, fixed_phase=args.fixed_phase
    )
    with progress.bar(total=optimize.MAX_ITERATIONS, desc="Newton steps", unit="step") as bar:

        def report(iteration, best):
            bar.update(iteration - bar.n)
            bar.set_postfix(best=f"{best:.6g}")

        with progress.stage(f"Newton steps, then the {' x '.join(map(str, GRID))} grid"):
            result = optimize.episode_optimum(
                env.unwrapped, starts=args.starts, grid=GRID, progress=report
            )
    result["reward_name"] = args.reward
    phase = "free" if args.fixed_phase is None else f"fixed at {args.fixed_phase:g}"
    heading = f"reward {args.reward} (one stroke from rest; phase {phase})"
    print(io.json_text(result) if args.json else optimize.optimum_text(result, heading))


def cmd_codesign(args) -> None:
    from ..research import codesign

    _output_folder(args.out)
    if args.constraint not in codesign.CONSTRAINTS:
        raise UsageError(
            f"--constraint must be one of {', '.join(codesign.CONSTRAINTS)} "
            f"(got {args.constraint!r})"
        )
    try:
        record = codesign.codesign(
            load_model(args.config),
            args.reward,
            args.constraint,
            args.parameter,
            stroke_grid=tuple(args.stroke_grid or codesign.STROKE_GRID),
        )
    except ValueError as exc:  # the reward or its parameter
        raise UsageError(str(exc)) from None
    codesign.write_report(record, args.out)
    print(
        f"wrote {Path(args.out) / 'codesign.md'}, codesign.json and codesign_map.png in "
        f"{record['seconds']:.1f} s. The calibrated foot at its best stroke reaches "
        f"{record['calibrated_over_optimum']:.3f} of the co-designed optimum; its length is "
        f"{record['length_ratio']:.3f} x the optimum's."
    )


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


def cmd_biology(args) -> None:
    from ..research.biology import write_report

    _output_folder(args.out)
    command = (
        f"frogswim biology --out {args.out} --grid {' '.join(map(str, args.grid))} "
        f"--replicates {args.replicates} --seed {args.seed}"
        + (f" --config {args.config}" if args.config else "")
    )
    command += " --ppo" if args.ppo else ""
    command += f" --ppo-timesteps {args.ppo_timesteps}" if args.ppo_timesteps else ""
    command += f" --ioc --ioc-replicates {args.ioc_replicates}" if args.ioc else ""
    ppo = None
    if args.ppo:
        from ..agents.biology import ppo_subset

        ppo = functools.partial(
            ppo_subset, config=args.config, timesteps=args.ppo_timesteps, seed=args.seed
        )
    grid = " x ".join(map(str, args.grid))
    progress.note(
        f"biology: every objective over the {grid} grid, {args.replicates} replicates"
        + (", then inverse optimal control" if args.ioc else "")
        + " ..."
    )
    result = write_report(
        load_model(args.config),
        args.out,
        grid=tuple(args.grid),
        replicates=args.replicates,
        seed=args.seed,
        command=command,
        ppo=ppo,
        ioc=args.ioc,
        ioc_replicates=args.ioc_replicates,
    )
    print(
        f"wrote {Path(args.out) / 'biology.md'}, biology.json and figures in "
        f"{result['seconds']:.1f} s. {result['verdict']['text']}"
    )
