"""The example plugin is found through its entry point, not imported by the core, and runs."""

from __future__ import annotations

import numpy as np

from particleflow.core.registry import Registry
from particleflow.io.case_file import case_from_text
from particleflow.io.runner import read_probes, run_case

from cases import TINY_DAM_BREAK


def test_plugin_kernels_come_from_their_distribution():
    registry = Registry()
    assert registry.families["kernel"]["wendland"].distribution.startswith("particleflow-wendland")
    assert "quintic-spline" in registry.names("kernel")
    assert "wendland" not in Registry(load_entry_points=False).names("kernel")


def test_a_case_runs_with_the_plugin_kernel(tmp_path):
    case = case_from_text(TINY_DAM_BREAK, ["components.kernel.type=wendland", "time.end=0.1",
                                           "output.snapshots=false"])
    result = run_case(case, tmp_path, progress=False)
    front = read_probes(result.folder)["front"]
    assert np.isfinite(front).all() and front[-1] > front[0]
    assert result.simulation.kernel.name == "wendland"
