"""The `frogswim biology` figures, drawn from its record (`biology.json`) alone: part 1's
(inverse optimal control) where it was run, and part 2's (the single-objective scan)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_path

AXES = ("trans", "rot", "phase")
AXIS_LABELS = {
    "trans": "peak foot translational velocity (m/s)",
    "rot": "peak foot rotational velocity (rad/s)",
    "phase": "rotation lag (fraction of the stroke)",
}
PARAMETER_LABELS = {
    "cost_weight": "cost weight lambda (m/s per reference joint work)",
    "power_cap": "power cap (fraction of the reference peak joint power)",
}
FROG = {"color": "orange", "mec": "black"}


def _words(label: str) -> str:
    """An objective's label (`biology.label`) in words, its parameter with its unit."""
    words = label.replace("_", " ")
    words = words.replace("(lambda ", "(lambda = ").replace("(cap ", "(cap = ")
    if "(lambda" in words:
        return words[:-1] + " m/s per reference joint work)"
    if "(cap" in words:
        return words[:-1] + " of the reference peak joint power)"
    return words


def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def _frog_ellipses(ax, frogs: list[dict]) -> None:
    from matplotlib.patches import Ellipse

    for k, f in enumerate(frogs):
        m, s = f["mean"], f["sd"]
        ax.add_patch(
            Ellipse((m["rot"], m["trans"]), 2 * s["rot"], 2 * s["trans"], fill=False, ec="orange")
        )
        label = "frogs' mean strokes (1 s.d. ellipses)" if k == 0 else None
        ax.plot(m["rot"], m["trans"], "o", ms=4, label=label, **FROG)


def _shown(scan: dict) -> list[dict]:
    return [x for x in scan["instances"] if x["label"] in scan["maps"]]


