"""The compiled loops behind the built-in probes (one file per probe type beside this one)."""

from __future__ import annotations

import numba as nb
import numpy as np



@nb.njit(cache=True)
def weighted_average(position, values, include, point, radius):
    """sum w P / sum w with w = 1 - r/radius over the included particles within radius."""
    total, weights = weighted_sums(position, values, include, point, radius)
    return total / weights if weights > 0.0 else np.nan


@nb.njit(cache=True)
def weighted_sums(position, values, include, point, radius):
    """(sum w P, sum w), w = 1 - r/radius, over the included particles within radius."""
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
    return total, weights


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


def lattice_sum(radius, spacing):
    """The Wendland C2 sum (support ``radius``) at a point midway between the sites of a full
    square lattice of ``spacing``: the value a kernel-sum gauge or occupancy takes inside the
    water, which the sums are divided by."""
    span = int(radius / spacing) + 1
    offsets = (np.arange(-span, span + 1) + 0.5) * spacing
    distance = np.hypot(*np.meshgrid(offsets, offsets))
    return float(sum(_wendland(q) for q in (distance / radius).ravel()))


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


@nb.njit(cache=True)
def weighted_sums_at(position, values, points, radius, totals, weights):
    """:func:`weighted_sums` over every given particle at each of ``points``, added into
    ``totals`` and ``weights`` (one pass over the particles for all points; each point's
    sums in particle order)."""
    r_squared = radius * radius
    for i in range(position.shape[0]):
        for k in range(points.shape[0]):
            r2 = 0.0
            for d in range(position.shape[1]):
                delta = position[i, d] - points[k, d]
                r2 += delta * delta
            if r2 < r_squared:
                w = 1.0 - np.sqrt(r2) / radius
                totals[k] += w * values[i]
                weights[k] += w
