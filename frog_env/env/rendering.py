"""Top view of the frog during a power stroke (headless, matplotlib's Agg backend).

`frog_pose` is the geometry (the model's `leg_pose`, placed on the body);
`FrogRenderer` draws it; `stroke_frames` gives the frames through one stroke and
`save_animation` writes them as a GIF (`frogswim animate`).

The camera is fixed in the water: the frog moves across the frame by the body's
displacement (`model.simulate(...).displacement`), past a lattice of dots 1 cm apart that
stay where they are, a dashed line at the snout's start and a scale bar.
"""

from __future__ import annotations

import numpy as np

from ..io import atomic_path

BODY_WIDTH_RATIO = 0.45  # body ellipse width / snout-vent length, for the drawing only
HIP_POSITION = -0.42  # hips behind the body centre, in snout-vent lengths
SCALE_BARS = (0.05, 0.02, 0.01, 0.005)  # m: the longest that fits a fifth of the view
WATER_DOTS = 0.01  # m between the dots fixed in the water


def frog_pose(model, trans: float, rot: float, phase: float, t) -> dict[str, np.ndarray]:
    """Joint positions (m, body frame: x forward, y left, origin at the body's centre) of the
    left leg at times `t`, from `FrogModel.leg_pose`.

    Returns arrays of shape (len(t), 2) for "hip", "knee", "ankle", and "foot", the foot's
    outline (len(t), 4, 2); the right leg is the mirror image (y -> -y).
    """
    cfg = model.config
    pose = model.leg_pose(trans, rot, phase, t)
    hip = np.array([HIP_POSITION * cfg.body.length, cfg.leg.hip_lateral_offset])
    knee, ankle, theta = hip + pose["knee"], hip + pose["ankle"], pose["foot_angle"]
    axis = np.stack([np.cos(theta), np.sin(theta)], -1)
    normal = np.stack([-np.sin(theta), np.cos(theta)], -1)
    a, b, c = cfg.foot.base_half_width, cfg.foot.tip_half_width, cfg.foot.length
    foot = np.stack(
        [
            ankle + a * normal,
            ankle + c * axis + b * normal,
            ankle + c * axis - b * normal,
            ankle - a * normal,
        ],
        axis=1,
    )
    return {"hip": np.broadcast_to(hip, ankle.shape), "knee": knee, "ankle": ankle, "foot": foot}


