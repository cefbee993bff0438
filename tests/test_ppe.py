"""The assembled pressure Poisson system: symmetric, positive definite, and solved alike by all
solvers."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.io.case_file import build_simulation, case_from_text
from particleflow.scheme import stages

from cases import TINY_DAM_BREAK
from particleflow.testing import REGISTRY, registered


@pytest.fixture(scope="module")
def system():
    sim = build_simulation(case_from_text(TINY_DAM_BREAK))
    for _ in range(20):
        sim.step()
    for name in ("move_walls", "explicit", "neighbors", "collision", "density", "surface"):
        sim.pipeline.stage(name)(sim)
    factored, anchored = stages._assemble(sim, sim.state.surface)
    assert not stages._floating(factored, anchored).any()
    full = factored.tocsr()
    free = ~sim.state.surface[sim.pressure_particles]
    assert free.sum() < free.size  # the case has a free surface
    matrix = full[free][:, free]  # the Dirichlet rows removed
    rhs = np.random.default_rng(0).normal(size=matrix.shape[0]) * 1e4
    return sim, full, matrix, rhs


def test_ppe_matrix_is_symmetric_with_uncoupled_dirichlet_rows(system):
    sim, full, _, _ = system
    assert abs(full - full.T).max() <= 1e-12 * abs(full).max()
    assert full.has_sorted_indices
    surface_rows = np.flatnonzero(sim.state.surface[sim.pressure_particles])
    block = full[surface_rows].toarray()
    assert np.count_nonzero(block) == surface_rows.size  # only their diagonal
    assert np.all(block[np.arange(surface_rows.size), surface_rows] > 0)


def test_ppe_matrix_without_dirichlet_rows_is_positive_definite(system):
    _, _, matrix, _ = system
    dense = matrix.toarray()
    assert np.linalg.eigvalsh(dense).min() > 0.0


def test_solvers_agree_on_the_same_system(system):
    _, _, matrix, rhs = system
    solutions = {}
    for name in registered("linear_solver"):
        params = REGISTRY.get("linear_solver", name).params
        table = {"type": name, **({"tolerance": 1e-13} if "tolerance" in params else {})}
        x, _ = REGISTRY.create("linear_solver", table).solve(matrix, rhs, np.zeros_like(rhs))
        solutions[name] = x
    reference = solutions["direct"]
    for name, x in solutions.items():
        assert np.linalg.norm(x - reference) <= 1e-8 * np.linalg.norm(reference), name


def test_a_drop_the_surface_test_missed_gets_zero_pressure():
    import scipy.sparse as sp

    # rows 0-1 couple to a Dirichlet particle through row 0; rows 2-3 float free
    matrix = sp.csr_matrix(np.array([[2.0, -1.0, 0, 0], [-1.0, 1.0, 0, 0],
                                     [0, 0, 1.0, -1.0], [0, 0, -1.0, 1.0]]))
    anchored = np.array([True, False, False, False])
    assert stages._floating(matrix, anchored).tolist() == [False, False, True, True]


def test_the_compression_only_density_term_leaves_a_truncated_neighbourhood_alone():
    # the second row below a free surface has n = 0.99 n0 at rest (its kernel reaches past the
    # surface): a two-sided density term reads that as expansion and pulls the row down
    from particleflow.core.interfaces import SourceInputs
    from particleflow.models.source.mixed import MixedSource

    n0, dt, rho = 10.0, 2e-4, 1000.0
    number_density = np.array([0.99, 1.0, 1.02]) * n0
    inputs = SourceInputs(rho, dt, number_density, n0, lambda: np.zeros(3),
                          truncated=lambda: np.zeros(3, dtype=np.bool_))
    both = MixedSource(gamma=0.01, near_surface="correct").rhs(inputs)
    compression = MixedSource(gamma=0.01, density_error="compression").rhs(inputs)
    assert both[0] > 0.0 and compression[0] == 0.0
    assert compression[1] == 0.0 and compression[2] == pytest.approx(both[2])


def test_the_density_term_skips_the_particles_whose_kernel_the_surface_cuts():
    # the same rows, the first one's kernel reaching past the free surface: with
    # near_surface = "skip" (the default) it gets no density term, the others keep theirs
    from particleflow.core.interfaces import SourceInputs
    from particleflow.models.source.mixed import MixedSource

    n0, dt, rho = 10.0, 2e-4, 1000.0
    number_density = np.array([0.99, 1.0, 1.02]) * n0
    cut = np.array([True, False, False])
    inputs = SourceInputs(rho, dt, number_density, n0, lambda: np.zeros(3),
                          truncated=lambda: cut)
    skip = MixedSource(gamma=0.01).rhs(inputs)
    correct = MixedSource(gamma=0.01, near_surface="correct").rhs(inputs)
    assert MixedSource().near_surface == "skip"
    assert correct[0] > 0.0 and skip[0] == 0.0
    assert skip[2] == pytest.approx(correct[2]) and skip[2] < 0.0


@pytest.mark.parametrize("name", ["mixed", "higher-order"])
def test_a_relaxation_time_makes_the_density_term_as_stiff_at_any_dt(name):
    # lap P = rhs and u -= dt/rho grad P change div u by -dt/rho rhs in a step, and n by
    # n dt^2/rho rhs: the density error taken out per second is dt/rho rhs. With gamma fixed
    # that doubles when dt halves; with a relaxation time it stays the same
    from particleflow.core.interfaces import SourceInputs
    from particleflow.testing import component

    n0, rho, tau = 10.0, 1000.0, 0.02
    number_density = np.array([1.0, 1.02, 0.97]) * n0

    def error_removed_per_second(source, dt):
        inputs = SourceInputs(rho, dt, number_density, n0, lambda: np.zeros(3),
                              lambda: np.zeros(3), lambda: np.zeros(3, dtype=np.bool_))
        return dt / rho * source.rhs(inputs)

    relaxed = component("source", name, relaxation_time=tau)
    fixed = component("source", name, gamma=0.01)
    assert relaxed.weight(1e-4) == pytest.approx(1e-4 / tau)
    assert np.allclose(error_removed_per_second(relaxed, 2e-4),
                       error_removed_per_second(relaxed, 1e-4), rtol=1e-12, atol=0.0)
    halved = error_removed_per_second(fixed, 1e-4)[1:] / error_removed_per_second(fixed, 2e-4)[1:]
    assert np.allclose(halved, 2.0)


def test_a_filtered_hierarchy_that_does_not_precondition_falls_back():
    # SPD (its Schur complement 1 - 20 * 0.05^2 / 100 is positive), but the weak couplings of
    # row 0 lumped into its diagonal leave 1 - 20 * 0.05 = 0: the filtered matrix is singular,
    # its V-cycle blind to row 0, and CG stalls; the solve falls back to the surrogate (here,
    # a CSR matrix offering none: the matrix itself)
    import scipy.sparse as sp

    from particleflow.core.sparse import filtered

    n = 21
    matrix = sp.lil_matrix((n, n))
    matrix[0, 0] = 1.0
    for j in range(1, n):
        matrix[j, j] = 100.0
        matrix[0, j] = matrix[j, 0] = -0.05
    matrix = matrix.tocsr()
    assert np.linalg.eigvalsh(matrix.toarray()).min() > 0.99
    assert abs(filtered(matrix, 0.02).diagonal()[0]) < 1e-12
    rhs = np.random.default_rng(1).normal(size=n)
    solver = REGISTRY.create("linear_solver", {"type": "amg-cg", "hierarchy_from": "filtered",
                                               "tolerance": 1e-10, "max_iterations": 50})
    x, info = solver.solve(matrix, rhs, np.zeros(n))
    assert solver.fallbacks == 1
    assert np.linalg.norm(matrix @ x - rhs) <= 1e-9 * np.linalg.norm(rhs)
    assert info.residual <= 1e-9
