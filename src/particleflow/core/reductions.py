"""Dot products and norms summed in an order fixed by the length alone.

numpy's ``np.dot`` of two vectors, and numba's, call the BLAS ``ddot`` of whichever OpenBLAS
is loaded; above about 10,000 entries OpenBLAS splits the sum between its threads, so the
result rounds differently with one BLAS thread than with two. A solver's dot products steer
its iterates, so at 4 mm (12,400 PPE rows) a run's pressure then depended on how many BLAS
threads the process happened to have: a checkpoint restored in a process whose BLAS was not
limited went on 1 ulp away from the run that wrote it (docs/reliability.md, "A resumed run
repeats the uninterrupted one"). These loops sum in four interleaved partial sums combined in
one order: the same bits at any thread count, on any BLAS, at about BLAS speed for these sizes.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def ordered_dot(a, b):
    """sum_i a_i b_i, as ((s0 + s1) + (s2 + s3)) of the four partial sums over i mod 4."""
    n = a.size
    s0 = s1 = s2 = s3 = 0.0
    stop = n - n % 4
    for i in range(0, stop, 4):
        s0 += a[i] * b[i]
        s1 += a[i + 1] * b[i + 1]
        s2 += a[i + 2] * b[i + 2]
        s3 += a[i + 3] * b[i + 3]
    for i in range(stop, n):
        s0 += a[i] * b[i]
    return (s0 + s1) + (s2 + s3)


@nb.njit(cache=True)
def ordered_norm(a):
    """||a||_2 from :func:`ordered_dot` (no BLAS)."""
    return np.sqrt(ordered_dot(a, a))


@nb.njit(cache=True)
def relative_residual_norm(rhs, product):
    """||rhs - product|| / ||rhs|| (1 in the denominator for a zero rhs), in a fixed order."""
    difference = rhs - product
    norm_b = ordered_norm(rhs)
    return ordered_norm(difference) / (norm_b if norm_b > 0.0 else 1.0)