class FrogRenderer:
    """Draws `frog_pose` frames into RGB arrays; one matplotlib figure, reused. The view
    is fixed in the water, from the body's place at the stroke's start to `travel` m ahead
    of it (the farthest the body gets in the frames drawn)."""

    def __init__(self, model, size_px: int = 400, travel: float = 0.0):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Ellipse, Polygon

        self._model = model
        cfg = model.config
        self._figure = Figure(figsize=(size_px / 100, size_px / 100), dpi=100)
        self._canvas = FigureCanvasAgg(self._figure)
        ax = self._figure.add_axes((0, 0, 1, 1))
        span = cfg.body.length / 2 + cfg.leg.thigh_length + cfg.leg.shank_length + cfg.foot.length
        self.xlim = (-span * 1.1, span * 0.7 + max(travel, 0.0))
        half_height = max(span * 0.9, (self.xlim[1] - self.xlim[0]) / 2)
        self.ylim = (-half_height, half_height)
        ax.set_xlim(*self.xlim)
        ax.set_ylim(*self.ylim)
        ax.set_aspect("equal")
        ax.axis("off")
        self._draw_water(ax)
        self._body = ax.add_patch(
            Ellipse(
                (0, 0),
                cfg.body.length,
                BODY_WIDTH_RATIO * cfg.body.length,
                facecolor="#7a8b5a",
                edgecolor="#3d4a2a",
            )
        )
        self._legs = [ax.plot([], [], "-o", color="#3d4a2a", lw=3, ms=4)[0] for _ in range(2)]
        self._feet = [
            ax.add_patch(
                Polygon(np.zeros((4, 2)), closed=True, facecolor="#b5c48f", edgecolor="#3d4a2a")
            )
            for _ in range(2)
        ]
        self._title = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)

    def _draw_water(self, ax) -> None:
        """What stays put in the water: dots on a lattice, the snout's start, a scale bar."""
        (x0, x1), (y0, y1) = self.xlim, self.ylim
        xs = np.arange(np.ceil(x0 / WATER_DOTS), np.floor(x1 / WATER_DOTS) + 1) * WATER_DOTS
        ys = np.arange(np.ceil(y0 / WATER_DOTS), np.floor(y1 / WATER_DOTS) + 1) * WATER_DOTS
        grid_x, grid_y = np.meshgrid(xs, ys)
        ax.plot(grid_x.ravel(), grid_y.ravel(), ".", color="#b8cfe0", ms=2, zorder=0)
        snout = self._model.config.body.length / 2
        ax.axvline(snout, color="#8aa9c2", lw=0.8, ls="--", zorder=0)
        ax.text(snout, y0 + 0.04 * (y1 - y0), " start", color="#6f8fa8", fontsize=7)
        self.scale_bar = next(b for b in SCALE_BARS if b <= (x1 - x0) / 5)
        left, height = x0 + 0.05 * (x1 - x0), y0 + 0.1 * (y1 - y0)
        ax.plot(
            [left, left + self.scale_bar],
            [height, height],
            color="black",
            lw=3,
            solid_capstyle="butt",
        )
        ax.text(
            left + self.scale_bar / 2,
            height + 0.015 * (y1 - y0),
            f"{100 * self.scale_bar:g} cm",
            ha="center",
            va="bottom",
            fontsize=8,
        )

    def frame(
        self, trans: float, rot: float, phase: float, t: float, body_x: float = 0.0
    ) -> np.ndarray:
        """RGB array (H, W, 3) uint8 of the frog at time t of the stroke, its body's centre
        `body_x` m ahead of where it started."""
        pose = {k: v[0] for k, v in frog_pose(self._model, trans, rot, phase, t).items()}
        shift = np.array([body_x, 0.0])
        self._body.set_center(tuple(shift))
        for side, (leg, foot) in enumerate(zip(self._legs, self._feet, strict=True)):
            mirror = np.array([1.0, 1.0 if side == 0 else -1.0])
            chain = np.stack([pose["hip"], pose["knee"], pose["ankle"]]) * mirror + shift
            leg.set_data(chain[:, 0], chain[:, 1])
            foot.set_xy(pose["foot"] * mirror + shift)
        self._title.set_text(
            f"V_t={trans:.2f} m/s  W_r={rot:.1f} rad/s  phase={phase:+.2f}\n"
            f"t={1000 * t:.0f} ms, swum {1000 * body_x:.1f} mm"
        )
        self._canvas.draw()
        return np.asarray(self._canvas.buffer_rgba())[..., :3].copy()

    def close(self):
        self._figure.clear()


def stroke_frames(model, trans: float, rot: float, phase: float = 0.0, n_frames: int = 24):
    """Frames (RGB arrays) at `n_frames` even times through one power stroke from rest, seen
    from a camera fixed in the water."""
    res = model.simulate(trans, rot, phase, work=False)
    times = np.linspace(0.0, model.config.stroke.duration, n_frames)
    body_x = np.interp(times, res.t, res.displacement)
    renderer = FrogRenderer(model, travel=float(body_x.max()))
    try:
        return [renderer.frame(trans, rot, phase, t, x) for t, x in zip(times, body_x, strict=True)]
    finally:
        renderer.close()


def save_animation(frames, path: str, fps: int = 12) -> None:
    """Write frames as an animated GIF (Pillow, which matplotlib already requires)."""
    from PIL import Image

    images = [Image.fromarray(frame) for frame in frames]
    with atomic_path(path) as tmp:
        images[0].save(
            tmp, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0
        )
