"""A training run's folder (docs/runs.md): what it holds, its manifest and its lock.

`meta.json` is the run's manifest: the versions it was trained with, the digest of its
`config.yaml`, the timesteps its `model.zip` holds, and `files`, the names of what the run
(and `frogswim evaluate` of it) writes into the folder. Only what a manifest names is ever
deleted (`--overwrite`), and within `checkpoints/` and `tensorboard/` only the files of the
names SB3 gives them; a folder holding run files without a manifest, or an experiment, is
refused. A damaged file is refused naming it, never replaced by defaults.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import re
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np

from frog_env.config import shown
from frog_env.io import write_json

from .run_config import RUN_DEFAULTS, ZOO_KEYS, RunConfigError, load_run_config

MANIFEST = "meta.json"
CONFIG = "config.yaml"
# What a run folder holds: the files `frogswim train` and `frogswim evaluate` write.
RUN_FILES = (
    CONFIG,
    MANIFEST,
    "checkpoints",
    "tensorboard",
    "evaluations.npz",
    "model.zip",
    "model.pt",  # an APG run's model (frog_env.agents.apg)
    "learning_curve.png",  # frogswim train's plot of evaluations.npz
    "evaluation.json",
    "evaluation.md",
    "strokes_map.png",
)
EXPERIMENT_FILES = ("experiment.yaml", "trials", "tune")  # `frogswim experiment`'s
CHECKPOINT = re.compile(r"\.?ppo_(\d+)_steps\.zip(\..*\.tmp\.zip)?")  # and its temporaries
APG_CHECKPOINT = re.compile(r"\.?apg_(\d+)_steps\.pt(\..*\.tmp\.pt)?")
TENSORBOARD_RUN = re.compile(r"(ppo|apg)_\d+")  # SB3's (or APG's) folder of one `learn`
VERSIONED = ("frog_env", "stable_baselines3", "torch")


def versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    import frog_env

    return {
        "frog_env": frog_env.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "python": platform.python_version(),
    }


def checked_out_dir(out_dir: str | Path) -> Path:
    """`--out` as a run folder: a folder (or none yet), never empty text, `/` or the home."""
    if not str(out_dir).strip():
        raise RunConfigError(f"--out must name a folder (got {str(out_dir)!r})")
    run = Path(out_dir)
    resolved = run.expanduser().resolve()
    if resolved == Path(resolved.anchor) or resolved == Path.home().resolve():
        raise RunConfigError(f"--out {run} is {resolved}: give a folder of its own for the run")
    if run.exists() and not run.is_dir():
        raise RunConfigError(f"--out {run} is a file; give a directory")
    return run


@contextlib.contextmanager
def run_lock(run: Path):
    """An exclusive lock on the run folder while the block runs (a second `frogswim train`
    into it is refused); the folder is made for it, and removed again if the block fails
    and leaves it empty."""
    import fcntl

    created = not run.exists()
    run.mkdir(parents=True, exist_ok=True)
    fd = os.open(run, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunConfigError(f"{run}: another frogswim train is running in it") from None
        yield
    except BaseException:
        if created and not any(run.iterdir()):
            run.rmdir()
        raise
    finally:
        os.close(fd)


def manifest(run: Path) -> dict[str, Any] | None:
    """The run's manifest, or None if it has none; a damaged one is refused."""
    path = run / MANIFEST
    if not path.exists():
        return None
    try:
        meta = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RunConfigError(
            f"{path} is damaged ({exc}); restore it, or give another --out"
        ) from None
    if not isinstance(meta, dict) or not isinstance(meta.get("files"), list):
        raise RunConfigError(
            f"{path} is not a frogswim run's manifest (no files list); give another --out"
        )
    return meta


def held_run(run: Path) -> dict[str, Any] | None:
    """The manifest of the run `run` holds, None if it holds none; files of a run without
    one, or an experiment, are refused (they may be another tool's: nothing is mixed)."""
    experiment = [name for name in EXPERIMENT_FILES if (run / name).exists()]
    if experiment:
        raise RunConfigError(
            f"{run} holds an experiment ({', '.join(experiment)}); give another --out"
        )
    meta = manifest(run)
    held = [name for name in RUN_FILES if (run / name).exists()]
    if meta is None and held:
        raise RunConfigError(
            f"{run} holds {', '.join(held)} but no {MANIFEST} of a frogswim run: these may be "
            f"another tool's, and are left alone; give another --out"
        )
    return meta


def remove_run(run: Path, meta: dict[str, Any]) -> None:
    """Delete what the manifest `meta` names, and in `checkpoints/` and `tensorboard/` only
    SB3's checkpoints and event folders; anything else there stays."""
    for name in meta["files"]:
        path = run / name
        if name not in RUN_FILES or not (path.exists() or path.is_symlink()):
            continue
        if name in ("checkpoints", "tensorboard") and path.is_dir() and not path.is_symlink():
            patterns = (CHECKPOINT, APG_CHECKPOINT) if name == "checkpoints" else (TENSORBOARD_RUN,)
            for entry in path.iterdir():
                if any(pattern.fullmatch(entry.name) for pattern in patterns):
                    shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
            if not any(path.iterdir()):
                path.rmdir()
        elif not path.is_dir():
            path.unlink()


def config_digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def write_manifest(run: Path, config_text: str, source: str, trained: int | None) -> None:
    """meta.json: versions, the config's digest and source, the timesteps model.zip holds."""
    meta = {
        **versions(),
        "config_source": source,
        "config_sha256": config_digest(config_text),
        "files": list(RUN_FILES),
    }
    if trained is not None:
        meta["trained_timesteps"] = trained
    write_json(run / MANIFEST, meta)


