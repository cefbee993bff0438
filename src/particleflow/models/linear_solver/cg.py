"""Conjugate gradients with a Jacobi (diagonal) preconditioner."""

import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ...core.interfaces import LinearSolver, SolveInfo
from ...core.params import Param


class CG(LinearSolver):
    name = "cg"
    reference = "Hestenes & Stiefel 1952; scipy.sparse.linalg.cg"
    params = {
        "tolerance": Param(1e-8, "relative residual ||b - Ax|| / ||b||", low=0.0, low_open=True),
        "max_iterations": Param(5000, "CG iteration limit", kind=int, low=1),
        "jacobi": Param(True, "scale by the inverse diagonal", kind=bool),
    }

    def solve(self, matrix, rhs, x0):
        start = time.perf_counter()
        preconditioner = sp.diags(1.0 / matrix.diagonal()) if self.jacobi else None
        count = [0]

        def counter(_):
            count[0] += 1

        x, _ = spla.cg(matrix, rhs, x0=x0, rtol=self.tolerance, atol=0.0,
                       maxiter=self.max_iterations, M=preconditioner, callback=counter)
        elapsed = time.perf_counter() - start
        norm_b = np.linalg.norm(rhs) or 1.0
        residual = float(np.linalg.norm(rhs - matrix @ x) / norm_b)
        return x, SolveInfo(count[0], residual, 0.0, elapsed)
