"""The argument parser of `frogswim`: one sub-command each, checked before it runs."""

from __future__ import annotations

import argparse

from ..config import config_path
from . import commands, research_commands
from .checks import UsageError


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


class _CommandParser(_Parser):
    """A sub-command's parser: every command takes --quiet (frog_env.progress)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.add_argument(
            "-q", "--quiet", action="store_true", help="no progress bars or stage lines on stderr"
        )


def _add_config_argument(p, help="YAML file merged over configs/xenopus.yaml") -> None:
    p.add_argument("--config", type=_config_file, help=help + "; a path or a shipped name")


def _add_stroke_arguments(p) -> None:
    _add_config_argument(p)
    p.add_argument(
        "--trans",
        type=_not_negative("trans", "the foot moves aft"),
        required=True,
        help="peak foot translational velocity, m/s",
    )
    p.add_argument(
        "--rot",
        type=_not_negative("rot", "the foot turns one way, through broadside"),
        required=True,
        help="peak foot rotational velocity, rad/s",
    )
    p.add_argument("--phase", type=float, default=0.0, help="rotation lag, fraction of the stroke")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="frogswim", description="Anuran swimming model of Richards (2008).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_CommandParser)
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
    p.set_defaults(func=commands.cmd_stroke)

    p = sub.add_parser("animate", help="top view of the frog through one stroke, as a GIF")
    _add_stroke_arguments(p)
    p.add_argument("--frames", type=_at_least(2), default=24, help="frames through the stroke")
    p.add_argument("--out", required=True, help="output GIF file")
    p.set_defaults(func=commands.cmd_animate)

    p = sub.add_parser("sweep", help="the paper's performance space: sweep.csv and maps")
    _add_config_argument(p)
    p.add_argument("--n", type=_grid_steps, default=33, help="grid steps per axis (default 33)")
    p.add_argument("--phase", type=float, nargs="+", default=[0.0], help="rotation lag(s)")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=commands.cmd_sweep)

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
        help="sum of squared / worst residual (default: the spec's shipped)",
    )
    p.add_argument(
        "--targets",
        choices=("paper", "all"),
        help="the seven targets of docs/model.md §7, or every number the paper prints (a fit, "
        "not a prediction; default: the spec's shipped)",
    )
    p.add_argument(
        "--bound",
        action="store_true",
        help="both objectives over the wider box of the spec's bound_parameters",
    )
    p.add_argument(
        "--cross-validate",
        action="store_true",
        help="leave-one-row-out cross-validation of every objective, reading and target set "
        "(tens of minutes); writes its record to --out",
    )
    p.add_argument(
        "--row-bounds",
        action="store_true",
        help="the closest each row the configuration leaves off can come, over the bound's "
        "box under each reading (minutes); writes its record to --out",
    )
    p.add_argument("--starts", type=_at_least(1), default=4, help="starting points per fit")
    p.add_argument(
        "--samples", type=_at_least(1), default=4096, help="Sobol points of each minimax fit"
    )
    p.add_argument("--workers", type=_at_least(1), default=1, help="processes of --cross-validate")
    p.add_argument("--out", help="write the fits (or the cross-validation) as JSON")
    p.set_defaults(func=research_commands.cmd_calibrate)

    p = sub.add_parser(
        "validate", help="every number the paper prints beside the model, with a verdict"
    )
    _add_config_argument(p)
    p.add_argument("--json", action="store_true", help="print the record as JSON")
    p.add_argument("--out", help="write validation.md and validation.json here")
    p.set_defaults(func=research_commands.cmd_validate)

    p = sub.add_parser("reproduce", help="regenerate the paper's simulation results and a report")
    _add_config_argument(p)
    p.add_argument("--n", type=_grid_steps, default=33, help="grid steps per axis (default 33)")
    p.add_argument("--draws", type=_at_least(2), default=500, help="C_D sensitivity draws")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=research_commands.cmd_reproduce, extras=("analysis",))

    p = sub.add_parser("train", help="train PPO (or APG) from an RL Zoo hyperparameter file")
    p.add_argument(
        "--config",
        required=True,
        type=_config_file,
        help="a path or a shipped name, e.g. ppo_peak_velocity or apg_sprint (frogswim configs)",
    )
    p.add_argument(
        "--algo",
        choices=("ppo", "apg"),
        help="the algorithm the config must train (its frogswim.algo; default: the config's)",
    )
    p.add_argument("--timesteps", type=_at_least(1), help="override the config's n_timesteps")
    p.add_argument("--seed", type=_at_least(0), help="override the config's seed (default 0)")
    again = p.add_mutually_exclusive_group()
    again.add_argument(
        "--resume", action="store_true", help="continue the run in --out from its newest checkpoint"
    )
    again.add_argument("--overwrite", action="store_true", help="replace the run in --out")
    p.add_argument("--out", required=True, help="run directory")
    p.set_defaults(func=commands.cmd_train, extras=("agents",))

    p = sub.add_parser("evaluate", help="learned stroke vs grid optimum vs live frogs")
    p.add_argument("run_dir", help="a training run directory")
    p.add_argument("--json", action="store_true", help="print the evaluation as JSON")
    p.set_defaults(func=commands.cmd_evaluate, extras=("agents",))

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
    p.set_defaults(func=commands.cmd_configs)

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
    p.add_argument(
        "--ioc",
        action="store_true",
        help="also fit a composite objective to the frogs (inverse optimal control; minutes)",
    )
    p.add_argument(
        "--ioc-replicates",
        type=_at_least(1),
        default=2000,
        help="bootstrap replicates of the fitted weights",
    )
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=research_commands.cmd_biology)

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
    p.set_defaults(func=research_commands.cmd_sensitivity, extras=("agents",))

    p = sub.add_parser("optimize", help="the optimal stroke by Newton steps vs the exhaustive grid")
    _add_config_argument(p)
    p.add_argument(
        "--reward", required=True, help="any reward of FrogSwim-v0 (one stroke from rest)"
    )
    p.add_argument(
        "--fixed-phase", type=float, help="hold the phase (default: free in [-0.5, 0.5])"
    )
    p.add_argument(
        "--starts", type=_at_least(1), default=8, help="starts: the best local maxima of a grid"
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=research_commands.cmd_optimize)

    _add_codesign_parser(sub)

    p = sub.add_parser("warmup", help="compile every kernel into the cache (once per install)")
    p.set_defaults(func=commands.cmd_warmup)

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
    p.add_argument(
        "--dashboard", action="store_true", help="start the local Ray's dashboard, on 127.0.0.1"
    )
    p.set_defaults(func=commands.cmd_experiment, extras=("agents", "experiments"))
    return parser


def _add_codesign_parser(sub) -> None:
    p = sub.add_parser(
        "codesign", help="the foot's shape and the stroke optimised together (docs/codesign.md)"
    )
    _add_config_argument(p)
    p.add_argument("--reward", required=True, help="an objective of frog_env.objectives")
    p.add_argument(
        "--constraint",
        default="foot_area",
        help="foot_area (the calibrated foot's area; default) or foot_mass (its mass; area free)",
    )
    p.add_argument(
        "--parameter",
        type=float,
        help="cost weight lambda (cost_*), or power cap as a fraction of the reference "
        "stroke's peak joint power (power_limited_peak_velocity)",
    )
    p.add_argument(
        "--stroke-grid",
        type=_grid_steps,
        nargs=3,
        metavar=("NT", "NR", "NP"),
        help="grid steps of trans, rot, phase (default 9 9 9)",
    )
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(func=research_commands.cmd_codesign)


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


def _not_negative(name: str, reason: str):
    """An argparse type: a number >= 0, else an error saying why it must be."""

    def parse(text: str) -> float:
        value = float(text)  # a ValueError: argparse's "invalid float value"
        if value < 0:
            raise argparse.ArgumentTypeError(f"{name} must be >= 0 ({reason}; got {text})")
        return value

    parse.__name__ = "float"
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