def saved_config(run: Path) -> dict[str, Any]:
    """The run's config.yaml, checked against the digest its manifest records."""
    path = run / CONFIG
    meta = manifest(run)
    try:
        text = path.read_text()
    except OSError as exc:
        raise RunConfigError(f"cannot read {path}: {exc.strerror}") from None
    if meta is not None and meta.get("config_sha256") != config_digest(text):
        raise RunConfigError(
            f"{path} is damaged: it is not the config {MANIFEST} records; restore it, "
            "or give another --out"
        )
    return load_run_config(path)


def check_same_run(run: Path, config: dict[str, Any], given: set[str]) -> dict[str, Any]:
    """Whether `config` is the run in `run`: its `seed` and `n_timesteps` are the run's
    where the command line does not give them, and everything else must be equal, as must
    the versions; else a RunConfigError saying what differs. Returns the run's config."""
    saved = saved_config(run)
    for key in ("seed", "n_timesteps"):
        if key not in given:
            config[key] = saved[key]
    differ = sorted(
        k for k in set(saved) | set(config) if k != "n_timesteps" and saved.get(k) != config.get(k)
    )
    if differ:
        key = differ[0]
        raise RunConfigError(
            f"{run} holds another run: {key} is {shown(saved.get(key))} there, "
            f"{shown(config.get(key))} here; --overwrite replaces it"
        )
    meta, now = manifest(run) or {}, versions()
    for package in VERSIONED:
        if meta.get(package) != now[package]:
            raise RunConfigError(
                f"{run} was trained with {package} {meta.get(package)}, this is "
                f"{now[package]}: --resume needs the same versions"
            )
    return saved


def checkpoints(run: Path) -> list[Path]:
    """The run's checkpoints, most timesteps first."""
    found = [
        (int(m.group(1)), p)
        for p in (Path(run) / "checkpoints").glob("ppo_*_steps.zip")
        if (m := CHECKPOINT.fullmatch(p.name)) and not m.group(2)
    ]
    return [p for _, p in sorted(found, reverse=True)]


def latest_checkpoint(run: Path) -> Path | None:
    """The checkpoint with the most timesteps in `run/checkpoints`, or None."""
    return next(iter(checkpoints(run)), None)


def load_saved_model(path: Path, **kwargs):
    """`PPO.load(path)`; a file it cannot read is a RunConfigError naming it."""
    from stable_baselines3 import PPO

    try:
        return PPO.load(path, device="cpu", **kwargs)
    except Exception as exc:  # noqa: BLE001 - whatever the reason, the file is unusable
        reason = " ".join(str(exc).replace(str(path), path.name).split())
        raise RunConfigError(
            f"{path} is damaged ({shown(reason)[:160] or type(exc).__name__})"
        ) from None


def _foreign(model, path: Path, config: dict[str, Any], target: int) -> str | None:
    """Why the loaded `model` is not of the run of `config` (trained to at most `target`
    timesteps), or None."""
    steps = model.num_timesteps
    named = CHECKPOINT.fullmatch(path.name)
    if not 0 <= steps <= target:
        return f"it holds {steps} timesteps, not a step count of this run (0 to {target})"
    if named and int(named.group(1)) != steps:
        return f"its name says {named.group(1)} timesteps, it holds {steps}"
    if model.n_envs != config["n_envs"]:
        return f"it was trained with {model.n_envs} envs, this run with {config['n_envs']}"
    for key, value in config.items():
        if key in ZOO_KEYS or key in RUN_DEFAULTS:
            continue
        held = getattr(model, key, None)
        if isinstance(value, (int, float)) and isinstance(held, (int, float)) and held != value:
            return f"its {key} is {held}, this run's {value}"
    return None


def load_newest(run: Path, config: dict[str, Any], target: int, env, tensorboard_log: str):
    """The newest readable model of the run (model.zip, then checkpoints), or None if it has
    none. A checkpoint whose step count is past the run's `target` is not the run's; skipping
    unreadable or foreign newer ones is said in one line on stderr."""
    candidates = [run / "model.zip"] * (run / "model.zip").exists() + checkpoints(run)
    skipped = []
    for path in candidates:
        named = CHECKPOINT.fullmatch(path.name)
        if named and int(named.group(1)) > target:
            skipped.append(f"{path.name}: {named.group(1)} timesteps, past the run's {target}")
            continue
        try:
            model = load_saved_model(path, env=env, tensorboard_log=tensorboard_log)
        except RunConfigError as exc:
            skipped.append(f"{path.name}: {str(exc).split(' is damaged ', 1)[-1]}")
            continue
        reason = _foreign(model, path, config, target)
        if reason is not None:
            skipped.append(f"{path.name}: not this run's, {reason}")
            continue
        if skipped:
            print(
                f"frogswim: warning: {len(skipped)} newer file(s) skipped "
                f"({skipped[0]}); resuming from {path}",
                file=sys.stderr,
            )
        return model
    if skipped:
        raise RunConfigError(
            f"{run}: no readable checkpoint of this run ({skipped[0]}); "
            "--overwrite starts the run again"
        )
    return None


def previous_evaluations(run: Path, upto: int) -> tuple[list, list, list]:
    """The run's logged evaluations (timesteps, results, episode lengths) up to step `upto`."""
    import zipfile

    path = run / "evaluations.npz"
    if not path.exists():
        return [], [], []
    try:
        with np.load(path) as logged:
            keep = logged["timesteps"] <= upto
            return tuple(logged[k][keep].tolist() for k in ("timesteps", "results", "ep_lengths"))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        raise RunConfigError(
            f"{path} is unreadable ({shown(str(exc))}); --overwrite starts the run again"
        ) from None
