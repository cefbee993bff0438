"""CG preconditioned by pyamg smoothed aggregation."""

import time

import numpy as np
import pyamg

from ...core.interfaces import LinearSolver, SolveInfo
from ...core.params import Param


class AmgCG(LinearSolver):
    """Conjugate gradients with one smoothed-aggregation V-cycle as the preconditioner,
    warm-started from the last pressure. The hierarchy is rebuilt every step (the matrix changes
    size and order as particles move)."""

    name = "amg-cg"
    reference = "Vanek, Mandel & Brezina 1996 (smoothed aggregation); pyamg (Bell, Olson, Schroder)"
    params = {
        "tolerance": Param(1e-8, "relative residual ||b - Ax|| / ||b||", low=0.0, low_open=True),
        "max_iterations": Param(500, "CG iteration limit", kind=int, low=1),
    }

    def solve(self, matrix, rhs, x0):
        start = time.perf_counter()
        hierarchy = pyamg.smoothed_aggregation_solver(matrix, symmetry="symmetric",
                                                      max_coarse=50)
        setup = time.perf_counter() - start
        residuals = []
        x = hierarchy.solve(rhs, x0=x0, tol=self.tolerance, maxiter=self.max_iterations,
                            accel="cg", residuals=residuals)
        solve = time.perf_counter() - start - setup
        norm_b = np.linalg.norm(rhs) or 1.0
        residual = float(np.linalg.norm(rhs - matrix @ x) / norm_b)
        return x, SolveInfo(max(len(residuals) - 1, 0), residual, setup, solve)
