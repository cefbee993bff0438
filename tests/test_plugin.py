"""The example plugin is found through its entry point, not imported by the core, and runs."""

from __future__ import annotations

import numpy as np
import pytest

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


def test_a_plugin_stage_placed_by_name_runs(tmp_path):
    import json

    base = ["time.end=0.05", "output.snapshots=false", "output.plots=false"]
    text = TINY_DAM_BREAK + '\n[[stages]]\nname = "settling-damping"\nafter = "correction"\n' \
        'until = 1.0\nrate = 200.0\n'
    damped = run_case(case_from_text(text, base), tmp_path / "damped", progress=False)
    plain = run_case(case_from_text(TINY_DAM_BREAK, base), tmp_path / "plain", progress=False)
    names = damped.simulation.pipeline.names
    assert names[names.index("correction") + 1] == "settling-damping"
    manifest = json.loads((damped.folder / "manifest.json").read_text())
    assert "settling-damping" in manifest["stages"]
    speed = {k: np.abs(r.simulation.state.velocity[r.simulation.fluid]).max()
             for k, r in (("damped", damped), ("plain", plain))}
    assert speed["damped"] < 0.5 * speed["plain"]


@pytest.mark.parametrize("table, path", [
    ('name = "no-such-stage"\nafter = "correction"', "stages.0.name"),
    ('name = "settling-damping"\nafter = "no-such-anchor"', "stages.0.after"),
    ('name = "settling-damping"\nafter = "correction"\nbefore = "shift"', "stages.0"),
    ('name = "settling-damping"\nafter = "correction"\nrate = -1.0', "stages.0.rate"),
])
def test_a_bad_stage_entry_names_its_field(table, path):
    from particleflow.core.errors import CaseError

    with pytest.raises(CaseError) as caught:
        case_from_text(TINY_DAM_BREAK + "\n[[stages]]\n" + table + "\n")
    assert caught.value.path == path
    if path.endswith("name") or path.endswith("after"):
        assert "known:" in caught.value.message


def test_a_plugin_stage_may_replace_a_stage():
    from particleflow.io.case_file import build_simulation

    case = case_from_text(TINY_DAM_BREAK + '\n[[stages]]\nname = "settling-damping"\n'
                                           'replace = "shift"\n')
    names = build_simulation(case).pipeline.names
    assert "shift" not in names and names[-1] == "settling-damping"


def test_a_plugin_probe_type_works_in_a_case_file(tmp_path):
    text = TINY_DAM_BREAK + '\n[[probes]]\ntype = "kinetic-energy"\nname = "energy"\n'
    result = run_case(case_from_text(text, ["time.end=0.05", "output.snapshots=false",
                                            "output.plots=false"]), tmp_path, progress=False)
    energy = read_probes(result.folder)["energy"]
    assert energy[0] == 0.0 and np.all(np.diff(energy[:20]) > 0)  # the column starts to fall
    sim = result.simulation
    u = sim.state.velocity[sim.fluid]
    assert energy[-1] == pytest.approx(0.5 * 1000.0 * 0.0146**2 * (u * u).sum())


def test_no_module_of_the_package_imports_itself_in_a_circle():
    # module-level imports only (a function may import lazily what it needs at call time)
    import ast
    from pathlib import Path

    import particleflow

    root = Path(particleflow.__file__).parent
    modules = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    edges = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.ImportFrom):
                base = package.split(".")[: len(package.split(".")) - node.level + 1] \
                    if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                for candidate in [target] + [f"{target}.{a.name}" for a in node.names]:
                    if candidate in modules and candidate != name:
                        edges[name].add(candidate)
    state: dict = {}

    def visit(module, path):
        state[module] = "open"
        for other in edges[module]:
            assert state.get(other) != "open", " -> ".join(path + [other])
            if other not in state:
                visit(other, path + [other])
        state[module] = "done"

    for module in modules:
        if module not in state:
            visit(module, [module])
