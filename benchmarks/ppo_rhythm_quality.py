"""The multi-stroke quality bar, measured in one process (docs/biology.md).

PPO with configs/ppo_rhythm.yaml (5 strokes from rest, each action also sets the glide before
the next stroke; reward distance_per_time, so an episode's return is its D / T), for seeds
0, 1, 2, against the grid baseline: the best constant stroke with the best constant glide
(the env's own `episode_returns` over trans x rot x phase x glide, the optimum polished by
Nelder-Mead). Target: learned / baseline >= 0.98 for 3 of 3 seeds; a ratio above 1 is a
rhythm that beats every constant one. Reports the learned rhythm (strokes and glides) and
each stroke's Mahalanobis distance from the live frogs, and writes the speed over time of
the learned rhythm against the best constant one.

    python benchmarks/ppo_rhythm_quality.py [--seeds 0 1 2] [--timesteps N] [--out runs/rhythm]
"""

import argparse
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from scipy.optimize import minimize

from frog_env.agents.train import ENV_ID, load_run_config, train
from frog_env.io import atomic_path, write_json, write_text
from frog_env.model import glide
from frog_env.research.frogs import live_frogs

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "ppo_rhythm.yaml"
GRID = (17, 17, 11, 11)  # trans, rot, phase, glide
BAR = 0.98


def grid_baseline(task, max_glide: float) -> dict:
    """The best constant (stroke, glide) of the env's episode return: grid, then Nelder-Mead."""
    s = task.model.config.stroke
    high = np.array([s.max_translational_velocity, s.max_rotational_velocity, 0.5, max_glide])
    low = np.array([0.0, 0.0, -0.5, 0.0])
    axes = [np.linspace(lo, hi, n) for lo, hi, n in zip(low, high, GRID, strict=True)]
    points = np.meshgrid(*axes, indexing="ij")
    returns = task.episode_returns(*points)
    i = np.unravel_index(np.argmax(returns), returns.shape)
    start = np.array([p[i] for p in points])
    scale = (high - low) / (np.array(GRID) - 1)

    def loss(u):
        return -float(task.episode_returns(*np.clip(u * scale, low, high)))

    sol = minimize(
        loss,
        start / scale,
        method="Nelder-Mead",
        bounds=list(zip(low / scale, high / scale, strict=True)),
        options={"xatol": 0.01, "fatol": 1e-10, "maxfev": 600},
    )
    best = np.clip(sol.x * scale, low, high) if -sol.fun > returns[i] else start
    return {
        "trans": float(best[0]),
        "rot": float(best[1]),
        "phase": float(best[2]),
        "glide": float(best[3]),
        "return": float(task.episode_returns(*best)),
        "grid": list(GRID),
        "grid_return": float(returns[i]),
    }


def rollout(env, policy) -> tuple[float, list[dict]]:
    """One deterministic episode: its return and each stroke with the glide after it."""
    obs, _ = env.reset(seed=0)
    total, strokes, done = 0.0, [], False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        strokes.append(
            {
                "trans": info["trans"],
                "rot": info["rot"],
                "phase": info["phase"],
                "v0": info["v0"],
                "glide": info["glide_duration"],
            }
        )
        done = terminated or truncated
    return total, strokes


