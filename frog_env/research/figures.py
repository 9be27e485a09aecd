"""Figures in the style of Richards (2008): performance-space maps (Fig. 7-8) and stroke
time series (Fig. 5-6), drawn from plain arrays (a sweep table, or the record of
`frogswim reproduce`). Headless (matplotlib's Agg backend); each function writes a PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_path

MAPS = {  # column -> (title, colour bar: % of the map's maximum, or the value in %)
    "peak_velocity": ("Peak stroke velocity", True),
    "glide_velocity": ("Glide velocity", True),
    "com_work": ("COM work", True),
    "joint_work": ("Total joint work", True),
    "efficiency": ("Efficiency (COM work / joint work)", True),  # as in the paper's Fig. 8C
    "deceleration_pct": ("Percentage deceleration", False),
}
STROKE_TITLES = {  # the paper's Fig. 5 and 6 strokes (sweeps.PAPER_STROKES), in words
    "pure_rotation": "pure rotation",
    "half_both": "50 % of both maxima",
    "pure_translation": "pure translation",
    "both_maximal": "both maximal",
}
RATIOS = ("deceleration_pct", "efficiency")  # 0 / 0 at the stroke without foot motion
# Fig. 5's colours: translational red, rotational blue; drag-based blue, added mass red.
THRUST_PANELS = (
    (
        ("thrust", "total", "black", "-"),
        ("thrust_translational", "translational", "tab:red", "--"),
        ("thrust_rotational", "rotational", "tab:blue", ":"),
    ),
    (
        ("thrust", "total", "black", "-"),
        ("thrust_drag", "drag-based", "tab:blue", "--"),
        ("thrust_added_mass", "added mass", "tab:red", ":"),
    ),
)
X_LABEL = "peak foot rotational velocity W_r (rad/s)"
Y_LABEL = "peak foot translational velocity V_t (m/s)"


def _figure(width=6.0, height=4.5):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=120)
    FigureCanvasAgg(fig)
    return fig


def performance_map(
    trans, rot, z, column: str, path: str | Path, title_note: str = "", points=None
) -> None:
    """Heat map with contour lines of one quantity z (len(trans), len(rot)) over W_r (x) and
    V_t (y). Peak and glide velocity, the work maps and efficiency are drawn as % of the
    map's maximum, deceleration as its value; the ratios (deceleration, efficiency) are
    masked at the stroke without foot motion (V_t = W_r = 0), where they are 0 / 0.
    `points`: extra strokes to mark, a list of (rot, trans, label, marker)."""
    title, as_percent = MAPS.get(column, (column.replace("_", " "), False))
    z = np.ma.masked_invalid(np.asarray(z, dtype=float))
    if column in RATIOS:
        z[0, 0] = np.ma.masked
    unit = "% of the map's maximum" if as_percent else "%"
    if as_percent:
        z = 100.0 * z / np.max(z)
    fig = _figure()
    ax = fig.add_subplot()
    ax.set_facecolor("0.85")  # what is masked shows grey
    mesh = ax.pcolormesh(rot, trans, z, shading="auto", cmap="viridis")
    contours = ax.contour(rot, trans, z, levels=8, colors="white", linewidths=0.7)
    ax.clabel(contours, fmt="%.0f", fontsize=7)
    fig.colorbar(mesh, ax=ax, label=unit)
    for r, t, label, marker in points or []:
        ax.plot(r, t, marker, ms=8, mec="black", label=label)
    if points:
        ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(Y_LABEL)
    ax.set_title(f"{title}{title_note}", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def sweep_map(table, column: str, path: str | Path, phase: float = 0.0) -> None:
    """`performance_map` of one phase of a sweep table (frog_env.research.sweeps.sweep)."""
    keep = table["phase"] == phase
    trans = np.unique(table["peak_translational_velocity"][keep])
    rot = np.unique(table["peak_rotational_velocity"][keep])
    z = np.asarray(table[column])[keep].reshape(len(trans), len(rot))
    performance_map(
        trans, rot, z, column, path, title_note=f", rotation lag {phase:g} of the stroke"
    )


def stroke_series(series: dict, title: str, path: str | Path) -> None:
    """One stroke's body velocity, then its thrust split translational / rotational, then
    drag-based / added mass (the paper's Fig. 5), from arrays keyed by `SERIES_FIELDS`
    names and `t` (s)."""
    t = 1000 * np.asarray(series["t"])
    fig = _figure(6.0, 7.0)
    ax_v, *thrust_axes = fig.subplots(3, 1, sharex=True)
    ax_v.plot(t, series["velocity"], color="black", label="body")
    ax_v.set_ylabel("body velocity (m/s)")
    ax_v.set_title(title)
    for ax, panel in zip(thrust_axes, THRUST_PANELS, strict=True):
        for key, label, colour, style in panel:
            ax.plot(t, series[key], linestyle=style, color=colour, label=label)
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_ylabel("thrust of both feet (N)")
        ax.legend(fontsize=7)
    thrust_axes[-1].set_xlabel("time in the power stroke (ms)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
