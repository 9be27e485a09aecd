"""Evaluate a training run: the learned stroke against the exhaustive-grid optimum and the
strokes of live frogs, under the run's own reward (docs/model.md §8).

    frogswim evaluate RUN_DIR [--json]

Writes `RUN_DIR/evaluation.json`, `evaluation.md` and `strokes_map.png` (learned, optimal and
live-frog strokes on the performance-space map of the reward).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

from frog_env.env.rewards import reward_label
from frog_env.io import atomic_path, write_json, write_text
from frog_env.research.frogs import live_frogs

from .policies import grid_search, rollout_return
from .run_config import ENV_ID
from .run_folder import load_saved_model, saved_config

FROG_DRAWS = 200  # strokes drawn per frog from its mean +- s.d.


def load_agent(run: Path, algo: str):
    """The run's trained policy, with SB3's `predict`: PPO's model.zip or APG's model.pt."""
    if algo == "apg":
        from .apg import load_policy

        return load_policy(run / "model.pt")[0]
    return load_saved_model(run / "model.zip")


def reward_optima(env_kwargs: dict, grid=(33, 33, 21)) -> dict:
    """What a run of these env arguments is set beside: the grid optimum (`optimum`) and the
    gradient optimum (`gradient_optimum`). Runs that share a reward and config share these
    (`frogswim experiment` computes them once)."""
    env = gym.make(ENV_ID, **env_kwargs)
    return {
        "optimum": grid_search(env, *grid),
        "gradient_optimum": gradient_optimum_stroke(env.unwrapped),
    }


def evaluate(run_dir: str | Path, grid=(33, 33, 21), seed: int = 0, optima=None) -> dict:
    """Evaluate the run in `run_dir`, against `optima` (`reward_optima` of its env
    arguments, computed here if not given)."""
    run = Path(run_dir)
    if not any((run / name).exists() for name in ("model.zip", "model.pt")):
        raise FileNotFoundError(f"{run / 'model.zip'} not found: is {run} a finished training run?")
    config = saved_config(run)
    env_kwargs = config.get("env_kwargs", {})
    env = gym.make(ENV_ID, **env_kwargs)
    task = env.unwrapped
    agent = load_agent(run, config["algo"])

    learned_return, learned_strokes = rollout_return(env, agent, seed=seed)
    optima = reward_optima(env_kwargs, grid) if optima is None else optima
    optimum = optima["optimum"]
    stroke = task.model.config.stroke
    max_trans, max_rot = stroke.max_translational_velocity, stroke.max_rotational_velocity
    rng = np.random.default_rng(seed)
    frogs = []
    for frog in live_frogs():
        mean_return = float(task.episode_returns(frog.trans_mean, frog.rot_mean, frog.phase_mean))
        draws = task.episode_returns(*frog.sample(rng, FROG_DRAWS, max_trans, max_rot))
        frogs.append(
            {
                "frog": frog.frog,
                "trans": frog.trans_mean,
                "rot": frog.rot_mean,
                "phase": frog.phase_mean,
                "reward": mean_return,
                "ratio": mean_return / optimum["reward"] if optimum["reward"] else None,
                "draws": {
                    "n": FROG_DRAWS,
                    "mean": float(draws.mean()),
                    "sd": float(draws.std(ddof=1)),
                    "min": float(draws.min()),
                    "max": float(draws.max()),
                },
            }
        )
    first = learned_strokes[0]
    result = {
        "run": str(run),
        "algo": config["algo"],
        "reward": task.options.reward,
        "env_kwargs": env_kwargs,
        "strokes_per_episode": task.strokes_per_episode,
        "learned": {
            "trans": first[0],
            "rot": first[1],
            "phase": first[2],
            "reward": learned_return,
            "strokes": [
                dict(zip(("trans", "rot", "phase"), s, strict=True)) for s in learned_strokes
            ],
        },
        "optimum": optimum,
        "optimum_search": {"grid": list(grid), "constant_stroke": True},
        "ratio": learned_return / optimum["reward"] if optimum["reward"] else None,
        "frogs": frogs,
    }
    if "gradient_optimum" in optima:
        result["gradient_optimum"] = optima["gradient_optimum"]
    if result["strokes_per_episode"] > 1:
        # The grid optimum is the best constant stroke; a policy may do better by reacting to
        # its speed (for negative rewards "better" is a ratio below 1: report the gain).
        result["gain_over_best_constant"] = learned_return - optimum["reward"]
    write_json(run / "evaluation.json", result)
    write_text(run / "evaluation.md", evaluation_markdown(result))
    strokes_map(task, result, run / "strokes_map.png")
    return result


def gradient_optimum_stroke(task) -> dict:
    """The best constant stroke (and glide) of the run's episode by Newton steps on the
    compiled model (frog_env.research.optimize.episode_optimum), unconfined to the grid."""
    from frog_env.research.optimize import episode_optimum

    found = episode_optimum(task)
    return {
        **found["stroke"],
        "reward": found["reward"],
        "evaluations": found["evaluations"],
        "seconds": found["seconds"],
    }


def strokes_map(task, result: dict, path: Path) -> None:
    """The reward of one constant-stroke episode over trans x rot (at the learned stroke's
    phase), with the learned, optimal and live-frog strokes marked."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    stroke = task.model.config.stroke
    trans, rot = np.meshgrid(
        np.linspace(0, stroke.max_translational_velocity, 33),
        np.linspace(0, stroke.max_rotational_velocity, 33),
        indexing="ij",
    )
    z = task.episode_returns(trans, rot, result["learned"]["phase"])
    fig = Figure(figsize=(6.0, 4.5), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(rot[0], trans[:, 0], z, shading="auto", cmap="viridis")
    ax.contour(rot[0], trans[:, 0], z, levels=8, colors="white", linewidths=0.6)
    fig.colorbar(mesh, ax=ax, label=f"episode return: {reward_label(result['reward'])}")
    for frog in result["frogs"]:
        ax.plot(frog["rot"], frog["trans"], "o", color="orange", mec="black", ms=7)
        ax.annotate(
            f"frog {frog['frog']}",
            (frog["rot"], frog["trans"]),
            fontsize=7,
            xytext=(4, 4),
            textcoords="offset points",
        )
    ax.plot(
        result["optimum"]["rot"],
        result["optimum"]["trans"],
        "*",
        color="red",
        mec="black",
        ms=14,
        label=f"grid optimum (phase {result['optimum']['phase']:+.2f})",
    )
    learned = result["learned"]
    ax.plot(
        learned["rot"],
        learned["trans"],
        "P",
        color="cyan",
        mec="black",
        ms=11,
        label=f"learned (phase {learned['phase']:+.2f})",
    )
    ax.plot([], [], "o", color="orange", mec="black", label="live frogs (mean stroke)")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_xlabel("peak foot rotational velocity W_r (rad/s)")
    ax.set_ylabel("peak foot translational velocity V_t (m/s)")
    ax.set_title(f"Learned, optimal and biological strokes: {result['reward']}")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def evaluation_markdown(r: dict) -> str:
    lines = [
        f"# Evaluation of `{r['run']}` (reward `{r['reward']}`)",
        "",
        f"Produced by `frogswim evaluate {r['run']}`. Strokes in physical units; phase = rotation "
        "lag as a fraction of the stroke.",
        "",
        "| stroke | trans (m/s) | rot (rad/s) | phase | return | / optimum |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    opt = r["optimum"]["reward"]

    def row(name, s, ret):
        ratio = f"{ret / opt:.3f}" if opt else "-"
        return (
            f"| {name} | {s['trans']:.3f} | {s['rot']:.2f} | {s['phase']:+.3f} | {ret:.4g} "
            f"| {ratio} |"
        )

    learned = f"learned ({r.get('algo', 'ppo').upper()}, deterministic)"
    lines.append(row(learned, r["learned"], r["learned"]["reward"]))
    lines.append(row("grid optimum (best constant stroke)", r["optimum"], opt))
    if "gradient_optimum" in r:
        g = r["gradient_optimum"]
        lines.append(row("gradient optimum (Newton steps, frogswim optimize)", g, g["reward"]))
    for f in r["frogs"]:
        lines.append(row(f"live frog {f['frog']} (mean stroke)", f, f["reward"]))
    lines += [
        "",
        f"Live-frog strokes drawn from mean +- s.d. ({r['frogs'][0]['draws']['n']} per frog):",
        "",
        "| frog | mean return | s.d. | min | max |",
        "| --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {f['frog']} | {f['draws']['mean']:.4g} | {f['draws']['sd']:.2g} "
        f"| {f['draws']['min']:.4g} | {f['draws']['max']:.4g} |"
        for f in r["frogs"]
    ]
    if "gain_over_best_constant" in r:
        lines += [
            "",
            f"Learned policy minus best constant stroke: {r['gain_over_best_constant']:+.4g} "
            f"(episode of {r['strokes_per_episode']} strokes; positive = the policy is better).",
            "",
            "Strokes of the learned policy through the episode:",
            "",
            "| stroke | trans | rot | phase |",
            "| --- | --- | --- | --- |",
        ]
        lines += [
            f"| {i + 1} | {s['trans']:.3f} | {s['rot']:.2f} | {s['phase']:+.3f} |"
            for i, s in enumerate(r["learned"]["strokes"])
        ]
    lines += ["", "Figure: `strokes_map.png`.", ""]
    return "\n".join(lines)
