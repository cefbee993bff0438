"""Cell-linked-list neighbour search giving CSR neighbour arrays.

Particles are binned into square cells of side >= the search radius; each particle then scans the
3^D surrounding cells once, writing into a per-particle buffer that is then packed into CSR. The lists are sorted by particle index (so matrix rows come out sorted)
and exclude the particle itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .loops import squared_distance


@dataclass
class Neighbors:
    """CSR neighbour lists: the neighbours of i are ``indices[indptr[i]:indptr[i + 1]]``.

    Both arrays are uint32: with unsigned indices numba drops the wrap-around handling it adds
    to every signed array access, which made the pair loops markedly faster
    (docs/performance.md); 2^32 pairs are far beyond one machine's cases."""

    indptr: np.ndarray
    indices: np.ndarray
    radius: float

    def of(self, i: int) -> np.ndarray:
        return self.indices[self.indptr[i]:self.indptr[i + 1]]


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


@nb.njit(cache=True, parallel=True)
def _search(position, radius, low, counts, start, order, width):
    """One pass over the 3^D cells around each particle, into a buffer of ``width`` per particle.

    Particles are visited in cell order, so neighbouring threads' reads stay in cache. Returns
    the CSR arrays and the largest count: if that exceeds ``width`` the lists are incomplete and
    the caller searches again with a wider buffer.
    """
    n, dim = position.shape
    r2 = radius * radius
    buffer = np.empty((n, width), dtype=np.uint32)
    count = np.zeros(n, dtype=np.int64)
    for s in nb.prange(n):
        i = order[s]
        found = 0
        for k in range(3 ** dim):
            c = 0
            stride = 1
            rest = k
            inside = True
            for d in range(dim):
                cd = int((position[i, d] - low[d]) / radius) + rest % 3 - 1
                rest //= 3
                if cd < 0 or cd >= counts[d]:
                    inside = False
                    break
                c += cd * stride
                stride *= counts[d]
            if not inside:
                continue
            for t in range(start[c], start[c + 1]):
                j = order[t]
                if j != i and squared_distance(position, i, j) < r2:
                    if found < width:
                        buffer[i, found] = j
                    found += 1
        count[i] = found
    indptr = np.zeros(n + 1, dtype=np.uint32)
    for i in range(n):
        indptr[i + 1] = indptr[i] + min(count[i], width)
    indices = np.empty(indptr[n], dtype=np.uint32)
    for i in nb.prange(n):
        head = np.int64(indptr[i])  # signed: p - 1 below must not become unsigned
        for a in range(np.int64(indptr[i + 1]) - head):
            # insertion keeps each list sorted by particle index
            j = buffer[i, a]
            p = head + a
            while p > head and indices[p - 1] > j:
                indices[p] = indices[p - 1]
                p -= 1
            indices[p] = j
    return indptr, indices, count.max() if n > 0 else 0


def find_neighbors(position: np.ndarray, radius: float) -> Neighbors:
    """All pairs closer than ``radius`` (metres), as sorted CSR lists."""
    if not np.all(np.isfinite(position)):
        raise ValueError("positions contain non-finite values")
    low, counts, start, order = _bin(position, radius)
    if np.prod(counts.astype(np.float64)) > 50 * position.shape[0] + 1e6:
        raise ValueError("particles are spread over a far larger region than the case: "
                         f"{counts.tolist()} cells of {radius:g} m")
    occupancy = np.diff(start)
    # a list holds at most 3^D times the fullest cell; twice the mean keeps the buffer small
    bound = 3 ** position.shape[1] * int(occupancy.max(initial=0))
    filled = occupancy[occupancy > 0]
    mean = float(filled.mean()) if filled.size else 1.0
    width = max(1, min(bound, 2 * 3 ** position.shape[1] * int(np.ceil(mean))))
    indptr, indices, longest = _search(position, radius, low, counts, start, order, width)
    if longest > width:
        indptr, indices, _ = _search(position, radius, low, counts, start, order, int(longest))
    return Neighbors(indptr, indices, radius)
