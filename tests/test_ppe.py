"""The assembled pressure Poisson system: symmetric, positive definite, and solved alike by all
solvers."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.io.case_file import build_simulation, case_from_text
from particleflow.solver import stages

from cases import TINY_DAM_BREAK
from conftest import REGISTRY, registered


@pytest.fixture(scope="module")
def system():
    sim = build_simulation(case_from_text(TINY_DAM_BREAK))
    for _ in range(20):
        sim.step()
    for name in ("move_walls", "explicit", "neighbors", "collision", "density", "surface"):
        sim.pipeline.stage(name)(sim)
    unknown = sim.carries & ~sim.state.surface
    rows, matrix = stages._assemble(sim, unknown)
    inputs_rhs = np.random.default_rng(0).normal(size=rows.size) * 1e4
    return sim, matrix, inputs_rhs


def test_ppe_matrix_is_symmetric(system):
    _, matrix, _ = system
    assert abs(matrix - matrix.T).max() <= 1e-12 * abs(matrix).max()
    assert matrix.has_sorted_indices


def test_ppe_matrix_without_dirichlet_rows_is_positive_definite(system):
    _, matrix, _ = system
    dense = matrix.toarray()
    assert np.linalg.eigvalsh(dense).min() > 0.0


def test_solvers_agree_on_the_same_system(system):
    _, matrix, rhs = system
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

    # two unknown groups: one touching a Dirichlet particle (row sum > 0), one floating
    matrix = sp.csr_matrix(np.array([[2.0, -1.0, 0, 0], [-1.0, 1.0, 0, 0],
                                     [0, 0, 1.0, -1.0], [0, 0, -1.0, 1.0]]))
    assert stages._floating(matrix).tolist() == [False, False, True, True]
