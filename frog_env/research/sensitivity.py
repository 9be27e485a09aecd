"""Local sensitivities of the stroke's performance to every model parameter, by autograd.

The elasticity of an output y to a parameter p is d ln y / d ln p = (p / y) dy/dp: the
percentage change of y per percent change of p, comparable across parameters of any unit.
Every parameter is given per stroke (`TorchFrogModel.simulate(params=...)`), so one forward
pass of the torch twin over all strokes and one backward pass per output give every
stroke's derivative with respect to every parameter (docs/torch_model.md).

    table = sensitivity_table()          # the paper's four strokes
    table["strokes"]["pure_rotation"]["elasticity"]["glide_velocity"]["foot.length"]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch

from frog_env.config import Config, load_config
from frog_env.research.sweeps import PAPER_STROKES

from ..torch_model.model import PARAMETERS, load_torch_model

OUTPUTS = ("peak_velocity", "glide_velocity", "distance", "com_work", "joint_work", "efficiency")
CD_OUTPUTS = ("peak_velocity", "impulse_drag")  # what the C_D check compares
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


def stroke_derivatives(model, trans, rot, phase, params=None, outputs=OUTPUTS):
    """(values, gradients) of `outputs` for n strokes from rest, every parameter of
    PARAMETERS given per stroke (`params` over the model's own): values (outputs, n) and
    gradients (outputs, parameters, n), dy_i/dp_i of each stroke i, from one forward pass
    and one backward pass per output."""
    n = len(trans)
    given = {k: torch.as_tensor(v, dtype=model.dtype) for k, v in (params or {}).items()}
    per_stroke = {
        key: given.get(key, model.params[key].detach()).expand(n).clone().requires_grad_()
        for key in PARAMETERS
    }
    res = model.simulate(
        *(torch.as_tensor(x, dtype=model.dtype) for x in (trans, rot, phase)), params=per_stroke
    )
    values = torch.stack([res[out] for out in outputs])
    wrt = list(per_stroke.values())
    grads = []
    for j in range(len(outputs)):  # one backward pass per output, all strokes at once
        g = torch.autograd.grad(values[j].sum(), wrt, retain_graph=True, allow_unused=True)
        grads.append(torch.stack([torch.zeros(n) if x is None else x for x in g]))
    return values.detach().numpy(), torch.stack(grads).numpy()


def derivatives(model, strokes: Mapping, outputs=OUTPUTS, params: Mapping | None = None):
    """(values, gradients): y and dy/dp of each output for each stroke, from rest, for every
    parameter of PARAMETERS (`params`: per-stroke values, in the order of `strokes`); nested
    dicts stroke -> output -> (parameter ->) float."""
    names = list(strokes)
    columns = np.array([strokes[name] for name in names]).T
    values, grads = stroke_derivatives(model, *columns, params=params, outputs=outputs)
    return (
        {n: {o: float(values[j, i]) for j, o in enumerate(outputs)} for i, n in enumerate(names)},
        {
            n: {
                o: {k: float(grads[j, m, i]) for m, k in enumerate(PARAMETERS)}
                for j, o in enumerate(outputs)
            }
            for i, n in enumerate(names)
        },
    )


def elasticity(value: float, slope: float, parameter: float) -> float | None:
    """d ln y / d ln p = (p / y) dy/dp; None where y = 0 (undefined)."""
    if value == 0.0:
        return None
    return parameter * slope / value


def drag_coefficient_sampled(config: Config, draws: int = 500, seed: int = 0) -> dict[str, Any]:
    """The paper's C_D Monte-Carlo study through the compiled model
    (frog_env.research.sweeps.drag_coefficient_sensitivity), C_D ~ U(CD_LOW, CD_HIGH)."""
    import frog_env
    from frog_env.research.sweeps import drag_coefficient_sensitivity

    return drag_coefficient_sensitivity(
        frog_env.load_model(config), draws=draws, low=CD_LOW, high=CD_HIGH, seed=seed
    )


def drag_coefficient_check(
    config: Config,
    draws: int = 500,
    seed: int = 0,
    sampled: dict | None = None,
    slopes: Mapping | None = None,
) -> dict[str, Any]:
    """The paper's C_D Monte-Carlo study (`drag_coefficient_sampled`, or `sampled`, its
    result if already run) against its linearisation: s.d. of y is about
    |dy/dC_D| (high - low) / sqrt(12), dy/dC_D by autograd at the range's midpoint
    (`slopes`: stroke -> output -> dy/dC_D there, if already computed)."""
    if sampled is None:
        sampled = drag_coefficient_sampled(config, draws, seed)
    low, high = sampled["_draws"]["low"], sampled["_draws"]["high"]
    strokes = paper_stroke_inputs(config)
    if slopes is None:
        mid = 0.5 * (low + high)
        model = load_torch_model(load_config({"foot": {"drag_coefficient": mid}}, base=config))
        _, grads = derivatives(model, strokes, outputs=CD_OUTPUTS)
        slopes = {
            name: {out: grads[name][out]["foot.drag_coefficient"] for out in CD_OUTPUTS}
            for name in strokes
        }
    uniform_sd = (high - low) / math.sqrt(12.0)
    out = {}
    for name in strokes:
        out[name] = {}
        for field, key in zip(CD_OUTPUTS, ("peak_velocity", "drag_impulse"), strict=True):
            linear = abs(slopes[name][field]) * uniform_sd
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
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Elasticities d ln y / d ln p of OUTPUTS for every parameter, per stroke (default: the
    paper's four, from rest), and the C_D check (`sampled`: the result of
    `drag_coefficient_sampled`, if already run); a JSON-ready dict. The table's strokes and
    the check's (the paper's four at the midpoint of the C_D range) are differentiated
    together, in one forward pass of the twin and a backward pass per output.
    `progress(stage)` is called as each stage starts."""
    config = load_config(config)
    strokes = dict(strokes) if strokes is not None else paper_stroke_inputs(config)
    model = load_torch_model(config)
    parameters = {k: float(model.params[k]) for k in PARAMETERS}
    say = progress or (lambda stage: None)
    combined = {("table", name): stroke for name, stroke in strokes.items()}
    drag_coefficients = [parameters["foot.drag_coefficient"]] * len(strokes)
    if cd_check:
        say(f"C_D study: {draws} draws x 4 strokes through the compiled model")
        if sampled is None:
            sampled = drag_coefficient_sampled(config, draws)
        mid = 0.5 * (sampled["_draws"]["low"] + sampled["_draws"]["high"])
        paper = paper_stroke_inputs(config)
        combined.update({("check", name): stroke for name, stroke in paper.items()})
        drag_coefficients += [mid] * len(paper)
    say(f"derivatives: {len(combined)} strokes, {len(PARAMETERS)} parameters (torch twin)")
    values, grads = derivatives(
        model,
        combined,
        outputs=OUTPUTS + CD_OUTPUTS[1:],
        params={"foot.drag_coefficient": drag_coefficients},
    )
    table = {
        "outputs": list(OUTPUTS),
        "parameters": parameters,
        "work_reading": model.work_reading,
        "strokes": {},
    }
    for name, stroke in strokes.items():
        value = {out: values["table", name][out] for out in OUTPUTS}
        grad = {out: grads["table", name][out] for out in OUTPUTS}
        table["strokes"][name] = {
            "stroke": dict(zip(("trans", "rot", "phase"), stroke, strict=True)),
            "values": value,
            "derivative": grad,  # dy/dp, for the parameters at 0 (elasticity 0)
            "elasticity": {
                out: {k: elasticity(value[out], grad[out][k], parameters[k]) for k in PARAMETERS}
                for out in OUTPUTS
            },
        }
    if cd_check:
        slopes = {
            name: {out: grads["check", name][out]["foot.drag_coefficient"] for out in CD_OUTPUTS}
            for name in paper
        }
        table["drag_coefficient_check"] = drag_coefficient_check(
            config, sampled=sampled, slopes=slopes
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
    from frog_env.research.figures import MAPS, STROKE_TITLES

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
                label=STROKE_TITLES.get(name, name),
            )
        ax.axvline(0.0, color="k", lw=0.5)
        ax.set_title(MAPS.get(out, (out.replace("_", " ").capitalize(),))[0], fontsize=9)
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
