"""Probes: what a run records at every step.

``pressure``: the pressure at a point, averaged over the pressure-carrying particles (fluid and
wall) within ``radius`` of it with the linear weight 1 - r/radius. The weights are symmetric in
the offset, so a pressure field that is linear in space is read exactly from a symmetric
neighbourhood; free-surface particles (P = 0) take part like any other. The point is given in the
tank frame at t = 0 and moves with the tank.

``elevation``: the height of the free surface at x (both in the tank frame), found along the
vertical as the lowest height where the fluid's kernel sum falls to half of what a full
neighbourhood would hold there (SPH codes' wave gauges). A splashed particle above a crest does
not count: one particle holds less than half the sum.

``runup``: the top of the highest fluid particle (its centre + l0/2) within half a window of x.
At a wall this is the run-up; every splash above the gauge counts, as on a wave probe wire.

``extent``: the largest coordinate of any fluid particle along an axis (e.g. the surge front of a
dam break).
"""

from __future__ import annotations

import numba as nb
import numpy as np



@nb.njit(cache=True)
def weighted_average(position, values, include, point, radius):
    """sum w P / sum w with w = 1 - r/radius over the included particles within radius."""
    total = 0.0
    weights = 0.0
    for i in range(position.shape[0]):
        if not include[i]:
            continue
        r2 = 0.0
        for d in range(position.shape[1]):
            delta = position[i, d] - point[d]
            r2 += delta * delta
        if r2 < radius * radius:
            w = 1.0 - np.sqrt(r2) / radius
            total += w * values[i]
            weights += w
    return total / weights if weights > 0.0 else np.nan


@nb.njit(cache=True)
def column_top(position, include, origin, axes, x, half_width):
    """Highest tank-frame height among included particles within half_width of tank-frame x.

    Tank-frame coordinates are (p - origin) . axes[:, k]; returns -inf when the column is empty.
    """
    top = -np.inf
    for i in range(position.shape[0]):
        if not include[i]:
            continue
        across = 0.0
        up = 0.0
        for d in range(position.shape[1]):
            delta = position[i, d] - origin[d]
            across += delta * axes[d, 0]
            up += delta * axes[d, 1]
        if abs(across - x) <= half_width and up > top:
            top = up
    return top


@nb.njit(cache=True, inline="always")
def _wendland(q):
    """Wendland's C2 function in 2-D without its normalisation, for q = r / R < 1."""
    if q >= 1.0:
        return 0.0
    a = 1.0 - q
    return a * a * a * a * (1.0 + 4.0 * q)


@nb.njit(cache=True)
def surface_height(position, fluid, solid, origin, axes, x, radius, step, bottom, normal):
    """The lowest tank-frame height above ``bottom`` on the vertical through tank-frame x where
    fluid fraction = sum_fluid W / (normal - sum_solid W) falls below 1/2 (W: Wendland C2 of
    support ``radius``; ``normal``: the sum of a full lattice), interpolated between samples
    ``step`` apart. ``bottom`` when the fraction is below 1/2 already there (a dry gauge)."""
    n, dim = position.shape
    across = np.empty(n)
    up = np.empty(n)
    near = np.empty(n, dtype=np.int64)
    count = 0
    top = bottom
    for i in range(n):
        if not (fluid[i] or solid[i]):
            continue
        a = 0.0
        u = 0.0
        for d in range(dim):
            delta = position[i, d] - origin[d]
            a += delta * axes[d, 0]
            u += delta * axes[d, 1]
        if abs(a - x) < radius:
            across[count] = a - x
            up[count] = u
            near[count] = i
            count += 1
            if fluid[i] and u > top:
                top = u
    previous_z = bottom
    previous = 1.0
    z = bottom
    while z <= top + radius:
        wet = 0.0
        dry = 0.0
        for m in range(count):
            dz = up[m] - z
            r2 = across[m] * across[m] + dz * dz
            if r2 < radius * radius:
                w = _wendland(np.sqrt(r2) / radius)
                if fluid[near[m]]:
                    wet += w
                else:
                    dry += w
        room = normal - dry
        fraction = wet / room if room > 1e-9 * normal else 1.0
        if fraction < 0.5:
            if z == bottom:
                return bottom
            return previous_z + (previous - 0.5) / (previous - fraction) * (z - previous_z)
        previous_z, previous = z, fraction
        z += step
    return top + radius


class PressureProbe:
    kind = "pressure"

    def __init__(self, name: str, position, radius: float):
        self.name = name
        self.position = np.asarray(position, dtype=np.float64)
        self.radius = radius

    def point(self, simulation) -> np.ndarray:
        """Where the probe is now: its tank-frame point carried by the tank's motion."""
        here, _ = simulation.motion.rigid_transform(simulation.state.time, self.position[None, :])
        return here[0]

    def read(self, simulation) -> float:
        state = simulation.state
        return float(weighted_average(state.position, state.pressure, simulation.carries,
                                      self.point(simulation), self.radius))


class ElevationProbe:
    """The free surface along the vertical through x (see the module)."""

    kind = "elevation"

    def __init__(self, name: str, x: float, spacing: float, support: float = 3.0,
                 ceiling: float = np.inf):
        self.name = name
        self.x = x
        #: the roof's height: water pressed against it reads the roof, not the wall above
        self.ceiling = ceiling
        self.spacing = spacing
        self.radius = support * spacing
        # the kernel sum of a full lattice around a point: the interior value of the sum
        offsets = np.arange(-int(support) - 1, int(support) + 2) * spacing
        grid = np.hypot(*np.meshgrid(offsets + 0.5 * spacing, offsets + 0.5 * spacing))
        self.normal = float(sum(_wendland(q) for q in (grid / self.radius).ravel()))

    def read(self, simulation) -> float:
        state = simulation.state
        origin, axes = simulation.motion.frame(state.time, state.position.shape[1])
        height = surface_height(state.position, simulation.fluid, ~simulation.fluid, origin,
                                axes, self.x, self.radius, 0.25 * self.spacing, 0.0,
                                self.normal)
        return float(min(height, self.ceiling))


class RunUpProbe:
    """The top of the highest fluid particle near x (see the module)."""

    kind = "runup"

    def __init__(self, name: str, x: float, window: float, spacing: float):
        self.name = name
        self.x = x
        self.window = window
        self.spacing = spacing

    def read(self, simulation) -> float:
        state = simulation.state
        origin, axes = simulation.motion.frame(state.time, state.position.shape[1])
        top = column_top(state.position, simulation.fluid, origin, axes, self.x,
                         0.5 * self.window)
        return float(top + 0.5 * self.spacing) if np.isfinite(top) else 0.0


class _AxisProbe:
    """A probe of the whole fluid along one axis."""

    kind = ""

    def __init__(self, name: str, axis: int):
        self.name = name
        self.axis = axis


class ExtentProbe(_AxisProbe):
    """The largest fluid coordinate along ``axis`` (the surge front of a dam break)."""

    kind = "extent"

    def read(self, simulation) -> float:
        state = simulation.state
        return float(state.position[state.is_fluid, self.axis].max())


class CentroidProbe(_AxisProbe):
    """The fluid's centre of mass along one tank-frame axis: a whole-tank signal of the sloshing
    mode, free of the particle-scale noise that a single gauge picks up."""

    kind = "centroid"

    def read(self, simulation) -> float:
        state = simulation.state
        points = simulation.motion.to_tank_frame(state.time, state.position[simulation.fluid])
        return float(points[:, self.axis].mean())
