"""The pressure stage's sparse matrices: a PPE matrix kept as its factors, U^T U + V + diag(d),
and the compiled loops that apply it and find its unanchored rows.

The exact projection's matrix is a Gram product, (1 - epsilon) G^T G + epsilon L: formed, its
stencil reaches two gradient radii and the products cost most of the assembly (26.8 of 38 ms a
step at 4 mm, docs/performance.md); applied from G it costs two passes over G's entries. CG
needs only products, so the matrix is formed only when an AMG hierarchy is rebuilt from it.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp

from .forming import product_sum


@nb.njit(cache=True)
def _inner_product(block, g_indptr, g_indices, g_data, r_indptr, r_indices, r_data, d, x, y):
    """y = (U^T U + V + diag(d)) x. V's rows first, each summed in its index order from d x:
    with no U and d = 0 this is the plain CSR product to the bit. U^T (U x) is one pass over
    U's rows, each read twice while in cache: its dot product with x, then scattered back.

    ``block`` > 1 (at most 3) says U's rows come in groups of that many with one column
    pattern (the gradient's components of one particle): a group's dot products then share
    one pass over its columns and their x, and each row still scatters in turn, so every sum
    is the one-row loop's to the bit (a column met twice in a row, as an image pair can make
    it, gets its additions in the same order)."""
    for row in range(x.size):
        s = d[row] * x[row]
        for k in range(r_indptr[row], r_indptr[row + 1]):
            s += r_data[k] * x[r_indices[k]]
        y[row] = s
    rows = g_indptr.size - 1
    if block == 1:
        for row in range(rows):
            s = 0.0
            for k in range(g_indptr[row], g_indptr[row + 1]):
                s += g_data[k] * x[g_indices[k]]
            if s != 0.0:
                for k in range(g_indptr[row], g_indptr[row + 1]):
                    y[g_indices[k]] += g_data[k] * s
        return
    for first in range(0, rows, block):
        begin, end = g_indptr[first], g_indptr[first + 1]
        width = end - begin
        s0, s1, s2 = 0.0, 0.0, 0.0
        for k in range(begin, end):
            value = x[g_indices[k]]
            s0 += g_data[k] * value
            s1 += g_data[k + width] * value
            if block == 3:
                s2 += g_data[k + 2 * width] * value
        if s0 != 0.0:
            for k in range(begin, end):
                y[g_indices[k]] += g_data[k] * s0
        if s1 != 0.0:
            for k in range(begin, end):
                y[g_indices[k]] += g_data[k + width] * s1
        if block == 3 and s2 != 0.0:
            for k in range(begin, end):
                y[g_indices[k]] += g_data[k + 2 * width] * s2


@nb.njit(cache=True)
def _blocked(indptr, indices, block):
    """Whether the rows come in groups of ``block`` with one column pattern."""
    rows = indptr.size - 1
    if rows % block:
        return False
    for first in range(0, rows, block):
        width = indptr[first + 1] - indptr[first]
        for b in range(1, block):
            if indptr[first + b + 1] - indptr[first + b] != width:
                return False
            offset = indptr[first + b] - indptr[first]
            for k in range(indptr[first], indptr[first + 1]):
                if indices[k + offset] != indices[k]:
                    return False
    return True


@nb.njit(cache=True)
def factored_product(composed, block, t_indptr, t_indices, t_data, g_indptr, g_indices, g_data,
                     r_indptr, r_indices, r_data, d, e, x, y):
    """y = M x for the arrays of :meth:`FactoredMatrix.arrays`; returns x . y. Composed
    (M = T^T A T + diag(e)): T x, A applied, then T^T's scatter."""
    if composed:
        inner = t_indptr.size - 1
        w = np.zeros(inner)
        for row in range(inner):
            s = 0.0
            for k in range(t_indptr[row], t_indptr[row + 1]):
                s += t_data[k] * x[t_indices[k]]
            w[row] = s
        v = np.empty(inner)
        _inner_product(block, g_indptr, g_indices, g_data, r_indptr, r_indices, r_data, d, w,
                       v)
        for c in range(x.size):
            y[c] = e[c] * x[c]
        for row in range(inner):
            if v[row] != 0.0:
                for k in range(t_indptr[row], t_indptr[row + 1]):
                    y[t_indices[k]] += t_data[k] * v[row]
    else:
        _inner_product(block, g_indptr, g_indices, g_data, r_indptr, r_indices, r_data, d, x,
                       y)
    total = 0.0
    for row in range(x.size):
        total += x[row] * y[row]
    return total


