"""When `amg-cg` rebuilds its hierarchy: the cost rule (``rebuild_rule = "cost"``) rebuilds
once a solve costs more than the hierarchy's average so far, its build counted as
``rebuild_cost`` iterations, and a resumed solver keeps the count."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from particleflow.testing import REGISTRY


def drifting_systems(count: int, n: int = 30, seed: int = 3):
    """A 2-D Laplacian with random coefficients that turn slowly from one field to another,
    step by step: a hierarchy built at one step preconditions the later ones less and less
    well, and a fresh one as well as the first."""
    rng = np.random.default_rng(seed)
    fields = rng.normal(size=(2, n * n))
    one = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    laplacian = (sp.kron(one, sp.eye(n)) + sp.kron(sp.eye(n), one)).tocsr()
    rhs = rng.normal(size=n * n)
    systems = []
    for k in range(count):
        angle = 0.01 * k
        weights = np.exp(1.5 * (np.cos(angle) * fields[0] + np.sin(angle) * fields[1]))
        scale = sp.diags(np.sqrt(weights))
        systems.append(((scale @ laplacian @ scale + sp.diags(0.01 * weights)).tocsr(), rhs))
    return systems


def solve_all(solver, systems):
    built = []
    original = solver._build

    def counting(matrix):
        built.append(True)
        original(matrix)

    solver._build = counting
    record = []
    for matrix, rhs in systems:
        before = len(built)
        _, info = solver.solve(matrix, rhs, np.zeros_like(rhs))
        record.append((len(built) > before, info.iterations))
    return record


def test_the_cost_rule_rebuilds_where_a_solve_passes_the_hierarchys_average():
    cost, reuse = 12.0, 40
    solver = REGISTRY.create("linear_solver", {"type": "amg-cg", "rebuild_rule": "cost",
                                               "rebuild_cost": cost, "reuse_steps": reuse,
                                               "hierarchy_from": "matrix"})
    record = solve_all(solver, drifting_systems(40))
    age, total, expected = 0, 0, []
    for rebuilt, iterations in record:
        age, total = (1, iterations) if rebuilt else (age + 1, total + iterations)
        expected.append(age * iterations > cost + total or age >= reuse)
    rebuilt = [r for r, _ in record]
    assert rebuilt[0]
    assert rebuilt[1:] == expected[:-1]
    assert 2 <= sum(rebuilt) < len(rebuilt) // 2  # the rule fired, and not every solve


def test_a_dearer_rebuild_is_made_less_often():
    counts = {}
    for cost in (2.0, 50.0):
        solver = REGISTRY.create("linear_solver", {"type": "amg-cg", "rebuild_rule": "cost",
                                                   "rebuild_cost": cost, "reuse_steps": 100,
                                                   "hierarchy_from": "matrix"})
        counts[cost] = sum(r for r, _ in solve_all(solver, drifting_systems(40)))
    assert counts[50.0] < counts[2.0]


@pytest.mark.parametrize("rule", ["regrow", "cost"])
def test_a_restored_solver_goes_on_as_the_uninterrupted_one(rule):
    params = {"type": "amg-cg", "rebuild_rule": rule, "rebuild_cost": 12.0,
              "hierarchy_from": "matrix"}
    systems = drifting_systems(30)
    whole = REGISTRY.create("linear_solver", params)
    first = REGISTRY.create("linear_solver", params)
    solve_all(first, systems[:13])
    resumed = REGISTRY.create("linear_solver", params)
    resumed.restore_state(first.checkpoint_state())
    assert solve_all(resumed, systems[13:]) == solve_all(whole, systems)[13:]


def pulled_systems(count: int, n: int = 25, seed: int = 4):
    """A factored Poisson-like matrix (the Gram product of a 2-D difference operator) whose
    diagonal term grows step by step on a strip of rows, as a soft band's pull does when
    the surface approaches: up to a thousand times the row's own diagonal."""
    from particleflow.core.sparse import FactoredMatrix

    rng = np.random.default_rng(seed)
    one = sp.diags([-np.ones(n - 1), np.ones(n)], [-1, 0], shape=(n, n))
    gradient = sp.vstack([sp.kron(one, sp.eye(n)), sp.kron(sp.eye(n), one)]).tocsr()
    rest = sp.diags(0.01 * np.ones(n * n)).tocsr()
    base = np.asarray(gradient.multiply(gradient).sum(axis=0)).ravel()
    strip = np.zeros(n * n, dtype=bool)
    strip[-3 * n:] = True  # the top three rows of the lattice
    rhs = rng.normal(size=n * n)
    systems = []
    for k in range(count):
        pull = np.where(strip, base * (1000.0 ** (k / (count - 1)) - 1.0), 0.0)
        systems.append((FactoredMatrix(gradient, rest, pull), rhs))
    return systems


