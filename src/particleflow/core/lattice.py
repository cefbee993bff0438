"""Reference quantities taken on the initial regular lattice: n0, lambda (eq. 6) and |F0| (eq. 9)."""

from __future__ import annotations

import itertools

import numpy as np


def lattice_offsets(dimensions: int, spacing: float, radius: float) -> np.ndarray:
    """Offsets r_j - r_i of the lattice points j != i within ``radius`` of a point i."""
    reach = int(np.ceil(radius / spacing)) + 1
    axis = np.arange(-reach, reach + 1)
    grid = np.array(list(itertools.product(axis, repeat=dimensions)), dtype=np.float64) * spacing
    dist = np.linalg.norm(grid, axis=1)
    return grid[(dist > 0) & (dist < radius)]


def reference_number_density(kernel, dimensions: int, spacing: float, radius: float) -> float:
    """n0 = sum_j w(|r_ij|) over a full regular lattice."""
    offsets = lattice_offsets(dimensions, spacing, radius)
    return float(kernel(np.linalg.norm(offsets, axis=1), radius).sum())


def laplacian_lambda(kernel, dimensions: int, spacing: float, radius: float) -> float:
    """lambda = sum w |r|^2 / sum w over the regular lattice (paper eq. 6)."""
    offsets = lattice_offsets(dimensions, spacing, radius)
    dist = np.linalg.norm(offsets, axis=1)
    weight = kernel(dist, radius)
    return float((weight * dist**2).sum() / weight.sum())


def surface_vector_norm(kernel, dimensions: int, spacing: float, radius: float) -> float:
    """|F0|: eq. 8 at a particle on the flat free surface of a half-filled lattice.

    The particle's neighbours are the lattice points at or below its own level.
    """
    offsets = lattice_offsets(dimensions, spacing, radius)
    offsets = offsets[offsets[:, -1] <= 0]
    dist = np.linalg.norm(offsets, axis=1)
    weight = kernel(dist, radius)
    n0 = reference_number_density(kernel, dimensions, spacing, radius)
    vector = dimensions / n0 * ((-offsets / dist[:, None]) * weight[:, None]).sum(axis=0)
    return float(np.linalg.norm(vector))
