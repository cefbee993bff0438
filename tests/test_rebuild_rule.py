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
