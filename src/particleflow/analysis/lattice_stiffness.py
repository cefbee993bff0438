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


def softest_mode(weight, re: float, samples: int = 41) -> tuple[float, tuple[float, float]]:
    """The most negative eigenvalue of K over the Brillouin zone, and the k l0 where it is.

    ``weight(r, re)`` takes an array of distances in lattice spacings; ``re`` is in spacings.
    Only the sign and the relative size of the value matter (unit pressure and prefactor).
    """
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
    worst, where = np.inf, (0.0, 0.0)
    for kx in np.linspace(0.0, np.pi, samples):
        for ky in np.linspace(0.0, np.pi, samples):
            phase = 1.0 - np.cos(points @ np.array([kx, ky]))
            lowest = np.linalg.eigvalsh(np.tensordot(phase, pair, axes=1)).min()
            if lowest < worst:
                worst, where = lowest, (float(kx), float(ky))
    return float(worst), where