def objective_maps(scan: dict, path: Path) -> None:
    shown, ref = _shown(scan), scan["reference"]["stroke"]
    fig = _figure(16, 4.2 * ((len(shown) + 3) // 4))
    for k, x in enumerate(shown):
        ax = fig.add_subplot((len(shown) + 3) // 4, 4, k + 1)
        best = np.array(scan["maps"][x["label"]])
        top = x["optimum"]["value"]
        z = 100 * best / top if top > 0 else best
        trans = np.linspace(0, ref["trans"], best.shape[0])
        rot = np.linspace(0, ref["rot"], best.shape[1])
        mesh = ax.pcolormesh(rot, trans, np.clip(z, 0, None), shading="auto", cmap="viridis")
        ax.contour(rot, trans, z, levels=[50, 80, 90, 95], colors="white", linewidths=0.6)
        fig.colorbar(mesh, ax=ax, label="% of the optimum (best phase)")
        _frog_ellipses(ax, scan["frogs"])
        o = x["optimum"]
        ax.plot(o["rot"], o["trans"], "*", color="red", mec="black", ms=12, label="optimum")
        ax.set_title(
            f"{_words(x['label'])}\noptimum lag {o['phase']:+.2f} of the stroke", fontsize=8
        )
        ax.set_xlabel(AXIS_LABELS["rot"], fontsize=8)
        ax.set_ylabel(AXIS_LABELS["trans"], fontsize=8)
        if k == 0:
            ax.legend(fontsize=7, loc="lower right")
    _save(fig, path)


def _family(scan: dict, name: str):
    rows = [x for x in scan["instances"] if x["objective"] == name and x["parameter"] > 0]
    return rows, np.array([x["parameter"] for x in rows])


def optimum_path(scan: dict, path: Path) -> None:
    fig = _figure(12, 8)
    names = list(scan["families"])
    for col, name in enumerate(names):
        rows, params = _family(scan, name)
        for row, axis in enumerate(AXES):
            ax = fig.add_subplot(3, len(names), row * len(names) + col + 1)
            for k, f in enumerate(scan["frogs"]):
                m, s = f["mean"][axis], f["sd"][axis]
                ax.axhspan(m - s, m + s, color="orange", alpha=0.08)
                ax.axhline(
                    m, color="orange", lw=0.8, label="frogs' means ± 1 s.d." if k == 0 else None
                )
            ax.plot(params, [x["optimum"][axis] for x in rows], "k.-", label="optimum")
            ax.set_xscale("log")
            ax.set_ylabel(AXIS_LABELS[axis], fontsize=7)
            if row == 0:
                ax.set_title(_words(name), fontsize=9)
                if col == 0:
                    ax.legend(fontsize=7)
            if row == 2:
                ax.set_xlabel(PARAMETER_LABELS[scan["families"][name]["parameter"]], fontsize=8)
    _save(fig, path)


def distance_curves(scan: dict, path: Path) -> None:
    fig = _figure(12, 3.8)
    names = list(scan["families"])
    for col, name in enumerate(names):
        rows, params = _family(scan, name)
        fam = scan["families"][name]
        family = [x for x in scan["instances"] if x["objective"] == name]
        keep = [k for k, x in enumerate(family) if x["parameter"] > 0]
        lo, hi = (np.array(b)[keep] for b in fam["band_ci95"])
        ax = fig.add_subplot(1, len(names), col + 1)
        ax.fill_between(params, lo, hi, color="grey", alpha=0.3, label="95 % bootstrap band")
        ax.plot(params, [x["mean_distance"] for x in rows], "k.-", label="mean over frogs")
        ax.axhline(1.0, color="red", ls="--", lw=0.8, label="1 s.d.")
        ax.set_xscale("log")
        ax.set_xlabel(PARAMETER_LABELS[fam["parameter"]], fontsize=8)
        ax.set_ylabel("Mahalanobis distance (s.d.)")
        ax.set_title(_words(name), fontsize=9)
        ax.legend(fontsize=7)
    _save(fig, path)


def phase_figure(scan: dict, path: Path) -> None:
    shown = _shown(scan)
    fig = _figure(10, 4.5)
    ax = fig.add_subplot()
    for k, f in enumerate(scan["frogs"]):
        m, s = f["mean"]["phase"], f["sd"]["phase"]
        label = "frogs' lags (mean ± s.d.)" if k == 0 else None
        ax.errorbar(-1 + 0.1 * k, m, yerr=s, fmt="o", capsize=2, label=label, **FROG)
        ax.plot(
            np.arange(len(shown)) + 0.1 * k,
            [x["frogs"][k]["best_phase_at_own_amplitudes"] for x in shown],
            "s",
            ms=4,
            label=f"frog {f['frog']}: best lag at its own amplitudes",
        )
    ax.plot(
        np.arange(len(shown)),
        [x["optimum"]["phase"] for x in shown],
        "r*",
        ms=10,
        label="lag of the optimum",
    )
    ax.set_xticks(
        np.arange(-1, len(shown)),
        ["frogs"] + [_words(x["label"]) for x in shown],
        rotation=30,
        ha="right",
        fontsize=7,
    )
    ax.set_xlabel("objective")
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_ylabel(AXIS_LABELS["phase"])
    ax.legend(fontsize=7)
    _save(fig, path)


def ioc_distances(r: dict, path: Path) -> None:
    frogs = [row["frog"] for row in r["lofo"]["rows"]]
    bars = {
        "fitted on all four frogs": r["fit"]["distances"],
        "held out (fitted on the other three)": [x["held_out_distance"] for x in r["lofo"]["rows"]],
        "best single objective, held out": [
            x["single"]["held_out_distance"] for x in r["lofo"]["rows"]
        ],
        "ceiling (fitted to the frog alone)": [c["distance"] for c in r["ceiling"]],
    }
    fig = _figure(8, 4)
    ax = fig.add_subplot()
    x = np.arange(len(frogs))
    for k, (label, values) in enumerate(bars.items()):
        ax.bar(x + (k - 1.5) * 0.2, values, 0.2, label=label)
    ax.axhline(1.0, color="red", ls="--", lw=0.8, label="1 s.d.")
    ax.set_xticks(x, [f"frog {f}" for f in frogs])
    ax.set_xlabel("live frog")
    ax.set_ylabel("Mahalanobis distance from the optimum (s.d.)")
    ax.legend(fontsize=7)
    _save(fig, path)


def ioc_weights(r: dict, path: Path) -> None:
    names = list(r["fit"]["weights"])
    boot = r["bootstrap"]["weights"]
    x = np.arange(len(names))
    fig = _figure(10, 4.5)
    ax = fig.add_subplot()
    lo = [boot[n]["band"][0] for n in names]
    hi = [boot[n]["band"][1] for n in names]
    ax.bar(
        x,
        np.subtract(hi, lo),
        0.6,
        bottom=lo,
        color="lightgrey",
        label="weights consistent with the bootstrap (95 %)",
    )
    for k, n in enumerate(names):
        c = boot[n]["centre_band"]
        ax.plot(
            [k, k],
            c,
            color="black",
            lw=3,
            label="replicates' region centres (95 %)" if k == 0 else None,
        )
    ax.plot(x, [r["fit"]["weights"][n] for n in names], "r*", ms=10, label="fitted weights")
    ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    ax.set_xlabel("feature")
    ax.set_ylabel("weight (fraction of the simplex, 1)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    _save(fig, path)


def ioc_start_speed(r: dict, path: Path) -> None:
    rows = r["start_speeds"]["rows"]
    v0 = [row["v0"] for row in rows]
    fig = _figure(8, 4)
    ax = fig.add_subplot()
    for key, label, style in (
        ("fit", "fitted on all four (mean)", "k.-"),
        ("held_out_distances", "held out (mean)", "b.-"),
        ("single_held_out_distances", "best single feature, held out (mean)", "g.-"),
        ("ceilings", "ceiling (mean)", "m.-"),
    ):
        values = [np.mean(row["fit"]["distances"] if key == "fit" else row[key]) for row in rows]
        ax.plot(v0, values, style, label=label)
    for k, c in enumerate(r["start_speeds"]["cyclic"]):
        ax.axvline(c, color="orange", lw=0.6, label="frogs' cyclic starts" if k == 0 else None)
    ax.axhline(1.0, color="red", ls="--", lw=0.8, label="1 s.d.")
    ax.set_xlabel("start speed v0 (m/s)")
    ax.set_ylabel("Mahalanobis distance (s.d.)")
    ax.legend(fontsize=7)
    _save(fig, path)


def ioc_prediction(r: dict, path: Path) -> None:
    fig = _figure(10, 3.5)
    for k, axis in enumerate(AXES):
        ax = fig.add_subplot(1, 3, k + 1)
        for j, p in enumerate(r["prediction"].values()):
            first = j == 0
            ax.vlines(
                j,
                *p["band"][axis],
                color="grey",
                lw=4,
                label="95 % bootstrap band" if first else None,
            )
            ax.plot(j, p["shift"][axis], "ko", label="under the fitted weights" if first else None)
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_xticks(
            range(len(r["prediction"])),
            [p["label"].replace(" ", "\n", 1) for p in r["prediction"].values()],
        )
        ax.set_xlim(-0.5, len(r["prediction"]) - 0.5)
        if k == 0:
            ax.legend(fontsize=7)
        ax.set_xlabel("change of the body")
        ax.set_ylabel(f"change of the {AXIS_LABELS[axis]}", fontsize=7)
    _save(fig, path)


DRAW = {
    "ioc_distances.png": ("ioc", ioc_distances),
    "ioc_weights.png": ("ioc", ioc_weights),
    "ioc_start_speed.png": ("ioc", ioc_start_speed),
    "ioc_prediction.png": ("ioc", ioc_prediction),
    "objective_maps.png": ("scan", objective_maps),
    "optimum_path.png": ("scan", optimum_path),
    "distance.png": ("scan", distance_curves),
    "phase.png": ("scan", phase_figure),
}


def write_figures(r: dict, out_dir: Path, names) -> None:
    """Each figure of `names` (`biology_report.figure_names`) into `out_dir`."""
    for name in names:
        part, draw = DRAW[name]
        draw(r[part], Path(out_dir) / name)