def test_tracking_the_diagonal_keeps_an_old_hierarchy_good_as_a_pull_grows():
    iterations = {}
    for track in (False, True):
        solver = REGISTRY.create("linear_solver", {
            "type": "amg-cg", "track_diagonal": track, "reuse_steps": 100,
            "regrow_ratio": 100.0, "hierarchy_from": "matrix", "tolerance": 1e-8})
        record = solve_all(solver, pulled_systems(12))
        assert sum(r for r, _ in record) == 1  # built once, never again
        iterations[track] = [i for _, i in record]
        if track:  # the finest level's diagonal is the last matrix's
            last = pulled_systems(12)[-1][0].tocsr().diagonal()
            slots = solver._diagonal_slots
            assert np.allclose(solver._levels.a_data[slots], last, rtol=1e-12)
    # measured: 9 iterations fresh; 9 -> 128 over the pull's growth without tracking, 9 -> 12
    # with it (a fresh hierarchy at every step: 9 throughout)
    assert iterations[True][0] == iterations[False][0]
    assert iterations[False][-1] > 5 * iterations[True][-1]
    assert max(iterations[True]) <= 2 * iterations[True][0]


def test_a_restored_solver_tracks_the_diagonal_from_the_same_base():
    params = {"type": "amg-cg", "track_diagonal": True, "reuse_steps": 100,
              "regrow_ratio": 100.0, "hierarchy_from": "matrix"}
    systems = pulled_systems(12)
    whole = REGISTRY.create("linear_solver", params)
    first = REGISTRY.create("linear_solver", params)
    solve_all(first, systems[:5])
    state = first.checkpoint_state()
    assert "diagonal_estimate" in state
    resumed = REGISTRY.create("linear_solver", params)
    resumed.restore_state(state)
    assert solve_all(resumed, systems[5:]) == solve_all(whole, systems)[5:]
    broken = dict(state, diagonal_estimate=state["diagonal_estimate"][:-1])
    with pytest.raises(ValueError, match="diagonal estimate"):
        REGISTRY.create("linear_solver", params).restore_state(broken)


def test_the_diagonal_estimate_is_the_diagonal_where_each_column_of_t_has_one_entry():
    from particleflow.core.sparse import FactoredMatrix

    rng = np.random.default_rng(6)
    n, m = 30, 24
    gram = sp.random(60, n, density=0.2, random_state=rng, format="csr")
    rest = sp.random(n, n, density=0.1, random_state=rng, format="csr")
    # rows 0..m-1 scaled onto distinct columns, the others dropped: one entry a column
    one_each = sp.csr_matrix((rng.uniform(0.5, 1.5, m), (rng.permutation(n)[:m],
                                                         rng.permutation(m))), shape=(n, m))
    d, e = rng.uniform(0, 5, n), rng.uniform(0, 5, m)
    for t, outer in ((None, None), (one_each, e)):
        matrix = FactoredMatrix(gram, rest, d, t, outer)
        assert np.allclose(matrix.diagonal_estimate(), matrix.tocsr().diagonal(),
                           rtol=1e-12, atol=1e-12)
