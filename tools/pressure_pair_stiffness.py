"""Stiffness of a compressed particle lattice under MPS pressure pair forces (docs/validation.md).

A pressure gradient of the form  sum_j (P_i + P_j) r_ij / |r_ij|^2 w(|r_ij|)  (paper eq. 4)
makes every pair push apart with a force proportional to the pressure. For a lattice at
pressure P the linearised force on a displacement wave of wave vector k is -P K(k) u with

    K(k) = sum_j (1 - cos k.r_j) [ -g'(r_j) e_j e_j^T - g(r_j)/r_j (I - e_j e_j^T) ],
    g(r) = w(r)/r,

(times 2 D / (rho n0) for eq. 4). A negative eigenvalue means that mode grows at the rate
sqrt(P |K| 2 D / (rho n0)) / l0 whatever the time step. This prints the most negative
eigenvalue over the Brillouin zone for each kernel and radius:

    python tools/pressure_pair_stiffness.py
"""

from __future__ import annotations

import numpy as np


def nonsingular(r, re):
    return np.where(r < re, re / (0.85 * r + 0.15 * re) - 1.0, 0.0)


def koshizuka(r, re):
    return np.where(r < re, re / r - 1.0, 0.0)


def wendland(r, re):
    q = np.minimum(r / re, 1.0)
    return np.where(r < re, (1 - q) ** 4 * (1 + 4 * q), 0.0)


def wendland_slope(r, re):
    """w = -r W'(r) of Wendland C2 (support re), up to a factor: the weight for which eq. 4's
    pair force is the SPH pressure force of that kernel."""
    q = np.minimum(r / re, 1.0)
    return np.where(r < re, 20 * q * q * (1 - q) ** 3, 0.0)


def softest_mode(kernel, re: float, samples: int = 41):
    reach = int(np.ceil(re))
    points = np.array([(i, j) for i in range(-reach, reach + 1) for j in range(-reach, reach + 1)
                       if 0 < np.hypot(i, j) < re], dtype=float)
    r = np.hypot(points[:, 0], points[:, 1])
    e = points / r[:, None]
    h = 1e-6

    def g(x):
        return kernel(x, re) / x

    slope = (g(r + h) - g(r - h)) / (2 * h)
    along = np.einsum("mi,mj->mij", e, e)
    pair = (-slope)[:, None, None] * along - (g(r) / r)[:, None, None] * (np.eye(2) - along)
    worst, where = np.inf, None
    for kx in np.linspace(0.0, np.pi, samples):
        for ky in np.linspace(0.0, np.pi, samples):
            weight = 1.0 - np.cos(points @ np.array([kx, ky]))
            lowest = np.linalg.eigvalsh(np.tensordot(weight, pair, axes=1)).min()
            if lowest < worst:
                worst, where = lowest, (kx, ky)
    return worst, where


def main() -> None:
    print(f"{'kernel':<16}{'re/l0':>6}{'min eigenvalue of K':>22}{'at k l0':>18}")
    for name, kernel in (("nonsingular", nonsingular), ("koshizuka", koshizuka),
                         ("wendland", wendland), ("-r W' wendland", wendland_slope)):
        for re in (1.6, 2.1, 2.5, 3.1, 4.0):
            worst, (kx, ky) = softest_mode(kernel, re)
            print(f"{name:<16}{re:>6.1f}{worst:>22.3f}{f'({kx:.2f}, {ky:.2f})':>18}")


if __name__ == "__main__":
    main()
