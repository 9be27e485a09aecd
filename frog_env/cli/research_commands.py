"""The work of `frogswim`'s research commands (calibrate, validate, reproduce, sensitivity,
optimize, codesign, biology), as `frog_env.cli.commands` does the others': `cmd_<name>(args)`
runs it from its parsed arguments, importing what it needs when it runs."""

from __future__ import annotations

import functools
from pathlib import Path

from .. import io, progress
from ..model import load_model
from .checks import UsageError, argument_text, output_file, output_folder

GRID = (33, 33, 21)  # the exhaustive grid of trans x rot x phase that optimize compares with


def cmd_calibrate(args) -> None:
    from ..research import calibration, crossval
    from ..research.calibration_report import calibration_text, cross_validation_text
    from ..research.calibration_spec import read_spec

    output_file(args.out)
    if (args.cross_validate or args.row_bounds) and not args.out:
        raise UsageError("--cross-validate and --row-bounds need --out FILE.json for the record")
    spec = read_spec(args.spec)
    model = load_model(args.config)
    if args.row_bounds:
        from ..research import calibration_limits, calibration_report, validation

        rows = validation.table(model)["rows"]
        off = [r["id"] for r in rows if r["verdict"] == "off"]
        kept = [r["id"] for r in rows if r["verdict"] == "reproduced"]
        bounds = calibration_limits.row_bounds(model, spec, off, kept)
        bounds["_command"] = "frogswim calibrate --row-bounds" + argument_text(args)
        io.write_json(args.out, bounds)
        for row, b in bounds.items():
            if not row.startswith("_"):
                held = b["with_the_reproduced_rows"]
                print(
                    f"{row}: alone {b['error']:.3f} ({b['closest_reading']}); with the "
                    f"reproduced rows kept {held['error']:.3f} ({held['reading']})"
                )
        print(calibration_report.most_rows_at_once(bounds, len(off) + len(kept), off))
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
        record["command"] = "frogswim calibrate --cross-validate" + argument_text(args)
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


def cmd_validate(args) -> None:
    from ..research import validation
    from ..research.validation_report import validation_markdown, validation_text

    if args.out:
        output_folder(args.out)
    record = validation.validate(load_model(args.config), config=args.config)
    if args.out:
        io.write_json(Path(args.out) / "validation.json", record)
        io.write_text(Path(args.out) / "validation.md", validation_markdown(record))
    print(io.json_text(record) if args.json else validation_text(record))


def cmd_reproduce(args) -> None:
    from ..research.reproduce import reproduce
    from ..research.validation_report import counts_sentence

    output_folder(args.out)
    report = reproduce(
        load_model(args.config), args.out, n=args.n, draws=args.draws, config=args.config
    )
    print(
        f"wrote {args.out}/report.md, report.json, sweep.csv and figures in "
        f"{report['seconds']:.1f} s; {counts_sentence(report['validation']['counts'])}"
    )


def cmd_sensitivity(args) -> None:
    progress.note("sensitivity: the torch twin's derivatives of every output ...")
    from ..research import sensitivity

    output_folder(args.out)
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
    from ..research import codesign, codesign_report

    output_folder(args.out)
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
    codesign_report.write_report(record, args.out)
    print(
        f"wrote {Path(args.out) / 'codesign.md'}, codesign.json and codesign_map.png in "
        f"{record['seconds']:.1f} s. The calibrated foot at its best stroke reaches "
        f"{record['calibrated_over_optimum']:.3f} of the co-designed optimum; its length is "
        f"{record['length_ratio']:.3f} x the optimum's."
    )


def cmd_biology(args) -> None:
    from ..research.biology import write_report

    output_folder(args.out)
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
