"""The compiled sparse helpers give scipy's results to the bit (core/sparse.py)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

from particleflow.core.sparse import weighted_sum


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.05, 0.6), wa=st.floats(-2.0, 2.0),
       wb=st.floats(-2.0, 2.0))
def test_weighted_sum_is_scipys_to_the_bit(seed, density, wa, wb):
    rng = np.random.default_rng(seed)
    a = sp.random(40, 40, density=density, format="csr", random_state=rng)
    b = sp.random(40, 40, density=density, format="csr", random_state=rng)
    b.data[: b.nnz // 3] = rng.choice([-1.0, 1.0], b.nnz // 3)
    a = (a + a.T).tocsr()
    expected = (wa * a + wb * b).tocsr()
    expected.sort_indices()
    got = weighted_sum(a, wa, b, wb)
    assert np.array_equal(got.indptr, expected.indptr)
    assert np.array_equal(got.indices, expected.indices)
    assert np.array_equal(got.data, expected.data)


def test_entries_that_cancel_are_left_out_as_scipy_does():
    a = sp.csr_matrix(np.array([[1.0, 2.0], [0.0, 3.0]]))
    b = sp.csr_matrix(np.array([[1.0, 0.0], [4.0, 3.0]]))
    got = weighted_sum(a, 1.0, b, -1.0)
    assert got.nnz == 2 and np.array_equal(got.toarray(), [[0.0, 2.0], [-4.0, 0.0]])
