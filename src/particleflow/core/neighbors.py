"""Cell-linked-list neighbour search giving CSR neighbour arrays.

Particles are binned into square cells of side radius / REACH; each particle then scans the
(2 REACH + 1)^D surrounding cells once (rows of cells along x are contiguous in the cell order:
one range each), writing into a per-particle buffer. The lists are sorted by particle index
(so matrix rows come out sorted) and exclude the particle itself: the pair relation is
symmetric, so scattering each i into its neighbours' lists in ascending i writes every list
sorted, with no sort (an insertion sort was 40 % of the search; docs/performance.md).

:class:`SkinLists` searches a skin farther and serves later steps by cutting those lists to the
radius at their positions, until a particle has moved half the skin: the same lists as a
search there, for about 40 % of its cost.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np

from .loops import squared_distance


@dataclass
class Neighbors:
    """CSR neighbour lists: the neighbours of i are ``indices[indptr[i]:indptr[i + 1]]``.

    Both arrays are uint32: with unsigned indices numba drops the wrap-around handling it adds
    to every signed array access, which made the pair loops markedly faster
    (docs/performance.md); 2^32 pairs are far beyond one machine's cases.

    ``position`` is a copy of the positions the lists were found at (None where unknown, as
    after a restart): :meth:`within` needs it."""

    indptr: np.ndarray
    indices: np.ndarray
    radius: float
    position: np.ndarray | None = field(default=None, repr=False)
    _within: dict = field(default_factory=dict, repr=False, compare=False)

    def of(self, i: int) -> np.ndarray:
        return self.indices[self.indptr[i]:self.indptr[i + 1]]

    def within(self, radius: float, position: np.ndarray) -> "Neighbors":
        """Lists that hold every pair closer than ``radius`` at ``position``, in these lists'
        order, and fewer others: a kept cut (the search's inner lists) whose radius reaches
        ``radius`` plus twice the largest move since the search; where the positions are
        the search's and no kept cut does, the lists cut to ``radius`` (kept); else these
        lists.

        Every pair loop skips the pairs at r >= re by the same test (``squared_distance(...)
        < re * re``), so a loop with cut-off re reaches the same pairs in the same order in
        any such list: the same sums to the bit, minus the pairs it would skip (a 2.1 l0 loop
        skipped nearly half of the 2.8 l0 lists, at a mispredicted branch each). Positions
        move between searches (a collision moves a few particles; the next step's explicit
        stage uses these lists): a pair closer than re now was closer than re + 2 d at the
        search, d the largest move, so a cut that reaches that far still holds it."""
        if radius >= self.radius or self.position is None or (
                position.shape != self.position.shape):
            return self
        moved = _largest_move(position, self.position) if position is not self.position \
            else 0.0
        if not moved < self.radius:  # NaN positions, or moved past any cut's use
            return self
        # the move's reach, with room for the rounding of the loops' squared distances
        reach = radius if moved == 0.0 else (radius + 2.0 * moved) * (1.0 + 1e-9)
        kept = [key for key in self._within if key >= reach]
        if kept:
            return self._within[min(kept)]
        if moved > 0.0:
            return self
        key = float(radius)
        indptr, indices, _, _ = _cut(self.indptr, self.indices, self.position, key * key,
                                      0.0)
        cut = Neighbors(indptr, indices, key, self.position)
        self._within[key] = cut
        return cut


@nb.njit(cache=True)
def _largest_move(position, searched):
    """The largest distance a particle lies from where the search found it (NaN where a
    position is not finite)."""
    largest = 0.0
    for i in range(position.shape[0]):
        total = 0.0
        for d in range(position.shape[1]):
            step = position[i, d] - searched[i, d]
            total += step * step
        if total != total:
            return np.nan
        if total > largest:
            largest = total
    return np.sqrt(largest)


@nb.njit(cache=True, parallel=True)
def _cut(indptr, indices, position, radius_squared, inner_squared):
    """The entries with squared_distance < radius_squared, each row in its order, and of
    those the ones with squared_distance < inner_squared (none where it is <= 0), the same
    way: the search's two pairs of CSR arrays, to the bit, from any lists that hold them.

    No branch on a distance: whether a pair is kept is about as likely as not at the inner
    radius, and a mispredicted branch a pair cost more than the distance. Every entry is
    written at the row's fill point, which only a kept one advances (the next entry
    overwrites the others); the writes stop at the row's end, so no thread writes into
    another's rows."""
    n = indptr.size - 1
    counts = np.zeros(n, dtype=np.int64)
    inner_counts = np.zeros(n, dtype=np.int64)
    for i in nb.prange(n):
        kept, close = 0, 0
        for k in range(indptr[i], indptr[i + 1]):
            distance2 = squared_distance(position, i, indices[k])
            kept += distance2 < radius_squared
            close += distance2 < inner_squared
        counts[i] = kept
        inner_counts[i] = close
    out_indptr = np.zeros(n + 1, dtype=np.uint32)
    inner_indptr = np.zeros(n + 1, dtype=np.uint32)
    for i in range(n):
        out_indptr[i + 1] = out_indptr[i] + counts[i]
        inner_indptr[i + 1] = inner_indptr[i] + inner_counts[i]
    out_indices = np.empty(out_indptr[n], dtype=np.uint32)
    inner_indices = np.empty(inner_indptr[n], dtype=np.uint32)
    for i in nb.prange(n):
        fill, end = np.int64(out_indptr[i]), np.int64(out_indptr[i + 1])
        inner_fill, inner_end = np.int64(inner_indptr[i]), np.int64(inner_indptr[i + 1])
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            distance2 = squared_distance(position, i, j)
            if fill < end:
                out_indices[fill] = j
            fill += distance2 < radius_squared
            if inner_fill < inner_end:
                inner_indices[inner_fill] = j
            inner_fill += distance2 < inner_squared
    return out_indptr, out_indices, inner_indptr, inner_indices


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


