"""`frogswim`: the command line of frog_env.

    frogswim stroke --trans 0.8 --rot 60 [--phase 0.2] [--v0 0] [--json] [--series s.csv]
    frogswim animate --trans 0.8 --rot 60 [--phase 0.2] --out stroke.gif
    frogswim configs [NAME]

Bad arguments and inputs print one line, ``frogswim: error: ...``, and exit with code 2;
all of them are checked before the first file is written. Ctrl-C prints
``frogswim: interrupted`` and exits with 130 (SIGTERM: ``frogswim: terminated``, 143). Every
file is written through `frog_env.io`, so an interrupted command leaves no truncated file.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import math
import signal
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np

from . import io
from .config import ConfigError, config_path, key_reference, shipped_configs
from .model import SUMMARY_FIELDS, field_reference, load_model

EXIT_USAGE = 2
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM
# The optional extras of pyproject.toml, with the modules each provides (import names).
EXTRAS = {
    "analysis": ("sklearn",),
    "agents": ("stable_baselines3", "torch", "tensorboard", "rich"),
    "experiments": ("ray",),
}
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


class UsageError(Exception):
    """A bad command-line argument; reported in one line with exit code 2."""


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that temporary files are removed on the way out."""


def _terminate(signum, frame):
    raise Terminated


def missing_extra(extras: tuple[str, ...]) -> str | None:
    """The first of `extras` whose modules are not all installed, or None."""
    for extra in extras:
        if any(importlib.util.find_spec(module) is None for module in EXTRAS[extra]):
            return extra
    return None


def extra_of(module: str) -> str | None:
    """The extra that installs the top-level module `module`, if any."""
    return next((extra for extra, modules in EXTRAS.items() if module in modules), None)


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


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


def _output_file(path: str | None, option: str = "--out") -> None:
    if path is not None and Path(path).is_dir():
        raise UsageError(f"{option} {path} is a directory; give a file name")


def _output_folder(path: str) -> None:
    if Path(path).exists() and not Path(path).is_dir():
        raise UsageError(f"--out {path} is a file; give a directory")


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
    from .rendering import save_animation, stroke_frames

    _output_file(args.out)
    model = load_model(args.config)
    model.simulate(args.trans, args.rot, args.phase)  # validates the stroke (and its reach)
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
    from . import figures, paper

    _output_folder(args.out)
    phases = _distinct_phases(args.phase)
    model = load_model(args.config)
    table = paper.sweep(model, n=args.n, phases=phases)
    out = Path(args.out)
    paper.write_sweep_csv(out / "sweep.csv", table)
    for phase in args.phase:
        for column in figures.MAPS:
            figures.performance_map(
                table, column, out / f"map_{column}_phase{phase:g}.png", phase=phase
            )
    print(f"wrote {out / 'sweep.csv'} ({len(table['peak_velocity'])} strokes) and maps")


def cmd_calibrate(args) -> None:
    from . import paper

    _output_file(args.out)
    spec = paper.calibration_spec(args.spec)
    model = load_model(args.config)
    if args.bound:
        fits = list(paper.calibration_bound(model, spec, starts=args.starts).values())
    else:
        fits = paper.calibrate(model, spec, starts=args.starts, objective=args.objective)
    print(calibration_text(fits))
    if args.out:
        io.write_json(args.out, [f.to_dict() for f in fits])
        print(f"wrote {args.out}")


def calibration_text(fits) -> str:
    from .paper import TARGETS

    labels = [f"{f.reading}, {f.objective}" for f in fits]
    width = max(len(label) for label in labels) + 2
    lines = ["Targets (docs/model.md §7): paper, and the model (error) for each fit"]
    lines.append(f"{'':<44}{'paper':>8}" + "".join(f"{label:>{width}}" for label in labels))
    for t in TARGETS:
        row = f"{t.name:<44}{t.paper:>8g}"
        row += "".join(
            f"{f.model_values[t.name]:>{width - 10}.3f} ({f.errors_pct()[t.name]:+5.1f}%)"
            for f in fits
        )
        lines.append(row)
    lines.append("")
    for f in fits:
        lines.append(
            f"reading {f.reading}, {f.objective}: worst residual {f.worst_pct:.2f} %, "
            f"cost 0.5 sum r^2 = {f.cost:.4g} ({f.evaluations} model evaluations)"
        )
        for key, value in f.parameters.items():
            low, high = f.bounds[key]
            flag = f"  ON {f.on_bound[key].upper()} BOUND" if key in f.on_bound else ""
            lines.append(f"  {key:<24} {value:.5g}   bounds [{low:g}, {high:g}]{flag}")
    return "\n".join(lines)


