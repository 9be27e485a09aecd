"""§4.3 of docs/model.md: the peaks of a stroke located between its samples, in torch.

The samples are (steps + 1, n), h the step (a number or (n,)). The location of a maximum is
found without gradients; its value is the interpolant there, differentiable as the partial
derivative (the slope is zero at the maximum), and one Newton step with gradients gives the
derivative of its time.
"""

from __future__ import annotations

import math

import torch


def quintic_hermite(v, d):
    """Coefficients c0..c5 (each (n,)) of the quintic P(s) with P = v and P' = d at
    s = -1, 0, 1; v, d: (3, n), d being h dv/dt."""
    even = 0.5 * (v[2] + v[0]) - v[1]  # c2 + c4
    odd = 0.5 * (v[2] - v[0]) - d[1]  # c3 + c5
    c4 = 0.25 * (d[2] - d[0]) - even  # from P'(1) - P'(-1) = 4 c2 + 8 c4
    c5 = 0.5 * (0.5 * (d[2] + d[0]) - d[1] - 3.0 * odd)  # from P'(1) + P'(-1) - 2 P'(0)
    return v[1], d[1], even - c4, odd - c5, c4, c5


def nonzero(x):
    """x, with exact zeros replaced by -1: a divisor whose unused branch stays finite."""
    return torch.where(x == 0.0, -torch.ones_like(x), x)


def polynomial(coeffs, s):
    return sum(c * s**j for j, c in enumerate(coeffs))


def polynomial_slope(coeffs, s):
    return sum(j * c * s ** (j - 1) for j, c in enumerate(coeffs) if j > 0)


def polynomial_curvature(coeffs, s):
    return sum(j * (j - 1) * c * s ** (j - 2) for j, c in enumerate(coeffs) if j > 1)


def peak_velocity(v, a, h):
    """(peak, time) of v over the stroke, from samples v, a = dv/dt (steps + 1, n) (§4.3).

    The candidates are the samples and, on each step where dv/dt falls through zero, the
    maximum of the cubic Hermite interpolant of (v, dv/dt); the best is refined on the
    quintic Hermite interpolant through the samples before, at and after the step's end
    (§4.3: locate the peak between samples). The maximum is found by bisection on P' = 0
    without gradients; its value is P at that point, whose derivative with respect to any
    input is the partial one because P' = 0 there (an interior peak: dv/dt = 0).
    """
    steps = v.shape[0] - 1
    a0, a1, v0, v1 = a[:-1], a[1:], v[:-1], v[1:]
    falling = (a0 > 0.0) & (a1 <= 0.0)
    s = torch.where(falling, a0 / torch.where(falling, a0 - a1, torch.ones_like(a0)), 0.0)
    cubic = (
        v0 * (1 + 2 * s) * (1 - s) ** 2
        + h * a0 * s * (1 - s) ** 2
        + v1 * s * s * (3 - 2 * s)
        - h * a1 * s * s * (1 - s)
    )
    cubic = torch.where(falling, cubic, -math.inf)
    # Candidates in time order v_0, v_1, cubic_1, v_2, cubic_2, ...: the first best wins.
    candidates = torch.cat((v[:1], torch.stack((v1, cubic), 1).reshape(2 * steps, -1)))
    best = torch.argmax(candidates.detach(), 0)
    columns = torch.arange(v.shape[1], device=v.device)
    is_sample = (best % 2 == 1) | (best == 0)
    sample_k = (best + 1) // 2  # v_k sits at 2k - 1
    step_k = torch.where(is_sample, torch.ones_like(best), best // 2)  # cubic of step k at 2k
    centre = torch.clamp(step_k, max=steps - 1)
    rows = torch.stack((centre - 1, centre, centre + 1)).clamp(0, steps)
    coeffs = quintic_hermite(v[rows, columns], h * a[rows, columns])
    with torch.no_grad():
        lo = (step_k - 1 - centre).to(v.dtype)
        hi = (step_k - centre).to(v.dtype)
        plain = tuple(c.detach() for c in coeffs)
        for _ in range(60):  # bisection on the sign of P' (P' > 0 at lo, <= 0 at hi)
            mid = 0.5 * (lo + hi)
            rising = polynomial_slope(plain, mid) > 0.0
            lo, hi = torch.where(rising, mid, lo), torch.where(rising, hi, mid)
        s_star = 0.5 * (lo + hi)
    value = polynomial(coeffs, s_star)
    # One Newton step with gradients: the implicit derivative of the peak's time.
    s_grad = s_star - polynomial_slope(coeffs, s_star) / nonzero(
        polynomial_curvature(coeffs, s_star)
    )
    sample_value = v[sample_k.clamp(max=steps), columns]
    peak = torch.where(is_sample, sample_value, value)
    time = torch.where(is_sample, sample_k.to(v.dtype) * h, (centre + s_grad) * h)
    return peak, time


def sampled_maximum(y, h):
    """(value, time) of the largest value of y (steps + 1, n), refined between samples (§4.3).

    On the quartic through the five samples around the largest one (shifted inwards near
    the ends), by Newton steps from the vertex of the parabola through its neighbours; the
    vertex where the quartic does not curve down or its maximum leaves the sample's two
    neighbouring steps; the sample itself at the first or last sample or where the samples
    do not curve down.
    """
    last = y.shape[0] - 1
    columns = torch.arange(y.shape[1], device=y.device)
    k = torch.argmax(y.detach(), 0)
    near = torch.stack((k - 1, k, k + 1)).clamp(0, last)
    before, at, after = y[near, columns]
    curvature = before - 2.0 * at + after
    interior = (k > 0) & (k < last) & (curvature < 0.0)
    safe_curvature = torch.where(interior, curvature, -torch.ones_like(curvature))
    vertex = 0.5 * (before - after) / safe_curvature
    vertex_value = at - 0.25 * (before - after) * vertex
    c = k.clamp(2, last - 2)
    f = y[torch.stack([c + i for i in range(-2, 3)]), columns]  # f(-2) .. f(2)
    quartic = (
        f[2],
        (f[0] - 8.0 * f[1] + 8.0 * f[3] - f[4]) / 12.0,
        (-f[0] + 16.0 * f[1] - 30.0 * f[2] + 16.0 * f[3] - f[4]) / 24.0,
        (-f[0] + 2.0 * f[1] - 2.0 * f[3] + f[4]) / 12.0,
        (f[0] - 4.0 * f[1] + 6.0 * f[2] - 4.0 * f[3] + f[4]) / 24.0,
    )
    offset = (k - c).to(y.dtype)
    with torch.no_grad():
        plain = tuple(q.detach() for q in quartic)
        s = offset + vertex.detach()
        curving = torch.ones_like(s, dtype=torch.bool)
        for _ in range(8):  # Newton converges from the vertex in about 3 steps
            bend = polynomial_curvature(plain, s)
            curving &= bend < 0.0
            s = torch.where(
                curving,
                s - polynomial_slope(plain, s) / torch.where(curving, bend, -torch.ones_like(bend)),
                s,
            )
        on_quartic = curving & (torch.abs(s - offset) <= 1.0)
    s_grad = s - polynomial_slope(quartic, s) / nonzero(polynomial_curvature(quartic, s))
    value = torch.where(on_quartic, polynomial(quartic, s), vertex_value)
    step = torch.where(on_quartic, s_grad - offset, vertex)
    value = torch.where(interior, value, at)
    time = (k.to(y.dtype) + torch.where(interior, step, torch.zeros_like(step))) * h
    return value, time