#: marks a buffered neighbour that is also within the inner radius (indices stay below 2^31)
_INNER = np.uint32(1 << 31)


@nb.njit(cache=True, parallel=True)
def _search(position, radius, inner, cell_size, reach, low, counts, start, order, width):
    """One pass over the cells within ``reach`` of each particle's, into a buffer of ``width``
    per particle, then the CSR arrays by a scatter in ascending particle order; the pairs
    also closer than ``inner`` (0: none) into a second pair of CSR arrays the same way.

    Particles are visited in cell order, so neighbouring threads' reads stay in cache. The
    distance test is exact under the swap of i and j, so j is in i's list exactly when i is in
    j's: writing each i into its neighbours' lists, i ascending, gives every list sorted.
    The inner lists are those of :meth:`Neighbors.within` to the bit (the same distance test
    against inner * inner), at the cost of a comparison and a second scatter, where cutting
    the lists afterwards repeated the distances of every pair.
    Returns the CSR arrays and the largest count: if that exceeds ``width`` the lists are not
    filled and the caller searches again with a wider buffer.
    """
    n, dim = position.shape
    r2 = radius * radius
    inner2 = inner * inner
    side = 2 * reach + 1
    buffer = np.empty((n, width), dtype=np.uint32)
    count = np.zeros(n, dtype=np.int64)
    inner_count = np.zeros(n, dtype=np.int64)
    for s in nb.prange(n):
        i = order[s]
        found = 0
        close = 0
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
                if j == i:
                    continue
                # no branch on the distance (as in _cut): each candidate is written at the
                # fill point, which only a neighbour advances
                distance2 = squared_distance(position, i, j)
                close_pair = distance2 < inner2
                if found < width:
                    buffer[i, found] = np.uint32(j) | (np.uint32(close_pair) << np.uint32(31))
                found += distance2 < r2
                close += close_pair
        count[i] = found
        inner_count[i] = close
    longest = count.max() if n > 0 else 0
    indptr = np.zeros(n + 1, dtype=np.uint32)
    inner_indptr = np.zeros(n + 1, dtype=np.uint32)
    for i in range(n):
        indptr[i + 1] = indptr[i] + min(count[i], width)
        inner_indptr[i + 1] = inner_indptr[i] + inner_count[i]
    indices = np.empty(indptr[n], dtype=np.uint32)
    inner_indices = np.empty(inner_indptr[n], dtype=np.uint32)
    if longest > width:
        return indptr, indices, inner_indptr, inner_indices, longest
    fill = indptr[:-1].astype(np.int64)
    inner_fill = inner_indptr[:-1].astype(np.int64)
    every = ~_INNER
    for i in range(n):
        for a in range(count[i]):
            mark = buffer[i, a]
            j = mark & every
            indices[fill[j]] = i
            fill[j] += 1
            if mark & _INNER:
                inner_indices[inner_fill[j]] = i
                inner_fill[j] += 1
    return indptr, indices, inner_indptr, inner_indices, longest


