"""Every registered stage (built-ins and installed plugins) against the stage contract: it
builds from its parameters' defaults, describes itself, runs in a short dam break wherever a
case file may place it without breaking the state, and hands its step-to-step state to a
checkpoint and back."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from particleflow.api import case_from_dict
from particleflow.scheme.build import build_simulation
from particleflow.testing import REGISTRY, TINY_DAM_BREAK

STAGES = sorted(REGISTRY.stages)


@pytest.mark.parametrize("name", STAGES)
def test_a_stage_builds_from_its_defaults_and_describes_itself(name):
    stage = REGISTRY.stages[name].cls(f"stages.{name}")
    described = stage.describe()
    assert described["name"] == name
    assert set(described) - {"name"} == set(REGISTRY.stages[name].cls.params)


@pytest.mark.parametrize("place", [{"before": "pressure"}, {"after": "correction"}])
@pytest.mark.parametrize("name", STAGES)
def test_a_placed_stage_keeps_the_state_whole(name, place):
    table = tomllib.loads(TINY_DAM_BREAK)
    sim = build_simulation(case_from_dict({**table, "stages": [{"name": name, **place}]}))
    count = sim.state.count
    for _ in range(10):
        sim.step()
    state = sim.state
    assert state.count == count
    assert np.isfinite(state.position).all() and np.isfinite(state.velocity).all()
    assert np.isfinite(state.pressure).all()
    ((placed_name, stage),) = sim.pipeline.placed()
    assert placed_name == name
    saved = {key: np.asarray(value) for key, value in stage.checkpoint_state().items()}
    again = REGISTRY.stages[name].cls(f"stages.{name}")
    again.restore_state(saved)
    assert {key: np.asarray(value).tolist() for key, value in again.checkpoint_state().items()} \
        == {key: value.tolist() for key, value in saved.items()}