def cmd_reproduce(args) -> None:
    from .reproduce import reproduce

    _output_folder(args.out)
    report = reproduce(
        load_model(args.config), args.out, n=args.n, draws=args.draws, config=args.config
    )
    worst = max(abs(t["error_pct"]) for t in report["targets"])
    print(
        f"wrote {args.out}/report.md, report.json, sweep.csv and figures in "
        f"{report['seconds']:.1f} s; largest calibration-target error {worst:.1f} %"
    )


def cmd_train(args) -> None:
    from frog_agents.train import train

    model = train(
        args.config,
        args.out,
        timesteps=args.timesteps,
        seed=args.seed,
        resume=args.resume,
        overwrite=args.overwrite,
    )
    print(f"trained {model.num_timesteps} timesteps; model in {Path(args.out) / 'model.zip'}")


def cmd_evaluate(args) -> None:
    from frog_agents.evaluate import evaluate

    result = evaluate(args.run_dir)
    if args.json:
        print(io.json_text(result))
    else:
        print((Path(args.run_dir) / "evaluation.md").read_text())


def cmd_sensitivity(args) -> None:
    from .torch_model import sensitivity

    strokes = sensitivity.select_strokes(args.config, args.stroke, args.trans, args.rot, args.phase)
    if args.draws == 1 or args.draws < 0:
        raise UsageError(f"--draws must be 0 (no C_D check) or >= 2 (got {args.draws})")
    table = sensitivity.sensitivity_table(
        args.config, strokes, cd_check=args.draws > 0, draws=args.draws
    )
    if args.out:
        io.write_json(Path(args.out) / "sensitivity.json", table)
        sensitivity.sensitivity_figure(table, Path(args.out) / "sensitivity.png")
    print(io.json_text(table) if args.json else sensitivity.sensitivity_text(table))


def cmd_optimize(args) -> None:
    from .torch_model import optimize

    result = optimize.optimize(args.reward, args.config, args.fixed_phase, args.starts)
    print(io.json_text(result) if args.json else optimize.optimize_text(result))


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


def _add_config_argument(p, help="YAML file merged over configs/xenopus.yaml") -> None:
    p.add_argument("--config", type=_config_file, help=help + "; a path or a shipped name")


def cmd_warmup(args) -> None:
    """Compile (or load from the cache) the kernels of every public call: one stroke and a
    batch (the serial and the threaded kernel), the env and the vector env, one step each;
    say whether the ahead-of-time kernels (frog_env.precompiled) serve the single env."""
    import time

    import gymnasium as gym

    from . import precompiled
    from .jit import cache_in_use, compile_counts

    batch = 256  # strokes, past the size from which the threaded kernel runs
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
    from frog_agents.experiment import run_experiment

    summary = run_experiment(args.config, args.out, address=args.address, num_cpus=args.num_cpus)
    print(
        f"{summary['finished']} of {summary['trials']} trials finished; "
        f"wrote {Path(args.out) / 'results.csv'} and summary.md"
    )


def cmd_biology(args) -> None:
    from .biology_report import write_report

    _output_folder(args.out)
    command = (
        f"frogswim biology --out {args.out} --grid {' '.join(map(str, args.grid))} "
        f"--replicates {args.replicates} --seed {args.seed}"
        + (f" --config {args.config}" if args.config else "")
    )
    command += " --ppo" if args.ppo else ""
    command += f" --ppo-timesteps {args.ppo_timesteps}" if args.ppo_timesteps else ""
    result = write_report(
        load_model(args.config),
        args.out,
        grid=tuple(args.grid),
        replicates=args.replicates,
        seed=args.seed,
        command=command,
        ppo=args.ppo,
        ppo_timesteps=args.ppo_timesteps,
        config=args.config,
    )
    print(
        f"wrote {Path(args.out) / 'biology.md'}, biology.json and figures in "
        f"{result['seconds']:.1f} s. {result['verdict']['text']}"
    )


