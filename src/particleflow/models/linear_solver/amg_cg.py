"""CG preconditioned by pyamg smoothed aggregation."""

import functools
import time
from contextlib import contextmanager

import numpy as np
import pyamg
from threadpoolctl import ThreadpoolController

from ...core.interfaces import LinearSolver, SolveInfo
from ...core.params import Param
from ...core.reductions import relative_residual_norm
from ...core.sparse import FactoredMatrix, assembled, filtered
from .vcycle import flatten, vcycle_cg


@contextmanager
def _seeded_global_random(seed: int = 20150204):
    """pyamg estimates the prolongation smoother's spectral radius from a start vector drawn
    from numpy's global generator, so two runs of one case differed from the first step on.
    A fixed seed makes runs repeat to the last bit; the caller's generator state is restored.
    (Bounding the radius by row sums instead, pyamg's "local" weighting, is also repeatable but
    needs more iterations: docs/performance.md, "Notes of each speed change".)"""
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(saved)


@functools.cache
def _blas_controller() -> ThreadpoolController:
    """One controller, made at the first build: finding the libraries costs 1.3 ms."""
    return ThreadpoolController()


def _one_blas_thread():
    """BLAS held to one thread (the libraries loaded by the first build, pyamg's among them)."""
    return _blas_controller().limit(limits=1, user_api="blas")


def _checked_matrix(arrays: dict) -> dict:
    """A checkpoint's matrix, checked before pyamg sees it (ValueError if it is not a square
    CSR matrix of finite values with a whole-number age)."""
    def integer(name):
        value = arrays.get(name)
        if value is None or np.ndim(value) != 0 or np.asarray(value).dtype.kind not in "iu":
            raise ValueError(f"the linear solver's {name} is not a whole number")
        return int(value)

    keys = ("indptr", "indices", "data", "shape")
    if any(key not in arrays for key in keys):
        raise ValueError("the linear solver's matrix is incomplete")
    indptr, indices, data, shape = (np.asarray(arrays[key]) for key in keys)
    if shape.shape != (2,) or shape.dtype.kind not in "iu" or shape[0] != shape[1] \
            or shape[0] < 1:
        raise ValueError("the linear solver's matrix is not square")
    n = int(shape[0])
    if (indptr.shape != (n + 1,) or indptr.dtype.kind not in "iu" or indices.ndim != 1
            or indices.dtype.kind not in "iu" or data.shape != indices.shape
            or data.dtype.kind != "f" or int(indptr[0]) != 0 or int(indptr[-1]) != indices.size
            or np.any(np.diff(indptr.astype(np.int64)) < 0)
            or (indices.size and (int(indices.min()) < 0 or int(indices.max()) >= n))
            or not np.all(np.isfinite(data))):
        raise ValueError("the linear solver's matrix is not a CSR matrix of this size")
    age, fresh = integer("age"), integer("fresh_iterations")
    # checkpoints written before the cost rule kept no sum: the fresh count times the age
    cycle = integer("cycle_iterations") if "cycle_iterations" in arrays else fresh * age
    return {"indptr": indptr, "indices": indices, "data": data, "shape": (n, n),
            "age": age, "fresh_iterations": fresh, "cycle_iterations": cycle}


def _relative_residual(matrix, rhs, x) -> float:
    """||b - M x|| / ||b||, M applied by the compiled product the CG uses."""
    product = FactoredMatrix.of(matrix).product(x)
    return float(relative_residual_norm(np.ascontiguousarray(rhs, dtype=np.float64), product))


