"""The Python API: cases, simulations and run folders as objects and numpy arrays.

    import particleflow as pf

    case = pf.load_case("examples/dam_break.toml", {"time.end": 0.1})
    sim = pf.build_simulation(case)
    pf.advance(sim, until=0.05, every=10, callback=lambda s: print(s.state.time))
    result = pf.run(case, "runs/dam_break")            # a run folder, as the command line's
    probes = pf.read_probes(result.folder)              # {"time": array, "P1": array, ...}

docs/api.md shows a solver composed from named components and an ablation in a few lines;
tests/test_api.py runs that page's code.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .io.case_file import Case, build_simulation, case_from_text, load_case, override_mapping
from .io.probe_table import read_probes
from .io.runner import RunResult, run_case
from .io.run_folder import RunFolder
from .io.toml_output import dumps

__all__ = ["Case", "load_case", "case_from_dict", "with_overrides", "build_simulation",
           "advance", "run", "read_probes", "read_snapshots", "read_manifest"]


def case_from_dict(table: dict, overrides=None) -> Case:
    """A case from a nested dict laid out as a case file (models by name under
    ``components``), validated as a file is; ``overrides`` as ``{dotted.path: value}``."""
    return case_from_text(dumps(table), overrides or {}, source="<dict>")


def with_overrides(case: Case, overrides) -> Case:
    """The same case with more values set (``{dotted.path: value}`` or ``path=value``
    strings): validated anew, the earlier overrides kept."""
    mapping = dict(case.overrides)
    for path, value in override_mapping(overrides).items():
        mapping.pop(path, None)
        mapping[path] = value
    return case_from_text(case.text, mapping, source=case.source)


def advance(simulation, until: float | None = None, every: int = 1, callback=None,
            case: Case | None = None):
    """Step ``simulation`` to time ``until`` (default: the case's end), with the health checks
    a run has (fluid that left the domain removed, a stop raised as SimulationError), set by
    ``case``'s ``[health]`` table when given (else the defaults), and BLAS held to one thread;
    ``callback(simulation)`` after every ``every``-th step. Returns the simulation."""
    from .scheme.health import Health
    from .scheme.simulation import single_threaded_blas

    end = simulation.settings.end_time if until is None else float(until)
    steps = int(round(end / simulation.settings.dt))
    health = Health.from_case(case.values["health"]) if case is not None else Health()
    with single_threaded_blas():
        while simulation.state.step < min(steps, simulation.steps_total):
            simulation.step()
            health.check(simulation)
            if callback is not None and simulation.state.step % max(every, 1) == 0:
                callback(simulation)
    return simulation


def run(case: Case, out: str | Path, overwrite: bool = False, progress: bool = False) -> RunResult:
    """Run ``case`` into the run folder ``out`` exactly as ``particleflow run`` does."""
    return run_case(case, out, progress=progress, overwrite=overwrite)


def read_snapshots(folder: str | Path) -> list[tuple[float, dict[str, np.ndarray]]]:
    """Every snapshot of a run folder as (time, arrays): ``position`` (N x dim, the tank's
    dimensions), ``velocity``, ``pressure``, ``number_density``, ``kind``, ``surface``."""
    import meshio

    run = RunFolder(folder)
    dim = len(run.manifest()["case"]["fluid"]["gravity"])  # one g component per axis
    out = []
    for time, path in run.snapshots():
        mesh = meshio.read(path)
        arrays = {"position": np.asarray(mesh.points[:, :dim])}
        for key, value in mesh.point_data.items():
            arrays[key] = np.asarray(value[:, :dim] if key == "velocity" else value)
        out.append((time, arrays))
    return out


def read_manifest(folder: str | Path) -> dict:
    """A run folder's manifest.json: what ran, with which models, and how it ended."""
    return RunFolder(folder).manifest()
