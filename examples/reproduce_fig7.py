"""Fig. 7 of Richards (2008) in ten lines: peak and glide velocity over the stroke box.

python examples/reproduce_fig7.py [fig7.png]
"""

import sys

import matplotlib.pyplot as plt
import numpy as np

import frog_env

model = frog_env.load_model()
trans, rot = np.meshgrid(np.linspace(0, 0.8, 33), np.linspace(0, 60, 33), indexing="ij")
res = model.simulate(trans, rot, series=False)  # 1089 strokes from rest, one batched call
fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
for ax, name in zip(axes, ("peak_velocity", "glide_velocity"), strict=True):
    fig.colorbar(ax.contourf(rot, trans, res[name], 12), ax=ax, label=f"{name} (m/s)")
    ax.set(xlabel="W_r (rad/s)", ylabel="V_t (m/s)", title=name.replace("_", " "))
with frog_env.io.atomic_path(sys.argv[1] if len(sys.argv) > 1 else "fig7.png") as path:
    fig.savefig(path)
print(f"peak velocity: at most {res.peak_velocity.max():.4f} m/s, at V_t 0.8 m/s, W_r 60 rad/s")
