"""Stiffness of a compressed particle lattice under MPS pressure pair forces (docs/validation.md).

A pressure gradient of the form  sum_j (P_i + P_j) r_ij / |r_ij|^2 w(|r_ij|)  (paper eq. 4)
makes every pair push apart with a force proportional to the pressure. For a square lattice of
unit spacing at pressure P the linearised force on a displacement wave of wave vector k is
-P K(k) u with

    K(k) = sum_j (1 - cos k.r_j) [ -g'(r_j) e_j e_j^T - g(r_j)/r_j (I - e_j e_j^T) ],
    g(r) = w(r)/r,

(times 2 D / (rho n0) for eq. 4). A negative eigenvalue means that mode grows at the rate
sqrt(P |K| 2 D / (rho n0)) / l0 whatever the time step.
"""

from __future__ import annotations

import numpy as np


def _lattice_pairs(weight, re: float):
    """The square lattice's neighbours within ``re`` and each one's 2x2 stiffness block."""
    reach = int(np.ceil(re))
    points = np.array([(i, j) for i in range(-reach, reach + 1) for j in range(-reach, reach + 1)
                       if 0 < np.hypot(i, j) < re], dtype=float)
    r = np.hypot(points[:, 0], points[:, 1])
    e = points / r[:, None]
    h = 1e-6

    def g(x):
        return np.asarray(weight(x, re), dtype=float) / x

    slope = (g(r + h) - g(r - h)) / (2 * h)
    along = np.einsum("mi,mj->mij", e, e)
    pair = (-slope)[:, None, None] * along - (g(r) / r)[:, None, None] * (np.eye(2) - along)
    return points, pair, float(np.asarray(weight(r, re), dtype=float).sum())


def lattice_weight_sum(weight, re: float) -> float:
    """n0: the weight summed over the lattice's neighbours within re."""
    return _lattice_pairs(weight, re)[2]


def stiffness(weight, re: float, k) -> np.ndarray:
    """K(k) over the lattice's weight sum n0 (so that kernels and radii compare)."""
    points, pair, n0 = _lattice_pairs(weight, re)
    return np.tensordot(1.0 - np.cos(points @ np.asarray(k, dtype=float)), pair, axes=1) / n0


def shear_moduli(weight, re: float, k: float = 0.01) -> tuple[float, float]:
    """The lattice's two long-wave shear stiffnesses over n0: K/k^2 for a wave along an axis
    displacing across it, and for a wave along a diagonal displacing across it. A fluid has
    none; negative means the lattice shears out under pressure, positive adds an elastic
    restoring force proportional to the pressure."""
    axis = stiffness(weight, re, (k, 0.0))[1, 1] / k**2
    across = np.array([1.0, -1.0]) / np.sqrt(2.0)
    diagonal = across @ stiffness(weight, re, (k / np.sqrt(2.0), k / np.sqrt(2.0))) @ across
    return float(axis), float(diagonal / k**2)


def softest_mode(weight, re: float, samples: int = 41) -> tuple[float, tuple[float, float]]:
    """The most negative eigenvalue of K over the Brillouin zone, and the k l0 where it is.

    ``weight(r, re)`` takes an array of distances in lattice spacings; ``re`` is in spacings.
    Only the sign and the relative size of the value matter (unit pressure and prefactor).
    """
    points, pair, _ = _lattice_pairs(weight, re)
    worst, where = np.inf, (0.0, 0.0)
    for kx in np.linspace(0.0, np.pi, samples):
        for ky in np.linspace(0.0, np.pi, samples):
            phase = 1.0 - np.cos(points @ np.array([kx, ky]))
            lowest = np.linalg.eigvalsh(np.tensordot(phase, pair, axes=1)).min()
            if lowest < worst:
                worst, where = lowest, (float(kx), float(ky))
    return float(worst), where


def _beside_wall(weight, re: float, layers: int, shift_of) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 4's pair sums, sum_j 2 r_ij w / |r_ij|^2, at a fluid particle next to a flat particle
    wall of a square lattice (x towards the wall, its first layer one spacing away; z along
    it), each column c displaced along the wall by ``shift_of(c)`` spacings relative to the
    particle: (the fluid pairs' sum, the wall pairs' sum)."""
    reach = int(np.ceil(re)) + 1
    sums = np.zeros((2, 2))
    for column in range(-reach, layers + 1):
        for row in range(-reach, reach + 1):
            dx, dz = float(column), row - shift_of(column)
            r = np.hypot(dx, dz)
            if (column == 0 and row == 0) or not 0.0 < r < re:
                continue
            pair = float(np.asarray(weight(np.array([r]), re))[0])
            sums[int(column >= 1)] += 2.0 * np.array([dx, dz]) / r**2 * pair
    return sums[0], sums[1]


def wall_corrugation(weight, re: float, shift: float, layers: int = 4) -> np.ndarray:
    """Eq. 4's pair force on the fluid next to a flat particle wall, over P / l0 and with the
    prefactor D / n0 of eq. 4: a square lattice of fluid and wall at one uniform pressure P,
    the fluid (the particle's own column and the columns behind it) slid along the wall by
    ``shift`` spacings against the wall's rows. (x: towards the wall; z: along it.)

    With the rows level (``shift`` 0) every pair has a mirror and the force is zero; slid, the
    wall's pairs lean along the wall and their sum, proportional to P, pushes the column back:
    a wall periodic in the slide with the spacing as its period (docs/validation.md, "What it
    is: the water next to the wall sticks to the wall's lattice")."""
    fluid, wall = _beside_wall(weight, re, layers, lambda column: shift if column >= 1 else 0.0)
    return 2.0 / lattice_weight_sum(weight, re) * (fluid + wall)  # D = 2; P_i + P_j = 2 P


def column_stiffness(weight, re: float, layers: int = 4, step: float = 1e-4) -> tuple[float, float]:
    """The along-wall stiffness of eq. 4's pairs on the fluid column next to a flat particle
    wall, the column sliding alone (the fluid behind it and the wall at rest), at one uniform
    pressure, in the sum's own units (d/ds of sum_j 2 dz_j w(r_j) / r_j^2): the part of the
    fluid pairs and the part of the wall pairs. Both positive: the columns beside hold a
    sliding column as a wall's rows do."""
    def along(shift):
        fluid, wall = _beside_wall(weight, re, layers,
                                   lambda column: 0.0 if column == 0 else shift)
        return np.array([fluid[1], wall[1]])

    fluid, wall = (along(step) - along(-step)) / (2.0 * step)
    return float(fluid), float(wall)
