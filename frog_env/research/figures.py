"""Figures in the style of Richards (2008): performance-space maps (Fig. 7-8) and stroke
time series (Fig. 5-6). Headless (matplotlib's Agg backend); each function writes a PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_path

MAPS = {  # sweep column -> (title, as % of the map maximum?)
    "peak_velocity": ("Peak stroke velocity", True),
    "glide_velocity": ("Glide velocity", True),
    "com_work": ("COM work", True),
    "joint_work": ("Total joint work", True),
    "efficiency": ("Efficiency (COM work / joint work)", False),
    "deceleration_pct": ("Percentage deceleration", False),
}


def _figure(width=6.0, height=4.5):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=120)
    FigureCanvasAgg(fig)
    return fig


def _grid(table, phase):
    keep = table["phase"] == phase
    rot = np.unique(table["peak_rotational_velocity"][keep])
    trans = np.unique(table["peak_translational_velocity"][keep])
    return keep, trans, rot


def performance_map(
    table, column: str, path: str | Path, phase: float = 0.0, points=None, note: str = ""
) -> None:
    """Heat map of one sweep column over W_r (x) and V_t (y) with contour lines; `points`
    are extra strokes to mark: a list of (rot, trans, label, marker); `note` is added to
    the title (e.g. the work reading)."""
    title, as_percent = MAPS.get(column, (column, False))
    keep, trans, rot = _grid(table, phase)
    z = np.asarray(table[column])[keep].reshape(len(trans), len(rot))
    unit = "% of map maximum"
    if as_percent:
        z = 100.0 * z / np.max(z)
    elif column == "efficiency":
        z, unit = 100.0 * z, "%"
    else:
        unit = "%"
    fig = _figure()
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(rot, trans, z, shading="auto", cmap="viridis")
    contours = ax.contour(rot, trans, z, levels=8, colors="white", linewidths=0.7)
    ax.clabel(contours, fmt="%.0f", fontsize=7)
    fig.colorbar(mesh, ax=ax, label=unit)
    for r, t, label, marker in points or []:
        ax.plot(r, t, marker, ms=8, mec="black", label=label)
    if points:
        ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("peak foot rotational velocity W_r (rad/s)")
    ax.set_ylabel("peak foot translational velocity V_t (m/s)")
    ax.set_title(f"{title}, phase {phase:g}{note}", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def stroke_series(res, index: int, title: str, path: str | Path) -> None:
    """Velocity, total / translational / rotational thrust, drag / added-mass thrust."""
    t = 1000 * res.t
    fig = _figure(6.0, 7.0)
    ax_v, ax_tr, ax_da = fig.subplots(3, 1, sharex=True)
    ax_v.plot(t, res.velocity[index], color="black")
    ax_v.set_ylabel("body velocity (m/s)")
    ax_v.set_title(title)
    for key, style in (
        ("thrust", "k-"),
        ("thrust_translational", "b--"),
        ("thrust_rotational", "r:"),
    ):
        ax_tr.plot(
            t,
            res[key][index],
            style,
            label=key.replace("thrust_", "") if key != "thrust" else "total",
        )
    for key, style in (("thrust", "k-"), ("thrust_drag", "g--"), ("thrust_added_mass", "m:")):
        ax_da.plot(
            t,
            res[key][index],
            style,
            label=key.replace("thrust_", "") if key != "thrust" else "total",
        )
    for ax in (ax_tr, ax_da):
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_ylabel("thrust (N)")
        ax.legend(fontsize=7)
    ax_da.set_xlabel("time (ms)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
