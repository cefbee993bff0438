"""The neighbour lists' skin (`scheme.neighbor_skin`, core/neighbors.py SkinLists) changes no
bit of a run: each step's lists are a fresh search's, whether they were searched or cut from
lists kept since an earlier step."""

from __future__ import annotations

import numpy as np
import pytest

from cases import COARSE_TANK, TINY_DAM_BREAK
from particleflow.io.case_file import build_simulation, case_from_text

#: the forced, baffled coarse tank: plates (the faces' split lists) and a moving wall
BAFFLED = COARSE_TANK + """
[motion]
type = "harmonic"
amplitude = 0.04
omega = 5.39
"""


@pytest.mark.parametrize("text, overrides, steps", [
    (TINY_DAM_BREAK, [], 120),
    (BAFFLED, ["geometry.tank.baffles={ h_over_d = 0.5, w_over_L = 0.25, layers = 3 }"], 150),
], ids=["dam break", "forced baffled tank"])
def test_a_run_with_the_skin_is_the_run_without_it_to_the_bit(text, overrides, steps):
    states = []
    for skin in (0.0, 0.3):
        sim = build_simulation(case_from_text(text, [*overrides,
                                                     f"scheme.neighbor_skin={skin}"]))
        probes = []
        for _ in range(steps):
            sim.step()
            probes.append(list(sim.probe_values))
        lists = sim.neighbor_lists
        calls = steps + 1  # the first step's explicit stage has no lists yet
        states.append((sim.state.position.copy(), sim.state.velocity.copy(),
                       sim.state.pressure.copy(), np.array(probes)))
        if skin:  # the lists were reused, and searched again as the water moved
            assert 1 < lists.searches < lists.calls == calls
        else:
            assert lists.searches == lists.calls == calls
    for reference, skinned in zip(*states):
        assert np.array_equal(reference, skinned)
