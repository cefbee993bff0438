"""Sparse direct solve (SuperLU), the reference the iterative solvers are checked against."""

import time

import numpy as np
import scipy.sparse.linalg as spla

from ...core.interfaces import LinearSolver, SolveInfo
from ...core.sparse import assembled


class DirectSolver(LinearSolver):
    name = "direct"
    reference = "SuperLU through scipy.sparse.linalg.spsolve"

    def solve(self, matrix, rhs, x0):
        start = time.perf_counter()
        matrix = assembled(matrix)
        x = spla.spsolve(matrix.tocsc(), rhs)
        elapsed = time.perf_counter() - start
        norm_b = np.linalg.norm(rhs) or 1.0
        residual = float(np.linalg.norm(rhs - matrix @ x) / norm_b)
        return x, SolveInfo(1, residual, 0.0, elapsed)
