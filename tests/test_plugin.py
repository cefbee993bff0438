"""The example plugin is found through its entry point, not imported by the core, and runs."""

from __future__ import annotations

import numpy as np

from particleflow.core.registry import Registry
from particleflow.io.case_file import case_from_text
from particleflow.io.runner import read_probes, run_case

from cases import TINY_DAM_BREAK


def test_plugin_kernels_come_from_their_distribution():
    from particleflow import models

    from particleflow.registry import default_registry

    registry = Registry(builtins=[models])
    assert registry.families["kernel"]["wendland"].distribution.startswith("particleflow-wendland")
    assert default_registry().families["kernel"]["nonsingular"].distribution.startswith(
        "particleflow ")
    assert "quintic-spline" in registry.names("kernel")
    assert "wendland" not in Registry(builtins=[models], load_entry_points=False).names("kernel")


def test_the_core_imports_nothing_above_it():
    # layering: core/ is the bottom; the built-ins are registered from above it
    import ast
    from pathlib import Path

    import particleflow.core as core

    for path in Path(core.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level >= 2:
                raise AssertionError(f"{path.name} imports from above core: {node.module}")
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                    "particleflow.") and not node.module.startswith("particleflow.core"):
                raise AssertionError(f"{path.name} imports {node.module}")


def test_a_case_runs_with_the_plugin_kernel(tmp_path):
    case = case_from_text(TINY_DAM_BREAK, ["components.kernel.type=wendland", "time.end=0.1",
                                           "output.snapshots=false"])
    result = run_case(case, tmp_path, progress=False)
    front = read_probes(result.folder)["front"]
    assert np.isfinite(front).all() and front[-1] > front[0]
    assert result.simulation.kernel.name == "wendland"
