"""The adaptive thread count (scheme/threads.py), on made-up step times: it must find the faster
count, follow a change of the machine's load, and cost a quiet run little."""

from __future__ import annotations

from particleflow.scheme.threads import WINDOW, ThreadPolicy


def _run(policy, cost, steps, start=0):
    """Feed ``steps`` steps whose time is cost(count); returns the steps spent at 1 thread."""
    at_one = 0
    for step in range(start, start + steps):
        at_one += policy.count == 1
        policy.after_step(step, cost(policy.count))
    return at_one


def test_a_loaded_machine_moves_to_one_thread_and_a_quiet_one_back():
    policy = ThreadPolicy(adaptive=True, most=2)
    quiet = {2: 0.010, 1: 0.016}.get
    loaded = {2: 0.100, 1: 0.017}.get
    at_one = _run(policy, quiet, 3000)
    assert policy.count == 2 and at_one < 0.05 * 3000     # quiet: trials cost a few percent
    _run(policy, loaded, 3 * WINDOW)
    assert policy.count == 1                              # the slowdown brought a trial forward
    at_one = _run(policy, loaded, 3000, start=6000)
    assert policy.count == 1 and at_one > 0.97 * 3000
    _run(policy, quiet, 40 * WINDOW, start=9000)
    assert policy.count == 2                              # load gone: back on both cores


def test_trials_get_rarer_while_the_choice_holds():
    policy = ThreadPolicy(adaptive=True, most=2)
    _run(policy, {2: 0.010, 1: 0.016}.get, 40000)
    trials = [step for (step, count, _) in policy.history if count == 1]
    gaps = [b - a for a, b in zip(trials, trials[1:])]
    assert len(trials) >= 3 and gaps == sorted(gaps) and gaps[-1] > 4 * gaps[0]


def test_fixed_policies_never_change_the_count(monkeypatch):
    monkeypatch.setenv("PARTICLEFLOW_THREADS", "fixed")
    for policy in (ThreadPolicy(most=2), ThreadPolicy(adaptive=True, most=1)):
        _run(policy, {2: 0.100, 1: 0.010}.get, 2000)
        assert policy.count == policy.most and policy.history == []


def test_the_compiled_cg_gives_the_same_bits_at_any_thread_count():
    # the policy may change the count during a run, so no result may depend on it; CG's dot
    # products are the one parallel reduction (summed in fixed blocks)
    import numba as nb
    import numpy as np
    import pytest
    import scipy.sparse as sp

    from particleflow.testing import component

    if nb.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one thread only on this machine")
    n = 3000
    rng = np.random.default_rng(3)
    off = sp.random(n, n, density=0.002, random_state=rng)
    matrix = (off + off.T + sp.diags(np.full(n, 10.0))).tocsr()
    rhs = rng.normal(size=n)
    solutions = []
    before = nb.get_num_threads()
    try:
        for count in (1, 2):
            nb.set_num_threads(count)
            solution, _ = component("linear_solver", "cg").solve(matrix, rhs, np.zeros(n))
            solutions.append(solution)
    finally:
        nb.set_num_threads(before)
    assert np.array_equal(solutions[0], solutions[1])


def test_no_solver_result_depends_on_the_blas_thread_count():
    # OpenBLAS splits a ddot of more than about 10,000 entries between its threads: a solver
    # whose dot products went through BLAS gave a restored run 1 ulp off the run that wrote
    # the checkpoint, in a process whose BLAS was not held to one thread (core/reductions.py)
    import numpy as np
    import pytest
    import scipy.sparse as sp
    from threadpoolctl import threadpool_info, threadpool_limits

    from particleflow.testing import component

    if max((lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"),
           default=1) < 2:
        pytest.skip("BLAS has one thread only on this machine")
    side = 120  # 14,400 rows: above OpenBLAS's threading threshold for ddot
    line = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(side, side))
    matrix = (sp.kron(line, sp.identity(side)) + sp.kron(sp.identity(side), line)
              + sp.identity(side * side) * 1e-3).tocsr()
    rhs = np.random.default_rng(5).normal(size=side * side)
    for name in ("amg-cg", "cg"):
        solutions = []
        for threads in (1, 2):
            with threadpool_limits(limits=threads, user_api="blas"):
                solution, info = component("linear_solver", name).solve(
                    matrix, rhs, np.zeros(rhs.size))
            solutions.append((solution, info.residual))
        assert np.array_equal(solutions[0][0], solutions[1][0]), name
        assert solutions[0][1] == solutions[1][1], name
