"""Live *Xenopus laevis* kinematics (Richards 2008; docs/model.md §8): per frog, mean and s.d. of
the peak foot translational and rotational velocities and of the rotation-translation phase
offset (% of the stroke), shipped as `frog_env/data/xenopus_kinematics.csv`; and how far a
stroke lies from a frog's, in that frog's s.d. (docs/biology.md)."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

import numpy as np
from scipy.spatial.distance import cdist

STROKE_AXES = ("trans", "rot", "phase")  # m/s, rad/s, fraction of the stroke


@dataclass(frozen=True)
class FrogKinematics:
    frog: int
    strokes: int
    trans_mean: float  # m/s
    trans_sd: float
    rot_mean: float  # rad/s
    rot_sd: float
    phase_mean: float  # fraction of the stroke (the CSV's % / 100)
    phase_sd: float

    def sample(self, rng: np.random.Generator, n: int, max_trans: float, max_rot: float):
        """n strokes drawn from independent normals at mean +- s.d., clipped to the stroke
        box of the model (0..max, phase in [-0.5, 0.5]): (trans, rot, phase) arrays."""
        trans = np.clip(rng.normal(self.trans_mean, self.trans_sd, n), 0.0, max_trans)
        rot = np.clip(rng.normal(self.rot_mean, self.rot_sd, n), 0.0, max_rot)
        phase = np.clip(rng.normal(self.phase_mean, self.phase_sd, n), -0.5, 0.5)
        return trans, rot, phase

    @property
    def mean(self) -> np.ndarray:
        """(trans, rot, phase) of the mean stroke."""
        return np.array([self.trans_mean, self.rot_mean, self.phase_mean])

    @property
    def sd(self) -> np.ndarray:
        return np.array([self.trans_sd, self.rot_sd, self.phase_sd])

    def distances(self, strokes) -> np.ndarray:
        """Mahalanobis distance of each stroke (..., 3: trans, rot, phase) from this frog's
        mean stroke, under its s.d. as a diagonal covariance (Table 1 gives an s.d. per axis,
        no covariances): sqrt(sum ((x - mean) / sd)^2)."""
        strokes = np.asarray(strokes, dtype=float)
        flat = cdist(
            strokes.reshape(-1, 3), self.mean[None], "mahalanobis", VI=np.diag(1.0 / self.sd**2)
        )
        return flat.reshape(strokes.shape[:-1])

    def z_scores(self, stroke) -> np.ndarray:
        """(stroke - mean) / sd per axis: the signed distance in s.d."""
        return (np.asarray(stroke, dtype=float) - self.mean) / self.sd


@dataclass(frozen=True)
class FrogDraws:
    """Bootstrap replicates of a set of frogs: in replicate b, frog slot j stands for frog
    `frogs[index[b, j]]`, and `means[b, j]` is the mean of that frog's strokes drawn anew
    (its number of strokes from its mean +- s.d., clipped to the stroke box); `sd[b, j]` is
    that frog's s.d. Shapes (replicates, frogs) and (replicates, frogs, 3)."""

    index: np.ndarray
    means: np.ndarray
    sd: np.ndarray

    def mean_distances(self, strokes, chunk: int = 2**22) -> np.ndarray:
        """(replicates, k): the mean over the frog slots of the Mahalanobis distance of each
        of `strokes` (k, 3) from the slot's drawn mean under its frog's s.d."""
        strokes = np.asarray(strokes, dtype=float).reshape(-1, 3)
        replicates, slots = self.index.shape
        out = np.empty((replicates, len(strokes)))
        step = max(1, chunk // max(1, slots * len(strokes) * 3))
        for b in range(0, replicates, step):
            z = (strokes[None, None] - self.means[b : b + step, :, None]) / self.sd[
                b : b + step, :, None
            ]
            out[b : b + step] = np.sqrt(np.einsum("bjkx,bjkx->bjk", z, z)).mean(axis=1)
        return out


def bootstrap_draws(
    frogs: list[FrogKinematics], replicates: int, seed: int, max_trans: float, max_rot: float
) -> FrogDraws:
    """Two-level bootstrap of the frogs (seeded numpy; parametric inside, which
    `scipy.stats.bootstrap` does not do): each replicate resamples the frogs with replacement
    and, for each frog drawn, its number of strokes from independent normals at its mean +-
    s.d., clipped to the stroke box (0..max, phase in [-0.5, 0.5]); the mean of those
    strokes stands for the frog."""
    if replicates < 1:
        raise ValueError(f"replicates must be >= 1 (got {replicates})")
    rng = np.random.default_rng(seed)
    mean = np.array([f.mean for f in frogs])
    sd = np.array([f.sd for f in frogs])
    strokes = np.array([f.strokes for f in frogs])
    index = rng.integers(0, len(frogs), (replicates, len(frogs)))
    z = rng.standard_normal((replicates, len(frogs), strokes.max(), 3))
    drawn = np.clip(
        mean[index][:, :, None] + sd[index][:, :, None] * z,
        [0.0, 0.0, -0.5],
        [max_trans, max_rot, 0.5],
    )
    used = np.arange(strokes.max()) < strokes[index][..., None]  # each frog's own count
    means = (drawn * used[..., None]).sum(axis=2) / used.sum(axis=2)[..., None]
    return FrogDraws(index, means, sd[index])


def bootstrap_mean_distances(
    frogs: list[FrogKinematics],
    strokes,
    replicates: int,
    seed: int,
    max_trans: float,
    max_rot: float,
) -> np.ndarray:
    """Bootstrap (`bootstrap_draws`) of the mean over frogs of the Mahalanobis distance from
    each of `strokes` (k, 3). Returns (replicates, k)."""
    return bootstrap_draws(frogs, replicates, seed, max_trans, max_rot).mean_distances(strokes)


def live_frogs() -> list[FrogKinematics]:
    text = (resources.files("frog_env") / "data" / "xenopus_kinematics.csv").read_text()
    frogs = []
    for row in csv.DictReader(text.splitlines()):
        frogs.append(
            FrogKinematics(
                frog=int(row["frog"]),
                strokes=int(row["strokes"]),
                trans_mean=float(row["peak_translational_velocity_mean_m_s"]),
                trans_sd=float(row["peak_translational_velocity_sd_m_s"]),
                rot_mean=float(row["peak_rotational_velocity_mean_rad_s"]),
                rot_sd=float(row["peak_rotational_velocity_sd_rad_s"]),
                phase_mean=float(row["phase_offset_mean_pct"]) / 100.0,
                phase_sd=float(row["phase_offset_sd_pct"]) / 100.0,
            )
        )
    return frogs
