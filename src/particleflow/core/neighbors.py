"""Cell-linked-list neighbour search giving CSR neighbour arrays.

Particles are binned into square cells of side >= the search radius; each particle then scans the
3^D surrounding cells. The lists are sorted by particle index (so matrix rows come out sorted)
and exclude the particle itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .loops import squared_distance


@dataclass
class Neighbors:
    """CSR neighbour lists: the neighbours of i are ``indices[indptr[i]:indptr[i + 1]]``."""

    indptr: np.ndarray
    indices: np.ndarray
    radius: float

    def of(self, i: int) -> np.ndarray:
        return self.indices[self.indptr[i]:self.indptr[i + 1]]

    @property
    def pair_count(self) -> int:
        return int(self.indices.size)


@nb.njit(cache=True)
def _bin(position, radius):
    n, dim = position.shape
    low = np.empty(dim)
    counts = np.empty(dim, dtype=np.int64)
    for d in range(dim):
        low[d] = position[:, d].min()
        counts[d] = int((position[:, d].max() - low[d]) / radius) + 1
    total = 1
    for d in range(dim):
        total *= counts[d]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = 0
        for d in range(dim - 1, -1, -1):
            c = c * counts[d] + int((position[i, d] - low[d]) / radius)
        cell[i] = c
    start = np.zeros(total + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(total):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return low, counts, start, order


@nb.njit(cache=True, inline="always")
def _scan(i, position, r2, radius, low, counts, start, order, indices, head, write):
    """Count (and, if ``write``, store sorted from ``head``) the neighbours of particle i."""
    dim = position.shape[1]
    home = np.empty(dim, dtype=np.int64)
    for d in range(dim):
        home[d] = int((position[i, d] - low[d]) / radius)
    found = 0
    for k in range(3 ** dim):
        c = 0
        stride = 1
        rest = k
        inside = True
        for d in range(dim):
            cd = home[d] + rest % 3 - 1
            rest //= 3
            if cd < 0 or cd >= counts[d]:
                inside = False
                break
            c += cd * stride
            stride *= counts[d]
        if not inside:
            continue
        for s in range(start[c], start[c + 1]):
            j = order[s]
            if j == i:
                continue
            dist2 = squared_distance(position, i, j)
            if dist2 < r2:
                if write:
                    # insertion keeps each list sorted by particle index
                    p = head + found
                    while p > head and indices[p - 1] > j:
                        indices[p] = indices[p - 1]
                        p -= 1
                    indices[p] = j
                found += 1
    return found


@nb.njit(cache=True, parallel=True)
def _search(position, radius, low, counts, start, order):
    n = position.shape[0]
    r2 = radius * radius
    size = np.zeros(n + 1, dtype=np.int64)
    empty = np.empty(0, dtype=np.int64)
    for i in nb.prange(n):
        size[i + 1] = _scan(i, position, r2, radius, low, counts, start, order, empty, 0, False)
    for i in range(n):
        size[i + 1] += size[i]
    indices = np.empty(size[n], dtype=np.int64)
    for i in nb.prange(n):
        _scan(i, position, r2, radius, low, counts, start, order, indices, size[i], True)
    return size, indices


def find_neighbors(position: np.ndarray, radius: float) -> Neighbors:
    """All pairs closer than ``radius`` (metres), as sorted CSR lists."""
    if not np.all(np.isfinite(position)):
        raise ValueError("positions contain non-finite values")
    low, counts, start, order = _bin(position, radius)
    if np.prod(counts.astype(np.float64)) > 50 * position.shape[0] + 1e6:
        raise ValueError("particles are spread over a far larger region than the case: "
                         f"{counts.tolist()} cells of {radius:g} m")
    indptr, indices = _search(position, radius, low, counts, start, order)
    return Neighbors(indptr, indices, radius)
