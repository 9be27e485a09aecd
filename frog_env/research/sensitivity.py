"""Local sensitivities of the stroke's performance to every model parameter, by autograd.

The elasticity of an output y to a parameter p is d ln y / d ln p = (p / y) dy/dp: the
percentage change of y per percent change of p, comparable across parameters of any unit.
One forward pass of the torch twin per set of strokes, one backward pass per output and
stroke, give every parameter's elasticity at once (docs/torch_model.md).

    table = sensitivity_table()          # the paper's four strokes
    table["strokes"]["pure_rotation"]["elasticity"]["glide_velocity"]["foot.length"]
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch

from frog_env.config import Config, load_config
from frog_env.research.sweeps import PAPER_STROKES

from ..torch_model.model import PARAMETERS, load_torch_model

OUTPUTS = ("peak_velocity", "glide_velocity", "distance", "com_work", "joint_work", "efficiency")
# The paper's C_D study (docs/model.md §6): C_D ~ U(1.1, 2.0).
CD_LOW, CD_HIGH = 1.1, 2.0


def paper_stroke_inputs(config: Config) -> dict[str, tuple[float, float, float]]:
    """The Fig. 5/6 strokes (trans m/s, rot rad/s, phase) at this config's maxima."""
    s = config.stroke
    return {
        name: (f_t * s.max_translational_velocity, f_r * s.max_rotational_velocity, 0.0)
        for name, (f_t, f_r) in PAPER_STROKES.items()
    }


def select_strokes(
    config=None,
    stroke: str | None = None,
    trans: float | None = None,
    rot: float | None = None,
    phase: float = 0.0,
):
    """The strokes to study: one paper stroke by name, one given by trans and rot (and
    phase), or, with neither, None (the paper's four)."""
    if stroke is not None and (trans is not None or rot is not None):
        raise ValueError("give a paper stroke by name or a stroke by trans and rot, not both")
    if stroke is not None:
        if stroke not in PAPER_STROKES:
            raise ValueError(f"stroke must be one of {', '.join(PAPER_STROKES)} (got {stroke!r})")
        return {stroke: paper_stroke_inputs(load_config(config))[stroke]}
    if (trans is None) != (rot is None):
        raise ValueError("a stroke needs both trans and rot")
    if trans is None:
        return None
    return {"stroke": (float(trans), float(rot), float(phase))}


def derivatives(model, strokes: Mapping[str, tuple[float, float, float]], outputs=OUTPUTS):
    """(values, gradients): y and dy/dp of each output for each stroke, from rest, for every
    parameter of PARAMETERS; nested dicts stroke -> output -> (parameter ->) float."""
    for key in PARAMETERS:
        model.params[key] = model.params[key].detach().requires_grad_()
    names = list(strokes)
    trans, rot, phase = (
        torch.tensor([strokes[n][i] for n in names], dtype=model.dtype, device=model.device)
        for i in range(3)
    )
    res = model.simulate(trans, rot, phase)
    wrt = [model.params[k] for k in PARAMETERS]
    values, grads = {}, {}
    for i, name in enumerate(names):
        values[name], grads[name] = {}, {}
        for out in outputs:
            g = torch.autograd.grad(res[out][i], wrt, retain_graph=True, allow_unused=True)
            values[name][out] = float(res[out][i].detach())
            grads[name][out] = {
                k: 0.0 if gk is None else float(gk) for k, gk in zip(PARAMETERS, g, strict=True)
            }
    for key in PARAMETERS:
        model.params[key] = model.params[key].detach()
    return values, grads


def elasticity(value: float, slope: float, parameter: float) -> float | None:
    """d ln y / d ln p = (p / y) dy/dp; None where y = 0 (undefined)."""
    if value == 0.0:
        return None
    return parameter * slope / value


