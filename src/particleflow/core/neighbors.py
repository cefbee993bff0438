"""Cell-linked-list neighbour search giving CSR neighbour arrays.

Particles are binned into square cells of side radius / REACH; each particle then scans the
(2 REACH + 1)^D surrounding cells once (rows of cells along x are contiguous in the cell order:
one range each), writing into a per-particle buffer. The lists are sorted by particle index
(so matrix rows come out sorted) and exclude the particle itself: the pair relation is
symmetric, so scattering each i into its neighbours' lists in ascending i writes every list
sorted, with no sort (an insertion sort was 40 % of the search; docs/performance.md).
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


#: cells of side radius / REACH: (2 REACH + 1)^D cells cover 2.8 times the disc in 2-D at
#: REACH = 2, against 2.9 ... 9 / pi at 1 (docs/performance.md)
REACH = 2


@nb.njit(cache=True, parallel=True)
def _search(position, radius, cell_size, reach, low, counts, start, order, width):
    """One pass over the cells within ``reach`` of each particle's, into a buffer of ``width``
    per particle, then the CSR arrays by a scatter in ascending particle order.

    Particles are visited in cell order, so neighbouring threads' reads stay in cache. The
    distance test is exact under the swap of i and j, so j is in i's list exactly when i is in
    j's: writing each i into its neighbours' lists, i ascending, gives every list sorted.
    Returns the CSR arrays and the largest count: if that exceeds ``width`` the lists are not
    filled and the caller searches again with a wider buffer.
    """
    n, dim = position.shape
    r2 = radius * radius
    side = 2 * reach + 1
    buffer = np.empty((n, width), dtype=np.uint32)
    count = np.zeros(n, dtype=np.int64)
    for s in nb.prange(n):
        i = order[s]
        found = 0
        cx = int((position[i, 0] - low[0]) / cell_size)
        first, last = max(cx - reach, 0), min(cx + reach, counts[0] - 1)
        for k in range(side ** (dim - 1)):
            c = 0
            stride = counts[0]
            rest = k
            inside = True
            for d in range(1, dim):
                cd = int((position[i, d] - low[d]) / cell_size) + rest % side - reach
                rest //= side
                if cd < 0 or cd >= counts[d]:
                    inside = False
                    break
                c += cd * stride
                stride *= counts[d]
            if not inside:
                continue
            for t in range(start[c + first], start[c + last + 1]):
                j = order[t]
                if j != i and squared_distance(position, i, j) < r2:
                    if found < width:
                        buffer[i, found] = j
                    found += 1
        count[i] = found
    longest = count.max() if n > 0 else 0
    indptr = np.zeros(n + 1, dtype=np.uint32)
    for i in range(n):
        indptr[i + 1] = indptr[i] + min(count[i], width)
    indices = np.empty(indptr[n], dtype=np.uint32)
    if longest > width:
        return indptr, indices, longest
    fill = indptr[:-1].astype(np.int64)
    for i in range(n):
        for a in range(count[i]):
            j = buffer[i, a]
            indices[fill[j]] = i
            fill[j] += 1
    return indptr, indices, longest


def find_neighbors(position: np.ndarray, radius: float) -> Neighbors:
    """All pairs closer than ``radius`` (metres), as sorted CSR lists."""
    if not np.all(np.isfinite(position)):
        raise ValueError("positions contain non-finite values")
    dim = position.shape[1]
    cell_size = radius / REACH
    low, counts, start, order = _bin(position, cell_size)
    if np.prod(counts.astype(np.float64)) / REACH ** dim > 50 * position.shape[0] + 1e6:
        raise ValueError("particles are spread over a far larger region than the case: "
                         f"{counts.tolist()} cells of {cell_size:g} m")
    occupancy = np.diff(start)
    # a list holds at most (2 REACH + 1)^D times the fullest cell; twice the mean keeps the
    # buffer small
    cells = (2 * REACH + 1) ** dim
    bound = cells * int(occupancy.max(initial=0))
    filled = occupancy[occupancy > 0]
    mean = float(filled.mean()) if filled.size else 1.0
    width = max(1, min(bound, 2 * cells * int(np.ceil(mean))))
    indptr, indices, longest = _search(position, radius, cell_size, REACH, low, counts, start,
                                       order, width)
    if longest > width:
        indptr, indices, _ = _search(position, radius, cell_size, REACH, low, counts, start,
                                     order, int(longest))
    return Neighbors(indptr, indices, radius)