def _add_stroke_arguments(p) -> None:
    _add_config_argument(p)
    p.add_argument(
        "--trans", type=float, required=True, help="peak foot translational velocity, m/s"
    )
    p.add_argument("--rot", type=float, required=True, help="peak foot rotational velocity, rad/s")
    p.add_argument("--phase", type=float, default=0.0, help="rotation lag, fraction of the stroke")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="frogswim", description="Anuran swimming model of Richards (2008).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("stroke", help="simulate one power stroke and print its summaries")
    _add_stroke_arguments(p)
    p.add_argument("--v0", type=float, default=0.0, help="initial body velocity, m/s")
    p.add_argument(
        "--no-work",
        action="store_true",
        help="skip the leg's inverse dynamics (joint work, efficiency)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--series", metavar="FILE.csv", help="write the time series to a CSV file")
    p.set_defaults(func=cmd_stroke)

    p = sub.add_parser("animate", help="top view of the frog through one stroke, as a GIF")
    _add_stroke_arguments(p)
    p.add_argument("--frames", type=_at_least(2), default=24, help="frames through the stroke")
    p.add_argument("--out", required=True, help="output GIF file")
    p.set_defaults(func=cmd_animate)

    p = sub.add_parser("sweep", help="the paper's performance space: sweep.csv and maps")
    _add_config_argument(p)
    p.add_argument("--n", type=_grid_steps, default=33, help="grid steps per axis (default 33)")
    p.add_argument("--phase", type=float, nargs="+", default=[0.0], help="rotation lag(s)")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("calibrate", help="fit the unpublished morphology to the paper's results")
    _add_config_argument(p)
    p.add_argument(
        "--spec",
        type=_config_file,
        help="calibration spec, a path or a shipped name (default: calibration)",
    )
    p.add_argument(
        "--objective",
        choices=("least_squares", "minimax"),
        help="sum of squared / worst relative residual (default: the spec's shipped)",
    )
    p.add_argument(
        "--bound",
        action="store_true",
        help="both objectives over the wider box of the spec's bound_parameters",
    )
    p.add_argument("--starts", type=_at_least(1), default=4, help="starting points per fit")
    p.add_argument("--out", help="write the fits as JSON")
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("reproduce", help="regenerate the paper's simulation results and a report")
    _add_config_argument(p)
    p.add_argument("--n", type=_grid_steps, default=33, help="grid steps per axis (default 33)")
    p.add_argument("--draws", type=_at_least(2), default=500, help="C_D sensitivity draws")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=cmd_reproduce, extras=("analysis",))

    p = sub.add_parser("train", help="train PPO from an RL Zoo hyperparameter file")
    p.add_argument(
        "--config",
        required=True,
        type=_config_file,
        help="a path or a shipped name, e.g. ppo_peak_velocity (frogswim configs)",
    )
    p.add_argument("--timesteps", type=_at_least(1), help="override the config's n_timesteps")
    p.add_argument("--seed", type=_at_least(0), help="override the config's seed (default 0)")
    again = p.add_mutually_exclusive_group()
    again.add_argument(
        "--resume", action="store_true", help="continue the run in --out from its newest checkpoint"
    )
    again.add_argument("--overwrite", action="store_true", help="replace the run in --out")
    p.add_argument("--out", required=True, help="run directory")
    p.set_defaults(func=cmd_train, extras=("agents",))

    p = sub.add_parser("evaluate", help="learned stroke vs grid optimum vs live frogs")
    p.add_argument("run_dir", help="a training run directory")
    p.add_argument("--json", action="store_true", help="print the evaluation as JSON")
    p.set_defaults(func=cmd_evaluate, extras=("agents",))

    p = sub.add_parser("configs", help="list the shipped configs, or print one")
    p.add_argument("name", nargs="?", help="print this shipped config (to copy and edit)")
    p.add_argument(
        "--keys",
        action="store_true",
        help="every config key with its default, allowed values and meaning",
    )
    p.add_argument(
        "--fields",
        action="store_true",
        help="every result field (per stroke and per sample) with its unit",
    )
    p.set_defaults(func=cmd_configs)

    p = sub.add_parser("biology", help="which objective explains the live frogs' strokes")
    _add_config_argument(p)
    p.add_argument(
        "--grid",
        type=_grid_steps,
        nargs=3,
        default=[33, 33, 21],
        metavar=("NT", "NR", "NP"),
        help="grid steps of trans, rot, phase",
    )
    p.add_argument("--replicates", type=_at_least(1), default=2000, help="bootstrap replicates")
    p.add_argument("--seed", type=int, default=0, help="bootstrap (and PPO) seed")
    p.add_argument(
        "--ppo",
        action="store_true",
        help="also train PPO on a subset of the objectives (needs .[agents]; minutes)",
    )
    p.add_argument(
        "--ppo-timesteps", type=_at_least(1), help="override the PPO config's n_timesteps"
    )
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=cmd_biology)

    p = sub.add_parser("sensitivity", help="elasticities of performance to every parameter (torch)")
    _add_config_argument(p)
    p.add_argument("--stroke", help="one of the paper's strokes (default: all four)")
    p.add_argument("--trans", type=float, help="or a stroke: peak foot translational velocity, m/s")
    p.add_argument("--rot", type=float, help="peak foot rotational velocity, rad/s")
    p.add_argument("--phase", type=float, default=0.0, help="rotation lag, fraction of the stroke")
    p.add_argument(
        "--draws", type=int, default=500, help="C_D Monte-Carlo draws of the check (0: none)"
    )
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.add_argument("--out", help="write sensitivity.json and sensitivity.png here")
    p.set_defaults(func=cmd_sensitivity, extras=("agents",))

    p = sub.add_parser("optimize", help="gradient-ascent optimal stroke vs the grid (torch)")
    _add_config_argument(p)
    p.add_argument(
        "--reward", required=True, help="peak_velocity, glide_velocity, efficiency or distance"
    )
    p.add_argument(
        "--fixed-phase", type=float, help="hold the phase (default: free in [-0.5, 0.5])"
    )
    p.add_argument("--starts", type=_at_least(1), default=8, help="batched starting strokes")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=cmd_optimize, extras=("agents",))

    p = sub.add_parser("warmup", help="compile every kernel into the cache (once per install)")
    p.set_defaults(func=cmd_warmup)

    p = sub.add_parser(
        "experiment", help="a grid of training runs on Ray Tune (needs .[experiments])"
    )
    p.add_argument(
        "--config",
        required=True,
        help="experiment file: a path or a shipped name (seeds, morphology)",
    )
    p.add_argument("--out", required=True, help="experiment directory (re-run to resume)")
    p.add_argument(
        "--address", help="Ray cluster to join (default: $RAY_ADDRESS, else a local Ray)"
    )
    p.add_argument("--num-cpus", type=_at_least(1), help="CPUs of the local Ray (default: all)")
    p.set_defaults(func=cmd_experiment, extras=("agents", "experiments"))
    return parser


