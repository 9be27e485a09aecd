"""What `frogswim experiment` writes at the end (docs/scaling.md): `results.csv`, one row a
trial, and `summary.md` with `summary.png`, the mean +- s.d. over seeds of every other grid
cell, from Tune's results alone."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from frog_env.io import atomic_path, write_text

SEED = "seed"
SAMPLE = "sample"  # the repeat of a grid cell, when `samples` > 1


def trial_name(params: dict[str, Any]) -> str:
    """A trial's folder name, from its grid values: `env_kwargs.reward=glide_velocity,seed=1`."""
    return ",".join(f"{key}={value}" for key, value in sorted(params.items()))


# results.csv, after the grid's keys; status is finished, failed (with its error) or
# unfinished (interrupted: the next run of the command continues it).
RESULT_COLUMNS = (
    "status",
    "learned_trans",
    "learned_rot",
    "learned_phase",
    "return",
    "optimum_return",
    "optimum_trans",
    "optimum_rot",
    "optimum_phase",
    "ratio",
    "timesteps",
    "wall_time_s",
    "timesteps_per_s",
    "run_dir",
    "error",
)
# Averaged over seeds in summary.md.
SUMMARY_COLUMNS = (
    "return",
    "ratio",
    "learned_trans",
    "learned_rot",
    "learned_phase",
    "timesteps_per_s",
)


def result_row(experiment, result) -> dict[str, Any]:
    row = {key: result.config[key] for key in experiment.grid}
    metrics = result.metrics or {}
    if result.error is not None:
        lines = str(result.error).strip().splitlines()
        return {**row, "status": "failed", "error": lines[-1] if lines else "error"}
    if "ratio" not in metrics:
        return {**row, "status": "unfinished", "error": ""}
    return {
        **row,
        "status": "finished",
        "error": "",
        **{k: metrics[k] for k in RESULT_COLUMNS if k in metrics},
    }


def write_results_csv(path: Path, experiment, rows: list[dict]) -> None:
    columns = [*experiment.grid, *RESULT_COLUMNS]
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(path, text.getvalue().rstrip("\n"))


def summary_cells(experiment, rows: list[dict]) -> list[dict[str, Any]]:
    """The finished trials grouped by every grid key but the seed (and the sample): per
    cell, its values, the number of seeds and the mean and s.d. of `SUMMARY_COLUMNS`."""
    keys = [k for k in experiment.grid if k not in (SEED, SAMPLE)]
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        if row["status"] == "finished":
            groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    cells = []
    for values, members in groups.items():
        cell = {**dict(zip(keys, values, strict=True)), "n": len(members)}
        for column in SUMMARY_COLUMNS:
            data = [float(m[column]) for m in members]
            mean = sum(data) / len(data)
            sd = (
                math.sqrt(sum((x - mean) ** 2 for x in data) / (len(data) - 1))
                if len(data) > 1
                else math.nan
            )
            cell[column] = (mean, sd)
        cells.append(cell)
    return cells


def write_summary(out: Path, experiment, rows: list[dict]) -> None:
    """summary.md (the table of `summary_cells`, and the failed trials) and summary.png."""
    cells = summary_cells(experiment, rows)
    keys = [k for k in experiment.grid if k not in (SEED, SAMPLE)]
    failed = [row for row in rows if row["status"] == "failed"]
    finished = sum(row["status"] == "finished" for row in rows)
    lines = [
        f"# Experiment `{experiment.source}`",
        "",
        f"Produced by `frogswim experiment --config {experiment.source}`: {len(rows)} "
        f"trials of {experiment.timesteps} timesteps, {finished} finished. "
        "Mean +- s.d. over seeds; `ratio` is the learned stroke's return over the best "
        "constant stroke's (`frogswim evaluate`). One row a trial: `results.csv`.",
        "",
        "| " + " | ".join([*keys, "seeds", *SUMMARY_COLUMNS]) + " |",
        "| " + " | ".join(["---"] * (len(keys) + 1 + len(SUMMARY_COLUMNS))) + " |",
    ]
    for cell in cells:
        stats = [
            f"{m:.4g} +- {s:.2g}" if math.isfinite(s) else f"{m:.4g}"
            for m, s in (cell[c] for c in SUMMARY_COLUMNS)
        ]
        lines.append(
            "| " + " | ".join([*(str(cell[k]) for k in keys), str(cell["n"]), *stats]) + " |"
        )
    if failed:
        lines += ["", "Failed trials:", ""]
        lines += [
            f"- `{trial_name({k: row[k] for k in experiment.grid})}`: {row['error']}"
            for row in failed
        ]
    if cells:
        lines += ["", "![ratio to the grid optimum](summary.png)"]
        _summary_figure(cells, keys, out / "summary.png")
    write_text(out / "summary.md", "\n".join(lines))


def _summary_figure(cells: list[dict], keys: list[str], path: Path) -> None:
    """The ratio to the grid optimum of every cell, mean +- s.d. over seeds."""
    from matplotlib.figure import Figure

    labels = [
        "\n".join(f"{k.rsplit('.', 1)[-1]}={cell[k]}" for k in keys) or "all" for cell in cells
    ]
    means = [cell["ratio"][0] for cell in cells]
    errors = [0.0 if math.isnan(cell["ratio"][1]) else cell["ratio"][1] for cell in cells]
    fig = Figure(figsize=(max(4.0, 1.2 * len(cells)), 3.5), dpi=120)
    ax = fig.add_subplot()
    ax.bar(range(len(cells)), means, yerr=errors, capsize=4, color="tab:blue")
    ax.axhline(1.0, color="black", lw=0.8, ls="--")
    ax.set_xticks(range(len(cells)), labels, fontsize=7)
    ax.set_ylabel("return / grid optimum")
    ax.set_title(
        "Learned stroke against the best constant stroke (mean +- s.d. over seeds)", fontsize=8
    )
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