class AmgCG(LinearSolver):
    """Conjugate gradients with one smoothed-aggregation V-cycle as the preconditioner,
    warm-started from the last pressure.

    The PPE keeps its size and order from step to step (Dirichlet rows stay in place), so a
    hierarchy built at one step still preconditions the next ones well: with ``reuse_steps`` = K
    it is rebuilt every K steps, and sooner when the iteration count grows past
    ``regrow_ratio`` times the count right after the last rebuild (``rebuild_rule = "regrow"``),
    or, with ``rebuild_rule = "cost"``, once a solve costs more than the hierarchy's average cost
    per solve so far, its build counted as ``rebuild_cost`` CG iterations (the rule of
    :meth:`_rebuild_pays`; measured in docs/performance.md, "Forming the matrix in compiled
    loops, and when to rebuild the hierarchy": -3 % at 8 mm, nothing at 4 mm, so not the
    default). Any SPD preconditioner leaves the solution (to ``tolerance``) unchanged; only
    the iteration count moves. A
    :class:`~particleflow.core.sparse.FactoredMatrix` is applied from its factors and formed
    only when the hierarchy is rebuilt.

    ``cycle = "compiled"`` applies the hierarchy with this package's compiled CG and V-cycle
    (vcycle.py; the same cycle as pyamg's to round-off, and cheaper: docs/performance.md, "A
    compiled V-cycle"); ``"pyamg"`` uses pyamg's own Python CG and cycle, kept for comparison.

    The hierarchy is built from the PPE matrix without its weak couplings (``hierarchy_from =
    "filtered"``: entries below ``filter_threshold`` sqrt(a_ii a_jj) lumped into the diagonal,
    21 entries a row against the exact projection's 71 at 4 mm): in the violent stage 10
    CG iterations against the Laplacian surrogate's 24, at a fifth more per iteration; a rebuild
    forms the matrix, so it costs several times the surrogate's, and the default reuses a
    hierarchy for 30 solves (docs/performance.md, "The hierarchy from the filtered PPE"). A
    filtered matrix can lose its definiteness where negative couplings are lumped; a solve that
    does not converge with it is repeated with the surrogate's hierarchy (``fallbacks`` counts
    them). ``"surrogate"`` builds from the sparse surrogate the PPE matrix offers (the exact
    projection's Laplacian PPE, 13 entries a row): two to three times the iterations of the
    matrix's own hierarchy, each a fifth of the cost, and cheap rebuilds (docs/performance.md,
    "The hierarchy built from the Laplacian PPE"); ``"matrix"`` from the PPE matrix itself.

    Each level smooths with one forward Gauss-Seidel sweep before the coarse correction and one
    backward sweep after (``sweeps = "one-each-way"``; ``"symmetric"``, pyamg's default, sweeps
    both ways on each side): in the violent stage the same iterations within one, at four
    fifths of the cost (docs/performance.md, "One Gauss-Seidel sweep each way").

    Between rebuilds the finest level's diagonal follows the matrix's diagonal
    (``track_diagonal``, the default since the twenty-second session: a soft band's pull
    moves a row's diagonal by orders of magnitude within a few steps; :meth:`_track_diagonal`).

    The default tolerance, 1e-6, is where the warm start pays without changing the physics
    beyond the run's own sensitivity to round-off (docs/performance.md, "A looser PPE
    tolerance", gives the iteration counts and the comparison).
    """

    name = "amg-cg"
    reference = "Vanek, Mandel & Brezina 1996 (smoothed aggregation); pyamg (Bell, Olson, Schroder)"
    params = {
        "tolerance": Param(1e-6, "relative residual ||b - Ax|| / ||b||", low=0.0, low_open=True),
        "max_iterations": Param(500, "CG iteration limit", kind=int, low=1),
        "reuse_steps": Param(30, "rebuild the hierarchy every this many solves", kind=int, low=1),
        "regrow_ratio": Param(1.5, "with rebuild_rule = regrow: rebuild early when iterations "
                                   "exceed this times the fresh count", low=1.0),
        "rebuild_rule": Param("regrow", "when a hierarchy younger than reuse_steps is rebuilt: "
                              "when the iterations pass regrow_ratio times the fresh count, or "
                              "when a solve costs more than the hierarchy's average so far, "
                              "its build included (rebuild_cost)", kind=str,
                              choices=("regrow", "cost")),
        "track_diagonal": Param(True, "between rebuilds, move the finest level's diagonal "
                                "by the change in the matrix's diagonal (the soft band's "
                                "pull, rows turning Dirichlet or free), estimated from the "
                                "factors at no cost", kind=bool),
        "rebuild_cost": Param(50.0, "with rebuild_rule = cost: what a rebuild costs, in CG "
                              "iterations", low=0.0),
        "cycle": Param("compiled", "who runs CG and the V-cycle", kind=str,
                       choices=("compiled", "pyamg")),
        "sweeps": Param("one-each-way", "Gauss-Seidel smoothing: one forward sweep before the "
                        "coarse correction and one backward after, or a symmetric sweep (forward "
                        "and backward) on each side, pyamg's default", kind=str,
                        choices=("one-each-way", "symmetric")),
        "hierarchy_from": Param("filtered", "the matrix the hierarchy is built from: the "
                                "PPE matrix without its weak couplings (lumped into the "
                                "diagonal), the sparse surrogate a PPE offers (the exact "
                                "projection's Laplacian PPE), or the PPE matrix itself", kind=str,
                                choices=("surrogate", "matrix", "filtered")),
        "filter_threshold": Param(0.02, "with hierarchy_from = filtered: couplings weaker than "
                                  "this times sqrt(a_ii a_jj) are lumped into the diagonal",
                                  low=0.0, high=1.0),
    }

    def setup(self):
        self._hierarchy = None
        self._levels = None
        self._built_from = None
        self._age = 0
        self._fresh_iterations = 0
        self._cycle_iterations = 0  # every iteration since the build, the first solve's included
        self.fallbacks = 0  # filtered hierarchies that did not precondition (see solve)
        self._built_estimate = None

    def _build(self, matrix) -> None:
        # pyamg's spectral-radius estimate sums dot products through BLAS, which splits long
        # ones between its threads: one thread makes the hierarchy the same at any BLAS setting
        with _seeded_global_random(), _one_blas_thread():
            symmetric = self.sweeps == "symmetric"
            smoothers = ({} if symmetric else  # pyamg's default: symmetric sweeps
                         {"presmoother": ("gauss_seidel", {"sweep": "forward"}),
                          "postsmoother": ("gauss_seidel", {"sweep": "backward"})})
            self._hierarchy = pyamg.smoothed_aggregation_solver(matrix, symmetry="symmetric",
                                                                max_coarse=50, **smoothers)
        self._levels = (flatten(self._hierarchy, symmetric) if self.cycle == "compiled"
                        else None)
        self._built_from = matrix.copy()
        self._age = 0
        self._cycle_iterations = 0
        self._built_estimate = None  # the matrix's diagonal estimate at the build
        if self._levels is not None:
            levels = self._levels
            n = int(levels.sizes[0])
            rows = np.repeat(np.arange(n), np.diff(levels.a_indptr[:n + 1].astype(np.int64)))
            on_diagonal = np.flatnonzero(levels.a_indices[:rows.size].astype(np.int64) == rows)
            self._diagonal_slots = on_diagonal  # one per row: a filtered matrix stores each
            self._built_diagonal = levels.a_data[on_diagonal].copy()

    def checkpoint_state(self) -> dict:
        """The matrix the hierarchy was built from and its age: a resumed run rebuilds the
        same hierarchy (the build is seeded) and keeps the rebuild schedule."""
        if self._hierarchy is None:
            return {}
        m = self._built_from
        return {"indptr": m.indptr, "indices": m.indices, "data": m.data,
                "shape": np.asarray(m.shape), "age": np.asarray(self._age),
                "fresh_iterations": np.asarray(self._fresh_iterations),
                "cycle_iterations": np.asarray(self._cycle_iterations),
                **({} if self._built_estimate is None
                   else {"diagonal_estimate": np.asarray(self._built_estimate)})}

    def restore_state(self, arrays: dict) -> None:
        if not arrays:
            self.setup()
            return
        import scipy.sparse as sp

        matrix = _checked_matrix(arrays)
        self._build(sp.csr_matrix((matrix["data"], matrix["indices"], matrix["indptr"]),
                                  shape=matrix["shape"]))
        self._age = matrix["age"]
        self._fresh_iterations = matrix["fresh_iterations"]
        self._cycle_iterations = matrix["cycle_iterations"]
        estimate = arrays.get("diagonal_estimate")
        if estimate is not None:  # the diagonal the hierarchy was built with (track_diagonal)
            estimate = np.asarray(estimate)
            if (estimate.shape != (matrix["shape"][0],) or estimate.dtype.kind != "f"
                    or not np.all(np.isfinite(estimate))):
                raise ValueError("the linear solver's diagonal estimate is not a finite vector "
                                 "of the matrix's size")
            self._built_estimate = estimate.astype(np.float64)

    def _source(self, matrix, source=None):
        """What the hierarchy is built from (``hierarchy_from``, or ``source``)."""
        source = source or self.hierarchy_from
        if source == "filtered":
            return filtered(assembled(matrix), self.filter_threshold)
        if source == "surrogate" and isinstance(matrix, FactoredMatrix):
            surrogate = matrix.surrogate()
            if surrogate is not None:
                return surrogate
        return assembled(matrix)

    def _needs_rebuild(self, matrix) -> bool:
        h = self._hierarchy
        return (h is None or h.levels[0].A.shape != matrix.shape or self._age >= self.reuse_steps)

    def solve(self, matrix, rhs, x0):
        start = time.perf_counter()
        rebuilt = self._needs_rebuild(matrix)
        if rebuilt:  # a factored matrix is formed only here
            self._build(self._source(matrix))
        if self.track_diagonal:
            self._track_diagonal(matrix)
        setup = time.perf_counter() - start
        x, iterations = self._cg(matrix, rhs, x0)
        residual = _relative_residual(matrix, rhs, x)
        if self.hierarchy_from == "filtered" and not residual <= 10.0 * self.tolerance:
            # lumping negative couplings into the diagonal can cost the filtered matrix its
            # definiteness, and the V-cycle its use as a CG preconditioner: this solve and the
            # hierarchy fall back to the Laplacian surrogate (or the matrix itself)
            self.fallbacks += 1
            self._build(self._source(matrix, "surrogate"))
            if self.track_diagonal:
                self._track_diagonal(matrix)
            rebuilt = True
            x, fresh = self._cg(matrix, rhs, x0)
            iterations += fresh
            residual = _relative_residual(matrix, rhs, x)
        else:
            fresh = iterations
        solve = time.perf_counter() - start - setup
        self._age += 1
        self._cycle_iterations += fresh
        if rebuilt:  # the count the new hierarchy itself took, not the failed first try's
            self._fresh_iterations = max(fresh, 1)
        elif self._rebuild_pays(iterations):
            self._age = self.reuse_steps  # the next solve rebuilds
        return x, SolveInfo(iterations, residual, setup, solve)

    def _track_diagonal(self, matrix) -> None:
        """The finest level's diagonal moved by what the matrix's diagonal moved since the
        build: a soft band's pull grows a row's diagonal up to ten-thousandfold as the row
        nears the surface, and rows turn Dirichlet or free, so a hierarchy built a few steps
        earlier smooths those rows with a diagonal that is far off (with the band, the 4 mm
        case's violent stage rebuilt at 43 % of its steps; docs/performance.md). The diagonal
        is estimated from the factors at no cost (:meth:`FactoredMatrix.diagonal_estimate`);
        nothing else of the hierarchy changes."""
        if (self._levels is None or not isinstance(matrix, FactoredMatrix)
                or matrix.gram is None):
            return
        estimate = matrix.diagonal_estimate()
        if self._built_estimate is None or self._built_estimate.shape != estimate.shape:
            self._built_estimate = estimate
            return
        if self._diagonal_slots.size != estimate.size:
            return  # a level-0 row without its diagonal: nothing safe to move
        moved = self._built_diagonal + (estimate - self._built_estimate)
        # a row the estimate misses (an extrapolated row's cross terms) keeps its own
        self._levels.a_data[self._diagonal_slots] = np.where(moved > 0.0, moved,
                                                             self._built_diagonal)

    def _rebuild_pays(self, iterations: int) -> bool:
        """Whether the next solve should have a fresh hierarchy.

        ``cost``: a hierarchy's cost per solve over its life is (C + sum of its iterations) /
        K after K solves, C the build's cost in iterations; while its solves get dearer as it
        ages, that average is least where the latest solve's cost passes it (the replacement
        rule for a part that wears: keep it while its marginal cost is below its average),
        so rebuild once K i_K > C + sum. Counted in iterations, not seconds, so that a run
        repeats to the bit."""
        if self.rebuild_rule == "cost":
            return self._age * iterations > self.rebuild_cost + self._cycle_iterations
        return iterations > self.regrow_ratio * self._fresh_iterations

    def _cg(self, matrix, rhs, x0):
        if self.cycle == "compiled":
            x = np.array(x0, dtype=np.float64)
            return x, vcycle_cg(matrix, rhs, x, self._levels, self.tolerance,
                                self.max_iterations)
        residuals = []
        x, _ = pyamg.krylov.cg(assembled(matrix), rhs, x0=x0, tol=self.tolerance,
                               maxiter=self.max_iterations,
                               M=self._hierarchy.aspreconditioner(cycle="V"),
                               residuals=residuals)
        return x, max(len(residuals) - 1, 0)