def drag_coefficient_check(
    config: Config, draws: int = 500, seed: int = 0, sampled: dict | None = None
) -> dict[str, Any]:
    """The paper's C_D Monte-Carlo study (frog_env.research.sweeps.drag_coefficient_sensitivity: the
    compiled model, C_D ~ U(low, high), by default U(1.1, 2.0)) against its linearisation:
    s.d. of y is about |dy/dC_D| (high - low) / sqrt(12), dy/dC_D by autograd at the range's
    midpoint. `sampled`: the study's result if already run (its draws are then reused)."""
    import frog_env
    from frog_env.research.sweeps import drag_coefficient_sensitivity

    if sampled is None:
        sampled = drag_coefficient_sensitivity(
            frog_env.load_model(config), draws=draws, low=CD_LOW, high=CD_HIGH, seed=seed
        )
    low, high = sampled["_draws"]["low"], sampled["_draws"]["high"]
    mid = 0.5 * (low + high)
    model = load_torch_model(load_config({"foot": {"drag_coefficient": mid}}, base=config))
    strokes = paper_stroke_inputs(config)
    _, grads = derivatives(model, strokes, outputs=("peak_velocity", "impulse_drag"))
    uniform_sd = (high - low) / math.sqrt(12.0)
    out = {}
    for name in strokes:
        out[name] = {}
        for field, key in (("peak_velocity", "peak_velocity"), ("impulse_drag", "drag_impulse")):
            linear = abs(grads[name][field]["foot.drag_coefficient"]) * uniform_sd
            sd = sampled[name][key]["sd"]
            out[name][field] = {
                "linearised_sd": linear,
                "sampled_sd": sd,
                "ratio": linear / sd if sd > 0 else None,
            }
    out["_draws"] = sampled["_draws"]
    return out


def sensitivity_table(
    config: str | Path | Mapping | Config | None = None,
    strokes: Mapping[str, tuple[float, float, float]] | None = None,
    cd_check: bool = True,
    draws: int = 500,
    sampled: dict | None = None,
) -> dict[str, Any]:
    """Elasticities d ln y / d ln p of OUTPUTS for every parameter, per stroke (default: the
    paper's four, from rest), and the C_D check (`sampled`: the result of
    frog_env.research.sweeps.drag_coefficient_sensitivity, if already run); a JSON-ready dict."""
    config = load_config(config)
    strokes = dict(strokes) if strokes is not None else paper_stroke_inputs(config)
    model = load_torch_model(config)
    parameters = {k: float(model.params[k]) for k in PARAMETERS}
    values, grads = derivatives(model, strokes)
    table = {
        "outputs": list(OUTPUTS),
        "parameters": parameters,
        "work_reading": model.work_reading,
        "strokes": {},
    }
    for name, stroke in strokes.items():
        table["strokes"][name] = {
            "stroke": dict(zip(("trans", "rot", "phase"), stroke, strict=True)),
            "values": values[name],
            "derivative": grads[name],  # dy/dp, for the parameters at 0 (elasticity 0)
            "elasticity": {
                out: {
                    k: elasticity(values[name][out], grads[name][out][k], parameters[k])
                    for k in PARAMETERS
                }
                for out in OUTPUTS
            },
        }
    if cd_check:
        table["drag_coefficient_check"] = drag_coefficient_check(
            config, draws=draws, sampled=sampled
        )
    return table


def sensitivity_text(table: dict[str, Any]) -> str:
    """The table as plain text: a block per stroke, parameters down, outputs across."""
    outputs = table["outputs"]
    width = max(len(k) for k in table["parameters"])
    lines = [
        f"Elasticities d ln y / d ln p (docs/torch_model.md; work reading {table['work_reading']})"
    ]
    for name, entry in table["strokes"].items():
        s = entry["stroke"]
        lines += [
            "",
            f"{name}: trans {s['trans']:g} m/s, rot {s['rot']:g} rad/s, phase {s['phase']:g}",
            f"{'parameter':<{width}}  {'value':>10}" + "".join(f"{o:>16}" for o in outputs),
            f"{'(output value)':<{width}}  {'':>10}"
            + "".join(f"{entry['values'][o]:>16.5g}" for o in outputs),
        ]
        for key, value in table["parameters"].items():
            cells = [entry["elasticity"][o][key] for o in outputs]
            lines.append(
                f"{key:<{width}}  {value:>10.4g}"
                + "".join(f"{'n/a':>16}" if c is None else f"{c:>16.4f}" for c in cells)
            )
    check = table.get("drag_coefficient_check")
    if check:
        d = check["_draws"]
        lines += [
            "",
            f"C_D ~ U({d['low']:g}, {d['high']:g}), {d['n']} draws: s.d. sampled by the "
            "compiled model vs linearised |dy/dC_D| (high - low) / sqrt(12)",
        ]
        for name, entry in check.items():
            if name.startswith("_"):
                continue
            for field, c in entry.items():
                ratio = "n/a" if c["ratio"] is None else f"{c['ratio']:.3f}"
                lines.append(
                    f"  {name:<18} {field:<14} sampled {c['sampled_sd']:.4g}  "
                    f"linearised {c['linearised_sd']:.4g}  ratio {ratio}"
                )
    return "\n".join(lines)


