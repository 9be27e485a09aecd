"""The report of a `frogswim codesign` record (docs/codesign.md), made from the record
alone: `codesign.md` and the map of the best reward over the foot's shape.

    write_report(codesign.codesign(model, "peak_velocity"), "runs/codesign")
    # codesign.json, codesign.md, codesign_map.png
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import objectives
from ..io import atomic_path, write_json, write_text
from .codesign import NEAR


def _design_row(name: str, d: dict) -> str:
    s = d["stroke"]
    return (
        f"| {name} | {d['length_mm']:.1f} | {d['base_half_width_mm']:.2f} | "
        f"{d['tip_half_width_mm']:.2f} | {d['area_cm2']:.2f} | {d['base_share']:.3f} | "
        f"{s['trans']:.3f}, {s['rot']:.1f}, {s['phase']:+.3f} | {d['tip_speed']:.2f} | "
        f"{d['reward']:.5g} |"
    )


def codesign_markdown(r: dict) -> str:
    """The report of a `codesign` record, made from the record alone."""
    parameter = "" if r["parameter"] is None else f" (parameter {r['parameter']:g})"
    own, best = r["calibrated"], r["optimum"]
    ratio = r["calibrated_over_optimum"]
    lines = [
        f"# Co-design of foot and stroke: {r['reward']}{parameter}, constraint {r['constraint']}",
        "",
        f"Constraint: {r['constraint_text']}. Foot box (mm): "
        + ", ".join(
            f"{k.split('.')[1]} {lo:g}-{hi:g}" for k, (lo, hi) in r["foot_bounds_mm"].items()
        )
        + f"; share of the width at the ankle {r['base_share_range'][0]:g}-"
        f"{r['base_share_range'][1]:g}. Strokes from rest, trans 0-{r['stroke_box']['high'][0]:g} "
        f"m/s, rot 0-{r['stroke_box']['high'][1]:g} rad/s, phase "
        f"{r['stroke_box']['low'][2]:g}..{r['stroke_box']['high'][2]:g}; grid "
        f"{'x'.join(map(str, r['shape_grid']))} shapes x {'x'.join(map(str, r['stroke_grid']))} "
        f"strokes ({r['evaluations']['grid']} strokes), a pattern search of each design's best "
        f"stroke ({r['evaluations']['climb']}), then Nelder-Mead over shape and stroke "
        f"({r['evaluations']['polish']}); {r['seconds']:.1f} s.",
        "",
        "| foot | length mm | a mm | b mm | area cm^2 | a / (a + b) | stroke (trans m/s, rot "
        "rad/s, phase) | tip speed c W_r, m/s | reward |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        _design_row("calibrated *Xenopus*, its best stroke", own),
        _design_row("co-designed", best),
        "",
        f"- The calibrated foot at its best stroke reaches {ratio:.4f} of the co-designed optimum"
        f" ({'within' if ratio >= NEAR else 'outside'} the {NEAR:g} band of the map).",
        f"- Its length is {r['length_ratio']:.3f} x the co-designed foot's, its area "
        f"{r['area_ratio']:.3f} x, its share of the width at the ankle {own['base_share']:.3f} "
        f"against {best['base_share']:.3f}.",
        f"- The grid's best cell reached {r['grid_optimum_reward']:.5g}; the polish "
        f"{best['reward']:.5g}.",
        "",
        "`codesign_map.png`: the best reward over strokes at each foot shape, the calibrated foot "
        "and the optimum marked, the designs within "
        f"{NEAR:g} of the optimum outlined.",
        "",
    ]
    return "\n".join(lines)


def reward_map(r: dict, path: str | Path) -> None:
    """The map of the record's best reward over the foot's shape, with units."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    m = r["map"]
    x, y = np.array(m["x"]["values"]), np.array(m["y"]["values"])
    z = np.array([[np.nan if v is None else v for v in row] for row in m["reward"]]).T
    fig = Figure(figsize=(6.4, 4.8), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(x, y, z, shading="auto", cmap="viridis")
    label = f"best over strokes: {objectives.objective_label(r['reward'])}"
    fig.colorbar(mesh, ax=ax, label=label)
    level = NEAR * r["optimum"]["reward"]
    if np.nanmin(z) < level < np.nanmax(z):
        ax.contour(x, y, z, levels=[level], colors="white", linewidths=1.0)
    key = m["y"]["name"]
    for d, marker, label in (
        (r["calibrated"], "o", "calibrated Xenopus"),
        (r["optimum"], "*", "co-designed"),
    ):
        ax.plot(d["length_mm"], d[key], marker, color="red", markersize=10, label=label)
    ax.set_xlabel(m["x"]["label"])
    ax.set_ylabel(m["y"]["label"])
    ax.set_title(
        f"{r['reward']}, {r['constraint']} (white: within {NEAR:g} of the optimum)", fontsize=9
    )
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def write_report(record: dict, out: str | Path) -> None:
    """`codesign.json` (the record), `codesign.md` and `codesign_map.png` in `out`."""
    out = Path(out)
    write_json(out / "codesign.json", record)
    write_text(out / "codesign.md", codesign_markdown(record))
    reward_map(record, out / "codesign_map.png")