def find_neighbors(position: np.ndarray, radius: float, inner: float = 0.0) -> Neighbors:
    """All pairs closer than ``radius`` (metres), as sorted CSR lists; with ``inner``, a
    smaller radius (0: none), also those closer than it, kept as :meth:`Neighbors.within` of
    it."""
    if not np.all(np.isfinite(position)):
        raise ValueError("positions contain non-finite values")
    if position.shape[0] >= 2**31:
        raise ValueError(f"{position.shape[0]} particles: the lists hold indices below 2^31")
    cut = float(inner) if 0.0 < inner < radius else 0.0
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
    found = _search(position, radius, cut, cell_size, REACH, low, counts, start, order, width)
    if found[-1] > width:
        found = _search(position, radius, cut, cell_size, REACH, low, counts, start, order,
                        int(found[-1]))
    indptr, indices, inner_indptr, inner_indices, _ = found
    copy = position.copy()
    neighbors = Neighbors(indptr, indices, radius, copy)
    if cut:
        neighbors._within[cut] = Neighbors(inner_indptr, inner_indices, cut, copy)
    return neighbors


class SkinLists:
    """Neighbour lists that are searched at ``radius + skin`` and reused while they can be:
    each call returns the lists :func:`find_neighbors` would find at the positions it is
    given (the same entries in the same order, the inner lists too), cut from the kept
    skin lists where no particle has moved more than about half the skin since their
    search, searched anew (and kept) where one has.

    A pair closer than ``radius`` now was closer than ``radius + 2 d`` at the search, d the
    largest move since, so the kept lists hold it while ``radius + 2 d`` is within their
    reach; they are sorted like every search's, so the cut keeps the search's order and
    every sum over the lists is the one over a fresh search's, to the bit. A skin of 0
    searches every call. ``searches`` and ``calls`` count what happened."""

    def __init__(self, skin: float = 0.0):
        if not skin >= 0.0:
            raise ValueError(f"a neighbour skin is a length >= 0, not {skin}")
        self.skin = float(skin)
        self.searches = 0
        self.calls = 0
        self._kept: Neighbors | None = None

    def forget(self) -> None:
        """Drop the kept lists (the particles were renumbered or removed)."""
        self._kept = None

    def _usable(self, position: np.ndarray, radius: float) -> bool:
        kept = self._kept
        if kept is None or kept.position.shape != position.shape or not (
                radius < kept.radius):
            return False
        moved = _largest_move(position, kept.position)
        # room for the rounding of the squared distances, as in Neighbors.within
        return bool((radius + 2.0 * moved) * (1.0 + 1e-9) < kept.radius)  # False for NaN

    def find(self, position: np.ndarray, radius: float, inner: float = 0.0) -> Neighbors:
        """The lists of :func:`find_neighbors` ``(position, radius, inner)``."""
        self.calls += 1
        if self.skin <= 0.0:
            self.searches += 1
            return find_neighbors(position, radius, inner)
        if not self._usable(position, radius):
            self.searches += 1
            self._kept = find_neighbors(position, radius + self.skin)
        cut = float(inner) if 0.0 < inner < radius else 0.0
        kept = self._kept
        indptr, indices, inner_indptr, inner_indices = _cut(
            kept.indptr, kept.indices, position, radius * radius, cut * cut)
        copy = position.copy()
        neighbors = Neighbors(indptr, indices, radius, copy)
        if cut:
            neighbors._within[cut] = Neighbors(inner_indptr, inner_indices, cut, copy)
        return neighbors