def sensitivity_figure(table: dict[str, Any], path: str | Path) -> None:
    """Horizontal bars: one panel per output, the parameters down, a bar per stroke."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from frog_env.io import atomic_path

    outputs, keys = table["outputs"], list(table["parameters"])
    strokes = list(table["strokes"])
    fig, axes = plt.subplots(
        1, len(outputs), figsize=(3.0 * len(outputs), 0.3 * len(keys) + 1.5), sharey=True
    )
    y = np.arange(len(keys))
    height = 0.8 / len(strokes)
    for ax, out in zip(axes, outputs, strict=True):
        for j, name in enumerate(strokes):
            e = [table["strokes"][name]["elasticity"][out][k] for k in keys]
            ax.barh(
                y + (j - (len(strokes) - 1) / 2) * height,
                [np.nan if v is None else v for v in e],
                height,
                label=name,
            )
        ax.axvline(0.0, color="k", lw=0.5)
        ax.set_title(out, fontsize=9)
        ax.set_xlabel("d ln y / d ln p", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_yticks(y, keys)
    axes[0].invert_yaxis()
    axes[-1].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


def sensitivity_markdown(table: dict[str, Any], digits: int = 3) -> str:
    """The table as Markdown for a report: per stroke, a row per parameter that moves some
    output (parameters with every elasticity below 10^-digits left out, and named)."""
    outputs = table["outputs"]
    lines = [
        f"Elasticities d ln y / d ln p (torch twin, work reading `{table['work_reading']}`; "
        "`frogswim sensitivity`)."
    ]
    for name, entry in table["strokes"].items():
        s = entry["stroke"]
        lines += [
            "",
            f"**{name}** (trans {s['trans']:g} m/s, rot {s['rot']:g} rad/s, phase {s['phase']:g})",
            "",
            "| parameter | value | " + " | ".join(outputs) + " |",
            "| --- | --- | " + " | ".join("---" for _ in outputs) + " |",
        ]
        quiet = []
        for key, value in table["parameters"].items():
            cells = [entry["elasticity"][o][key] for o in outputs]
            if all(c is None or abs(c) < 10.0**-digits for c in cells):
                quiet.append(key)
                continue
            lines.append(
                f"| {key} | {value:.4g} | "
                + " | ".join("n/a" if c is None else f"{c:.{digits}f}" for c in cells)
                + " |"
            )
        if quiet:
            lines += ["", f"Below 10^-{digits} on every output: {', '.join(quiet)}."]
    check = table.get("drag_coefficient_check")
    if check:
        d = check["_draws"]
        lines += [
            "",
            f"C_D ~ U({d['low']:g}, {d['high']:g}), {d['n']} draws (compiled model): "
            "sampled s.d. vs the linearised |dy/dC_D| (high - low) / sqrt(12).",
            "",
            "| stroke | output | sampled s.d. | linearised | ratio |",
            "| --- | --- | --- | --- | --- |",
        ]
        for name, entry in check.items():
            if not name.startswith("_"):
                lines += [
                    f"| {name} | {field} | {c['sampled_sd']:.4g} | {c['linearised_sd']:.4g} | "
                    f"{'n/a' if c['ratio'] is None else format(c['ratio'], '.3f')} |"
                    for field, c in entry.items()
                ]
    return "\n".join(lines)