@nb.njit(cache=True)
def _transposed_product(indptr, indices, data, values, y):
    """y += U^T values: each row's entries scattered in turn, the sums of scipy's product
    with U.T (a CSC matrix) to the bit, without its conversion."""
    for row in range(indptr.size - 1):
        value = values[row]
        for k in range(indptr[row], indptr[row + 1]):
            y[indices[k]] += data[k] * value


@nb.njit(cache=True)
def _root(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@nb.njit(cache=True)
def _unanchored(block, g_indptr, g_indices, r_indptr, r_indices, anchored, covered):
    """Rows that no chain of couplings (a row of U couples all its columns, an entry of V its
    row and column) links to an ``anchored`` row: union-find over both. Rows of U in groups
    of ``block`` with one pattern couple the same columns: one row of each group is read.
    V's ``covered`` rows couple only columns that one of U's groups couples with the row
    already, so they are not read (a partition does not change by an edge inside a part)."""
    n = anchored.size
    parent = np.arange(n)
    for row in range(0, g_indptr.size - 1, block):
        if g_indptr[row + 1] > g_indptr[row]:
            first = _root(parent, g_indices[g_indptr[row]])
            for k in range(g_indptr[row] + 1, g_indptr[row + 1]):
                other = _root(parent, g_indices[k])
                if other != first:
                    parent[other] = first
    for row in range(n):
        if covered[row]:
            continue
        for k in range(r_indptr[row], r_indptr[row + 1]):
            a, b = _root(parent, row), _root(parent, r_indices[k])
            if a != b:
                parent[b] = a
    reached = np.zeros(n, dtype=np.bool_)
    for row in range(n):
        if anchored[row]:
            reached[_root(parent, row)] = True
    out = np.empty(n, dtype=np.bool_)
    for row in range(n):
        out[row] = not reached[_root(parent, row)]
    return out


def _unsigned(array, unsigned):
    """An index array as ``unsigned``: viewed where the width matches (scipy's are never
    negative), else converted."""
    return (array.view(unsigned) if array.dtype.itemsize == np.dtype(unsigned).itemsize
            else array.astype(unsigned))


class FactoredMatrix:
    """M = U^T U + V + diag(d), kept as its factors, or composed with a transfer T as
    M = T^T (U^T U + V + diag(d)) T + diag(e): a PPE matrix that is a Gram product (the exact
    projection's G^T G) and its Galerkin reduction by the wall and surface extrapolations cost
    several times more to form than to apply, so CG applies them from U and T, and M is formed
    (``tocsr``) only where something needs its entries (an AMG hierarchy's build, a direct
    solve). ``gram`` U: CSR (k, n) or None; ``rest`` V: CSR (n, n); ``diagonal_part`` d: (n,);
    ``transfer`` T: CSR (n, m) or None; ``outer_diagonal`` e: (m,).

    ``surrogate_scale`` s, where given, says that S = T^T (s V + diag d) T + diag e is a sparse
    matrix close to M in spectrum (the exact projection's V is epsilon times the Laplacian PPE,
    s = 1 / epsilon): a preconditioner built from S (``surrogate``) costs a fraction of one
    built from M, whose Gram part couples every pair within twice the gradient's reach."""

    def __init__(self, gram, rest, diagonal_part=None, transfer=None, outer_diagonal=None,
                 surrogate_scale=None, gram_diagonal=None, gram_block=1, check_block=True,
                 rest_diagonal=None, covered=None):
        self.surrogate_scale = None if surrogate_scale is None else float(surrogate_scale)
        self.rest = sp.csr_matrix(rest)
        n = self.rest.shape[0]
        # V's diagonal, read by the diagonal, its estimate and the band's pull each step:
        # kept (V changes only by add_rest), given by a reduction of this matrix
        self._rest_diagonal = None if rest_diagonal is None else np.asarray(rest_diagonal)
        # rows of V whose couplings all lie inside one of U's groups that holds the row (the
        # exact projection's Laplacian rows of the fluid: its pairs are within the gradient's
        # reach): the floating-group search need not read them. None: every row is read
        self.covered = None if covered is None else np.asarray(covered, dtype=np.bool_)
        if self.covered is not None and self.covered.shape != (n,):
            raise ValueError(f"covered has shape {self.covered.shape}, not ({n},)")
        if gram is not None:
            gram = sp.csr_matrix(gram)
            if gram.shape[1] != n:
                raise ValueError(f"U has {gram.shape[1]} columns, V {n}")
        self.gram = gram
        # rows of U in groups of one column pattern (a particle's gradient components): the
        # product reads each group's columns once. Checked (a wrong claim would be wrong sums)
        # unless the caller's loop makes the groups by construction (``check_block=False``:
        # the exact projection's Gram rows, whose test checks them; a reduction of this U)
        self.gram_block = int(gram_block)
        if self.gram_block != 1:
            if gram is None or self.gram_block not in (2, 3) or (check_block and not _blocked(
                    gram.indptr, gram.indices, self.gram_block)):
                raise ValueError(f"U's rows are not in groups of {gram_block} with one column "
                                 "pattern")
        # U^T U's diagonal, the squared column sums of U: given by the loop that built U (which
        # sums them in U's entry order, as a bincount over U would), or summed once when asked
        if gram is None or gram_diagonal is None:
            self._gram_diagonal = None
        else:
            self._gram_diagonal = np.asarray(gram_diagonal, dtype=np.float64)
            if self._gram_diagonal.shape != (n,):
                raise ValueError(f"U^T U's diagonal has shape {self._gram_diagonal.shape}, "
                                 f"not ({n},)")
        self.diagonal_part = (np.zeros(n) if diagonal_part is None
                              else np.asarray(diagonal_part, dtype=np.float64).copy())
        if transfer is not None:
            transfer = sp.csr_matrix(transfer)
            if transfer.shape[0] != n:
                raise ValueError(f"T has {transfer.shape[0]} rows, V {n}")
        self.transfer = transfer
        m = n if transfer is None else transfer.shape[1]
        self.shape = (m, m)
        self.outer_diagonal = (np.zeros(m) if outer_diagonal is None
                               else np.asarray(outer_diagonal, dtype=np.float64).copy())
        self._assembled = None

    @classmethod
    def of(cls, matrix) -> "FactoredMatrix":
        """``matrix`` itself when factored, else a CSR matrix as M = V."""
        return matrix if isinstance(matrix, cls) else cls(None, matrix)

    def _inner(self, x):
        y = self.rest @ x + self.diagonal_part * x
        if self.gram is not None:
            y += self.gram.T @ (self.gram @ x)
        return y

    def __matmul__(self, x):
        x = np.asarray(x, dtype=np.float64)
        if self.transfer is None:
            return self._inner(x)
        return self.transfer.T @ self._inner(self.transfer @ x) + self.outer_diagonal * x

    def diagonal(self) -> np.ndarray:
        """M's diagonal (composed: from M formed, which costs what forming costs)."""
        if self.transfer is not None:
            return self.tocsr().diagonal()
        d = self.rest_diagonal() + self.diagonal_part
        if self.gram is not None:
            d += self.gram_diagonal()
        return d

    def diagonal_estimate(self) -> np.ndarray:
        """diag(T^T diag(V + d + U^T U) T) + e: M's diagonal in each column of T with one
        entry (every row the extrapolations do not reach; a column they do reach misses the
        couplings between its rows), from what is kept (U^T U's diagonal by the Gram loop,
        V's by scipy), without forming M."""
        inner = self.rest_diagonal() + self.diagonal_part
        if self.gram is not None:
            inner = inner + self.gram_diagonal()
        return self._through_transfer(inner) + self.outer_diagonal

    def _through_transfer(self, values) -> np.ndarray:
        """diag(T^T diag(values) T) (values itself without T)."""
        if self.transfer is None:
            return np.asarray(values, dtype=np.float64).copy()
        t = self.transfer
        rows = np.repeat(np.arange(t.shape[0]), np.diff(t.indptr))
        return np.bincount(t.indices, weights=t.data**2 * values[rows], minlength=self.shape[0])

    def gram_diagonal(self) -> np.ndarray:
        """U^T U's diagonal (zeros without U); kept, since U never changes."""
        if self.gram is None:
            return np.zeros(self.rest.shape[0])
        if self._gram_diagonal is None:
            self._gram_diagonal = np.bincount(self.gram.indices, weights=self.gram.data**2,
                                              minlength=self.rest.shape[0])
        return self._gram_diagonal

    def rest_diagonal(self) -> np.ndarray:
        """V's diagonal (kept until V changes)."""
        if self._rest_diagonal is None:
            self._rest_diagonal = self.rest.diagonal()
        return self._rest_diagonal

    def rest_changed(self) -> None:
        """Forget what was read from V (for a caller that changed V's entries in place)."""
        self._rest_diagonal = None
        self._assembled = None

    def add_rest(self, matrix) -> None:
        """V += ``matrix`` (CSR, V's shape), on a matrix not yet composed with a transfer."""
        if self.transfer is not None:
            raise ValueError("add_rest on a composed matrix: add before the reduction")
        self.rest = (self.rest + sp.csr_matrix(matrix)).tocsr()
        self.covered = None  # the added couplings are not known to lie inside U's groups
        self.rest_changed()

    def add_diagonal(self, values) -> None:
        if self.transfer is None:
            self.diagonal_part = self.diagonal_part + values
        else:
            self.outer_diagonal = self.outer_diagonal + values
        self._assembled = None

    def tocsr(self) -> sp.csr_matrix:
        """M formed, sorted (kept until the factors change)."""
        if self._assembled is None:
            matrix = self.rest.copy()
            if np.any(self.diagonal_part):
                matrix = (matrix + sp.diags(self.diagonal_part)).tocsr()
            # the Gram part by the compiled products (core/forming.py), scipy's bits
            if self.transfer is not None:
                matrix = (self.transfer.T.tocsr() @ (matrix @ self.transfer)).tocsr()
                if self.gram is not None:
                    reduced_gram = product_sum(self.gram, self.transfer, ordered=False)
                    matrix = product_sum(reduced_gram.T.tocsr(), reduced_gram, beside=matrix,
                                         outer=self.outer_diagonal)
                elif np.any(self.outer_diagonal):
                    matrix = (matrix + sp.diags(self.outer_diagonal)).tocsr()
            elif self.gram is not None:
                matrix = product_sum(self.gram.T.tocsr(), self.gram, beside=matrix)
            matrix.sort_indices()
            self._assembled = matrix
        return self._assembled

    def toarray(self) -> np.ndarray:
        return self.tocsr().toarray()

    def surrogate(self) -> sp.csr_matrix | None:
        """S formed and sorted (None where the matrix offers none: use M)."""
        if self.surrogate_scale is None or self.gram is None:
            return None
        return FactoredMatrix(None, self.rest * self.surrogate_scale, self.diagonal_part,
                              self.transfer, self.outer_diagonal).tocsr()

    def gram_transposed(self, values) -> np.ndarray:
        """U^T ``values`` (one value per row of U) by a compiled scatter: ``gram.T @ values``
        to the bit."""
        _, _, _, _, _, g_indptr, g_indices, g_data, *_ = self.arrays()
        y = np.zeros(self.rest.shape[0])
        _transposed_product(g_indptr, g_indices, g_data,
                            np.ascontiguousarray(values, dtype=np.float64), y)
        return y

    def product(self, x) -> np.ndarray:
        """M x by the compiled loop the CG applies M with (``@``'s sums to round-off, without
        scipy's temporaries and calls: one pass where ``@`` makes five)."""
        y = np.empty(self.shape[0])
        factored_product(*self.arrays(), np.ascontiguousarray(x, dtype=np.float64), y)
        return y

    def arrays(self):
        """(composed, U's row block, T's, U's and V's indptr, indices, data, d, e) for the
        compiled loops, every index array of one unsigned type (one compiled signature)."""
        m = self.shape[0]
        gram = self.gram if self.gram is not None else sp.csr_matrix((0, self.rest.shape[0]))
        transfer = self.transfer if self.transfer is not None else sp.csr_matrix((0, m))
        big = max(gram.nnz, self.rest.nnz, transfer.nnz) >= 2**31
        unsigned = np.uint64 if big else np.uint32
        arrays = [self.transfer is not None, self.gram_block if self.gram is not None else 1]
        for matrix in (transfer, gram, self.rest):
            arrays += [_unsigned(matrix.indptr, unsigned), _unsigned(matrix.indices, unsigned),
                       matrix.data.astype(np.float64, copy=False)]
        return (*arrays, self.diagonal_part, self.outer_diagonal)

    def unanchored(self, anchored) -> np.ndarray:
        """Rows that no chain of couplings links to an ``anchored`` row."""
        if self.transfer is not None:
            return FactoredMatrix(None, self.tocsr()).unanchored(anchored)
        _, block, _, _, _, g_indptr, g_indices, _, r_indptr, r_indices, _, _, _ = self.arrays()
        covered = (np.zeros(self.rest.shape[0], dtype=np.bool_) if self.covered is None
                   else self.covered)
        return _unanchored(block, g_indptr, g_indices, r_indptr, r_indices,
                           np.asarray(anchored, dtype=np.bool_), covered)

    def reduced(self, transfer) -> "FactoredMatrix":
        """T^T M T: composed with T where M has a Gram factor (nothing formed); a plain matrix
        is reduced by scipy's products, as before the factoring (to the bit)."""
        if self.transfer is not None:  # not met in the pressure stage: formed, then reduced
            return FactoredMatrix(None, self.tocsr()).reduced(transfer)
        if self.gram is not None:
            return FactoredMatrix(self.gram, self.rest, self.diagonal_part, transfer,
                                  surrogate_scale=self.surrogate_scale,
                                  gram_diagonal=self._gram_diagonal, gram_block=self.gram_block,
                                  check_block=False, rest_diagonal=self._rest_diagonal)
        rest = self.rest
        if np.any(self.diagonal_part):
            rest = (rest + sp.diags(self.diagonal_part)).tocsr()
        rest = (transfer.T.tocsr() @ (rest @ transfer)).tocsr()
        rest.sort_indices()
        return FactoredMatrix(None, rest)


def assembled(matrix) -> sp.csr_matrix:
    """A PPE matrix as CSR, formed from its factors where it is a :class:`FactoredMatrix`."""
    return matrix.tocsr() if isinstance(matrix, FactoredMatrix) else sp.csr_matrix(matrix)


@nb.njit(cache=True, parallel=True)
def _filter_counts(indptr, indices, data, threshold):
    """Each row's diagonal and how many entries it keeps (its diagonal always: the dropped
    couplings land on it)."""
    n = indptr.size - 1
    diagonal = np.zeros(n)
    for r in nb.prange(n):
        for k in range(indptr[r], indptr[r + 1]):
            if indices[k] == r:
                diagonal[r] = data[k]
    counts = np.zeros(n, dtype=np.int64)
    for r in nb.prange(n):
        kept = 0
        own = False
        for k in range(indptr[r], indptr[r + 1]):
            c = indices[k]
            if c == r:
                own = True
            elif abs(data[k]) < threshold * np.sqrt(abs(diagonal[r] * diagonal[c])):
                continue
            kept += 1
        counts[r] = kept + (0 if own else 1)
    return diagonal, counts


@nb.njit(cache=True, parallel=True)
def _filter_fill(indptr, indices, data, threshold, diagonal, out_indptr, out_indices,
                 out_data):
    """The kept entries in their (sorted) order, a missing diagonal in its place; the
    diagonal plus what its row dropped, summed in the row's order."""
    n = indptr.size - 1
    for r in nb.prange(n):
        fill = out_indptr[r]
        dropped = 0.0
        own = -1
        for k in range(indptr[r], indptr[r + 1]):
            c = indices[k]
            if c != r and abs(data[k]) < threshold * np.sqrt(abs(diagonal[r] * diagonal[c])):
                dropped += data[k]
                continue
            if own < 0 and c > r:  # no stored diagonal: its place in the sorted row
                out_indices[fill] = r
                out_data[fill] = 0.0
                own = fill
                fill += 1
            if c == r:
                own = fill
            out_indices[fill] = c
            out_data[fill] = data[k]
            fill += 1
        if own < 0:
            out_indices[fill] = r
            out_data[fill] = 0.0
            own = fill
        out_data[own] += dropped


def filtered(matrix: sp.csr_matrix, threshold: float) -> sp.csr_matrix:
    """The matrix without its weak couplings (|a_ij| < threshold sqrt(|a_ii a_jj|), a symmetric
    test), each row's dropped entries added to its diagonal so that row sums stay: a sparser
    matrix to build an AMG hierarchy from that keeps the strong part of the operator and what
    it does to smooth fields."""
    matrix = sp.csr_matrix(matrix)
    matrix.sort_indices()
    unsigned = np.uint32 if matrix.indices.dtype.itemsize == 4 else np.uint64
    indptr, indices = _unsigned(matrix.indptr, unsigned), _unsigned(matrix.indices, unsigned)
    data = matrix.data.astype(np.float64, copy=False)
    diagonal, counts = _filter_counts(indptr, indices, data, float(threshold))
    signed = np.int32 if unsigned is np.uint32 else np.int64
    out_indptr = np.zeros(matrix.shape[0] + 1, dtype=signed)
    np.cumsum(counts, out=out_indptr[1:])
    out_indices = np.empty(out_indptr[-1], dtype=signed)
    out_data = np.empty(out_indptr[-1])
    _filter_fill(indptr, indices, data, float(threshold), diagonal, out_indptr.view(unsigned),
                 out_indices.view(unsigned), out_data)
    out = sp.csr_matrix((out_data, out_indices, out_indptr), shape=matrix.shape)
    out.has_sorted_indices = True
    return out
