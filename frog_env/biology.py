"""Live *Xenopus laevis* kinematics (Richards 2008; MODEL.md §8): per frog, mean and s.d. of
the peak foot translational and rotational velocities and of the rotation-translation phase
offset (% of the stroke), shipped as `frog_env/data/xenopus_kinematics.csv`."""
from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

import numpy as np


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


def live_frogs() -> list[FrogKinematics]:
    text = (resources.files("frog_env") / "data" / "xenopus_kinematics.csv").read_text()
    frogs = []
    for row in csv.DictReader(text.splitlines()):
        frogs.append(FrogKinematics(
            frog=int(row["frog"]), strokes=int(row["strokes"]),
            trans_mean=float(row["peak_translational_velocity_mean_m_s"]),
            trans_sd=float(row["peak_translational_velocity_sd_m_s"]),
            rot_mean=float(row["peak_rotational_velocity_mean_rad_s"]),
            rot_sd=float(row["peak_rotational_velocity_sd_rad_s"]),
            phase_mean=float(row["phase_offset_mean_pct"]) / 100.0,
            phase_sd=float(row["phase_offset_sd_pct"]) / 100.0))
    return frogs
