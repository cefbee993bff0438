"""Damaged or crafted checkpoints are refused with a ValueError (the resume's clear message),
never a traceback from deeper down: the crashes tools/fuzz_inputs.py found, kept as examples,
and a small random sample of its mutations."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from particleflow.core.errors import SimulationError
from particleflow.io.case_file import build_simulation, case_from_text
from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint, write_checkpoint

from cases import TINY_DAM_BREAK


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    case = case_from_text(TINY_DAM_BREAK)
    sim = build_simulation(case)
    for _ in range(3):
        sim.step()
    return case, read_checkpoint(write_checkpoint(tmp_path_factory.mktemp("ckpt"), sim))


def _refused_or_restored(case, arrays):
    fresh = build_simulation(case)
    try:
        restore_checkpoint(fresh, arrays)
    except ValueError as error:
        assert str(error).strip()
        return
    try:  # accepted: it must be a state the loops can step
        fresh.step()
    except SimulationError:
        pass


@pytest.mark.parametrize("key, value", [
    # found by the fuzzer: the linear solver's saved matrix read without checks
    ("component.linear_solver.shape", np.asarray(3)),
    ("component.linear_solver.age", np.zeros(2)),
    ("component.linear_solver.indices", np.full(4, 10**9)),
    ("component.linear_solver.data", np.array([np.nan])),
    # the neighbour lists present in part, the step or the time of another type
    ("neighbors.radius", None),
    ("neighbors.indices", None),
    ("neighbors.radius", np.asarray("x")),
    ("state.time", np.asarray("x")),
    ("state.step", np.asarray(1.5)),
    ("state.removed", np.array([10**9])),
    ("state.removed", np.array([0, 0])),
])
def test_found_checkpoint_crashes_are_refused(saved, key, value):
    case, arrays = saved
    arrays = dict(arrays)
    if value is None:
        del arrays[key]
    else:
        arrays[key] = value
    with pytest.raises(ValueError):
        restore_checkpoint(build_simulation(case), arrays)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_mutated_checkpoints_are_refused_or_restored(saved, data):
    case, arrays = saved
    arrays = dict(arrays)
    key = data.draw(st.sampled_from(sorted(arrays)))
    value = arrays[key]
    action = data.draw(st.sampled_from(["drop", "shorten", "retype", "nan", "scalar"]))
    if action == "drop":
        del arrays[key]
    elif action == "shorten":
        arrays[key] = value.reshape(-1)[: max(value.size - 1, 0)]
    elif action == "retype":
        arrays[key] = value.astype(data.draw(st.sampled_from([np.int8, np.float32, np.bool_])))
    elif action == "nan" and value.dtype.kind == "f" and value.size:
        changed = value.copy()
        changed.flat[data.draw(st.integers(0, value.size - 1))] = np.nan
        arrays[key] = changed
    else:
        arrays[key] = np.asarray(data.draw(st.one_of(st.integers(-5, 5), st.floats(),
                                                     st.text(max_size=3))))
    _refused_or_restored(case, arrays)
