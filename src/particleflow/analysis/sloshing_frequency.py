"""The first sloshing mode of a tank released from a tilted surface, against linear theory.

The water starts flat in a tank whose gravity is turned by ``tilt`` degrees, which is the same
as releasing a surface tilted by that angle: it then sloshes about the tilted equilibrium at the
first natural frequency omega_1 = sqrt(g pi/L tanh(pi d/L)). The signal is the fluid's centre of
mass across the tank (a ``centroid`` probe): the whole tank's response in that mode, free of the
particle-scale noise a single elevation gauge picks up.
"""

from __future__ import annotations

import numpy as np

GRAVITY = 9.81

CASE = """
[case]
name = "tilted_release"
spacing = {spacing}
[fluid]
gravity = [{gx}, {gy}]
[time]
dt = {dt}
end = {end}
[geometry.tank]
width = {width}
height = {height}
fill_depth = {depth}
roof = true
{models}[[probes]]
type = "centroid"
name = "centroid_x"
axis = 0
[[probes]]
type = "elevation"
name = "left_wall"
x = {x}
[output]
snapshots = false
plots = false
progress_every = 0
"""


def linear_frequency(width: float, depth: float, gravity: float = GRAVITY) -> float:
    """omega_1 = sqrt(g pi/L tanh(pi d/L)), rad/s (linear potential flow, first mode)."""
    k = np.pi / width
    return float(np.sqrt(gravity * k * np.tanh(k * depth)))


def tilted_release_text(spacing: float, dt: float, tilt_degrees: float, end: float,
                        width: float = 0.8, depth: float = 0.24, height: float = 0.5,
                        gradient: str | None = None, free_surface: str | None = None) -> str:
    """A case file of the release; lengths must be whole numbers of ``spacing``. The gradient
    and the surface test are the package defaults (their whole preset entries) unless named."""
    models = "".join(f'[components.{family}]\ntype = "{name}"\n'
                     for family, name in (("gradient", gradient), ("free_surface", free_surface))
                     if name)
    tilt = np.radians(tilt_degrees)
    return CASE.format(spacing=spacing, gx=GRAVITY * np.sin(tilt), gy=-GRAVITY * np.cos(tilt),
                       dt=dt, end=end, width=width, height=height, depth=depth, x=0.5 * spacing,
                       models=models)


def crossing_period(time, signal, settle: float, shortest: float) -> tuple[float, int]:
    """Twice the mean spacing of the crossings of the mean after ``settle`` s, and how many
    crossings that used; crossings closer than ``shortest`` s to the previous one are skipped.
    NaN when fewer than three crossings remain."""
    time, signal = np.asarray(time), np.asarray(signal)
    keep = time >= settle
    t, y = time[keep], signal[keep] - signal[keep].mean()
    sign = np.signbit(y)
    at = np.flatnonzero(sign[:-1] != sign[1:])
    crossings = t[at] - y[at] * (t[at + 1] - t[at]) / (y[at + 1] - y[at])
    kept: list[float] = []
    for c in crossings:
        if not kept or c - kept[-1] > shortest:
            kept.append(float(c))
    if len(kept) < 3:
        return float("nan"), len(kept)
    return 2.0 * float(np.mean(np.diff(kept))), len(kept)


def measured_frequency(probes, width: float, depth: float, settle: float = 0.3) -> tuple[float, int]:
    """omega_1 from the centroid column of a release run's probe table, and the crossings used."""
    theory = linear_frequency(width, depth)
    period, count = crossing_period(probes["time"], probes["centroid_x"], settle,
                                    0.25 * 2 * np.pi / theory)
    return 2 * np.pi / period, count
