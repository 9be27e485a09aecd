"""One stroke's thrust, by component: drag and added mass (Eqs. 1-2 of Richards 2008), and
the same thrust split into its translational and rotational parts.

    python examples/thrust_components.py [--trans 0.4] [--rot 30] [--phase 0.2] [--out thrust.png]
"""

import argparse

import matplotlib.pyplot as plt

import frog_env

parser = argparse.ArgumentParser()
parser.add_argument("--trans", type=float, default=0.4, help="peak foot velocity, m/s")
parser.add_argument("--rot", type=float, default=30.0, help="peak foot rotation, rad/s")
parser.add_argument("--phase", type=float, default=0.2, help="rotation lag, of the stroke")
parser.add_argument("--out", default="thrust.png")
args = parser.parse_args()

res = frog_env.load_model().simulate(args.trans, args.rot, args.phase)
ms = 1000 * res.t
fig, (split, parts) = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True, layout="constrained")
split.plot(ms, res.thrust, "k", label="total")
split.plot(ms, res.thrust_drag, label="drag (Eq. 1)")
split.plot(ms, res.thrust_added_mass, label="added mass (Eq. 2)")
parts.plot(ms, res.thrust, "k", label="total")
parts.plot(ms, res.thrust_translational, label="translational")
parts.plot(ms, res.thrust_rotational, label="rotational")
for ax in (split, parts):
    ax.axhline(0, color="grey", lw=0.5)
    ax.set(xlabel="time in the stroke (ms)")
    ax.legend(fontsize=8)
split.set(ylabel="thrust of both feet (N)")
fig.suptitle(f"V_t {args.trans} m/s, W_r {args.rot} rad/s, lag {args.phase} of the stroke")
with frog_env.io.atomic_path(args.out) as path:
    fig.savefig(path)

# The impulse of each component (N s): the two splits add up to the same total.
for part in ("total", "drag", "added_mass", "translational", "rotational"):
    print(f"impulse_{part} {float(res[f'impulse_{part}']):.6g}")