def _grid_steps(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid grid size {text!r}") from None
    if n < 2:
        raise argparse.ArgumentTypeError(f"must be >= 2 (got {n})")
    return n


def _at_least(low: int):
    """An argparse type: an integer >= `low`."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer (got {text!r})") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low} (got {value})")
        return value

    return parse


def _config_file(text: str) -> str:
    """An argparse type: a YAML file, or the name of a shipped config (`frogswim configs`)."""
    if not text:
        raise argparse.ArgumentTypeError("must name a file or a shipped config (got '')")
    path = config_path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(
            f"cannot read config file {text!r}: no such file, nor a "
            f"shipped config of that name (frogswim configs)"
        )
    return str(path)


def _error(message: str) -> int:
    print("frogswim: error: " + " ".join(str(message).split()), file=sys.stderr)
    return EXIT_USAGE


def _stopped(exc: BaseException) -> int:
    """The one line and exit code of a Ctrl-C (130) or a SIGTERM (143)."""
    if isinstance(exc, KeyboardInterrupt):
        print("frogswim: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    print("frogswim: terminated", file=sys.stderr)
    return EXIT_TERMINATED


def _signal_behind(exc: BaseException | None) -> BaseException | None:
    """The KeyboardInterrupt or Terminated that `exc` was raised from, if any (pybind11
    modules, such as matplotlib's contourpy, turn one raised during their import into an
    ImportError)."""
    while exc is not None:
        if isinstance(exc, (KeyboardInterrupt, Terminated)):
            return exc
        exc = exc.__cause__ or exc.__context__
    return None


def main(argv: list[str] | None = None) -> int:
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if in_main_thread else None
    try:
        args = build_parser().parse_args(argv)
        extra = missing_extra(getattr(args, "extras", ()))
        if extra:
            return _error(
                f"frogswim {args.command} needs the {extra} extra: pip install 'frog_env[{extra}]'"
            )
        args.func(args)
    except (KeyboardInterrupt, Terminated) as exc:
        return _stopped(exc)
    except ModuleNotFoundError as exc:
        extra = extra_of((exc.name or "").partition(".")[0])
        hint = f"pip install 'frog_env[{extra}]'" if extra else "install it"
        return _error(f"{exc.name} is not installed ({hint})")
    except ImportError as exc:  # a signal during a C extension's import comes wrapped in one
        signal_exc = _signal_behind(exc)
        if signal_exc is None:
            raise
        return _stopped(signal_exc)
    except (UsageError, ConfigError, ValueError) as exc:
        return _error(str(exc))
    except OSError as exc:
        return _error(f"{exc.filename}: {exc.strerror}" if exc.filename else str(exc))
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)
    return 0


if __name__ == "__main__":
    sys.exit(main())