def speed_over_time(model, strokes: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """Body speed through the strokes and glides of an episode (time s, speed m/s)."""
    times, speeds, clock, speed = [], [], 0.0, 0.0
    for s in strokes:
        res = model.simulate(s["trans"], s["rot"], s["phase"], speed)
        times.append(clock + res.t)
        speeds.append(res.velocity)
        clock, speed = clock + res.t[-1], float(res.velocity[-1])
        if s["glide"] > 0:
            t = np.linspace(0.0, s["glide"], 50)
            times.append(clock + t)
            speeds.append(np.array([glide(speed, dt, model.params)[0] for dt in t]))
            clock, speed = clock + s["glide"], float(speeds[-1][-1])
    return np.concatenate(times), np.concatenate(speeds)


def figure(model, learned: dict, baseline: dict, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    constant = [dict(baseline, v0=0.0) for _ in learned["strokes"]]
    constant[-1] = dict(constant[-1], glide=0.0)
    for label, strokes, style in (
        (f"learned (seed {learned['seed']})", learned["strokes"], "b-"),
        ("best constant stroke and glide", constant, "k--"),
    ):
        t, v = speed_over_time(model, strokes)
        ax.plot(t, v, style, label=label)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("body speed (m/s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)


def rhythm_quality(seeds, out: Path, timesteps: int | None = None) -> dict:
    """PPO on configs/ppo_rhythm.yaml for `seeds` against the grid baseline; writes
    rhythm_quality.json, rhythm_quality.md and rhythm_speed.png into `out`."""
    env_kwargs = load_run_config(CONFIG).get("env_kwargs", {})
    env = gym.make(ENV_ID, **env_kwargs)
    task = env.unwrapped
    start = time.perf_counter()
    baseline = grid_baseline(task, env_kwargs["max_glide"])
    frogs = live_frogs()
    runs = []
    for seed in seeds:
        agent = train(CONFIG, out / f"seed{seed}", timesteps=timesteps, seed=seed, progress=False)
        learned_return, strokes = rollout(env, agent)
        for s in strokes:
            s["frog_distances"] = [
                float(f.distances([s["trans"], s["rot"], s["phase"]])) for f in frogs
            ]
        runs.append(
            {
                "seed": seed,
                "timesteps": int(agent.num_timesteps),
                "return": learned_return,
                "ratio": learned_return / baseline["return"],
                "strokes": strokes,
            }
        )
    best = max(runs, key=lambda r: r["return"])
    figure(task.model, best, baseline, out / "rhythm_speed.png")
    passed = sum(r["ratio"] >= BAR for r in runs)
    result = {
        "command": "python benchmarks/ppo_rhythm_quality.py --seeds "
        + " ".join(map(str, seeds))
        + (f" --timesteps {timesteps}" if timesteps else "")
        + f" --out {out}",
        "env_kwargs": env_kwargs,
        "baseline": baseline,
        "runs": runs,
        "bar": BAR,
        "passed": passed,
        "seconds": time.perf_counter() - start,
    }
    write_json(out / "rhythm_quality.json", result)
    lines = [
        "# Stroke-and-glide rhythm: PPO against the best constant rhythm",
        "",
        f"`{result['command']}` ({result['seconds']:.0f} s). Reward distance_per_time over "
        f"{env_kwargs['strokes']} strokes from rest (return = D / T, m/s).",
        "",
        f"Grid baseline (best constant stroke and glide): trans {baseline['trans']:.3f} m/s, "
        f"rot {baseline['rot']:.2f} rad/s, phase {baseline['phase']:+.3f}, glide "
        f"{baseline['glide']:.3f} s: D / T = {baseline['return']:.4f} m/s.",
        "",
        "| seed | timesteps | D / T (m/s) | / baseline | strokes (trans, rot, phase; glide s) "
        "| mean distance from the frogs |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in runs:
        rhythm = "; ".join(
            f"({s['trans']:.2f}, {s['rot']:.1f}, {s['phase']:+.2f}; {s['glide']:.2f})"
            for s in r["strokes"]
        )
        d = np.mean([np.mean(s["frog_distances"]) for s in r["strokes"]])
        lines.append(
            f"| {r['seed']} | {r['timesteps']} | {r['return']:.4f} | {r['ratio']:.3f} "
            f"| {rhythm} | {d:.2f} |"
        )
    lines += [
        "",
        f"Bar: learned / baseline >= {BAR} for {passed} of {len(runs)} seeds. Figure: "
        "`rhythm_speed.png`.",
        "",
    ]
    write_text(out / "rhythm_quality.md", "\n".join(lines))
    result["markdown"] = "\n".join(lines)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--timesteps", type=int, help="override the config's n_timesteps")
    parser.add_argument("--out", default="runs/rhythm")
    args = parser.parse_args()
    print(rhythm_quality(args.seeds, Path(args.out), args.timesteps)["markdown"])


if __name__ == "__main__":
    main()
