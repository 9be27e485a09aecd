"""`frogswim`: the command line of frog_env.

    frogswim stroke --trans 0.8 --rot 60 [--phase 0.2] [--v0 0] [--json] [--series s.csv]
    frogswim animate --trans 0.8 --rot 60 [--phase 0.2] --out stroke.gif

Bad arguments print one line, ``frogswim: error: ...``, and exit with code 2.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys

import numpy as np

from .config import ConfigError
from .model import SUMMARY_FIELDS, load_model

EXIT_USAGE = 2
SERIES_COLUMNS = ("t", "velocity", "thrust", "thrust_drag", "thrust_added_mass",
                  "thrust_translational", "thrust_rotational", "foot_translational_velocity",
                  "foot_rotational_velocity", "foot_angle")
IMPULSE_PARTS = ("total", "translational", "rotational", "drag", "added_mass")


class UsageError(Exception):
    """A bad command-line argument; reported in one line with exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def stroke_json(summary: dict) -> dict:
    """One stroke's summaries as `frogswim stroke --json` prints them."""
    out = dict(summary)
    out["impulse"] = {part: summary[f"impulse_{part}"] for part in IMPULSE_PARTS}
    if "joint_work" in summary:
        out["joint_work_by_joint"] = {j: summary[f"joint_work_{j}"] for j in ("hip", "knee", "ankle")}
    return out


def write_series(path: str, res) -> None:
    columns = [res.t] + [res[name] for name in SERIES_COLUMNS[1:]]
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(SERIES_COLUMNS)
        writer.writerows(np.column_stack(columns).tolist())


def _table(summary: dict) -> str:
    inputs = (("trans", "m/s", "peak foot translational velocity"),
              ("rot", "rad/s", "peak foot rotational velocity"),
              ("phase", "1", "rotation lag, fraction of the stroke"),
              ("v0", "m/s", "initial body velocity"))
    rows = list(inputs) + [(k, u, d) for k, (u, d) in SUMMARY_FIELDS.items() if k in summary]
    width = max(len(k) for k, _, _ in rows)
    return "\n".join(f"{k:<{width}}  {summary[k]:>12.6g}  {u:<6} {d}" for k, u, d in rows)


def cmd_stroke(args) -> None:
    model = load_model(args.config)
    res = model.simulate(args.trans, args.rot, args.phase, args.v0, series=bool(args.series),
                         work=not args.no_work)
    summary = res.summary()
    if args.series:
        write_series(args.series, res)
    if args.json:
        print(json.dumps(stroke_json(summary), indent=2))
    else:
        print(_table(summary))


def cmd_animate(args) -> None:
    from .rendering import save_animation, stroke_frames

    if args.frames < 2:
        raise UsageError(f"--frames must be >= 2 (got {args.frames})")
    model = load_model(args.config)
    model.simulate(args.trans, args.rot, args.phase)  # validates the stroke (and its reach)
    save_animation(stroke_frames(model, args.trans, args.rot, args.phase, args.frames), args.out)
    print(f"wrote {args.out} ({args.frames} frames)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="frogswim", description="Anuran swimming model of Richards (2008).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("stroke", help="simulate one power stroke and print its summaries")
    p.add_argument("--config", help="YAML file merged over configs/xenopus.yaml")
    p.add_argument("--trans", type=float, required=True, help="peak foot translational velocity, m/s")
    p.add_argument("--rot", type=float, required=True, help="peak foot rotational velocity, rad/s")
    p.add_argument("--phase", type=float, default=0.0, help="rotation lag, fraction of the stroke")
    p.add_argument("--v0", type=float, default=0.0, help="initial body velocity, m/s")
    p.add_argument("--no-work", action="store_true",
                   help="skip the leg's inverse dynamics (joint work, efficiency)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--series", metavar="FILE.csv", help="write the time series to a CSV file")
    p.set_defaults(func=cmd_stroke)

    p = sub.add_parser("animate", help="top view of the frog through one stroke, as a GIF")
    p.add_argument("--config", help="YAML file merged over configs/xenopus.yaml")
    p.add_argument("--trans", type=float, required=True, help="peak foot translational velocity, m/s")
    p.add_argument("--rot", type=float, required=True, help="peak foot rotational velocity, rad/s")
    p.add_argument("--phase", type=float, default=0.0, help="rotation lag, fraction of the stroke")
    p.add_argument("--frames", type=int, default=24, help="frames through the stroke")
    p.add_argument("--out", required=True, help="output GIF file")
    p.set_defaults(func=cmd_animate)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        args.func(args)
    except (UsageError, ConfigError, ValueError) as exc:
        print(f"frogswim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"frogswim: error: {exc.filename}: {exc.strerror}", file=sys.stderr)
        return EXIT_USAGE
    return 0


if __name__ == "__main__":
    sys.exit(main())
