"""Case files: TOML in, a validated case out, and the simulation built from it.

Every field is checked before any work: types, ranges, geometry that fits, components that exist
and parameters they accept. Unknown keys are errors with the nearest known key suggested. A case
file is only data: nothing in it is executed.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import CaseError
from ..core.interfaces import FAMILIES
from ..core.params import REQUIRED, Param, check_folder_name, check_table, join, suggest
from ..core.registry import Registry
from ..core.toml_input import parse_toml, read_text
from ..geometry.memory import (available_memory, check_memory, memory_bytes,  # noqa: F401
                               memory_estimate, particle_bound)
from ..geometry.schema import check_geometry
from ..registry import default_registry
from ..scheme.build import build_simulation, fresh_components  # noqa: F401 (the case's API)
from ..scheme.health import HEALTH_PARAMS
from ..scheme.stage_table import check_stages
from .overrides import override_mapping, parse_overrides, parse_value, set_dotted  # noqa: F401

SECTIONS: dict[str, dict[str, Param]] = {
    "case": {
        "name": Param("case", "a name for the run", kind=str),
        "dimensions": Param(2, "number of space dimensions D (only 2 is implemented)", kind=int,
                            low=2, high=2),
        "spacing": Param(REQUIRED, "initial particle spacing l0", low=0.0, low_open=True,
                         unit="m"),
    },
    "fluid": {
        "density": Param(1000.0, "rho", low=0.0, low_open=True, unit="kg/m^3"),
        "viscosity": Param(1.0e-6, "kinematic viscosity nu", low=0.0, unit="m^2/s"),
        "gravity": Param([0.0, -9.81], "body acceleration", kind=list, length=2, unit="m/s^2"),
    },
    "time": {
        "dt": Param(REQUIRED, "time step", low=0.0, low_open=True, unit="s"),
        "end": Param(REQUIRED, "end time", low=0.0, low_open=True, unit="s"),
    },
    "influence_radius": {
        "number_density": Param(2.1, "re for number density and free surface, in l0",
                                low=1.0, low_open=True, high=6.0),
        "gradient": Param(2.1, "re for gradient and divergence, in l0 (when not given: the "
                               "gradient model's own, 2.1 but 2.8 for quintic-pair)", low=1.0,
                          low_open=True, high=6.0),
        "laplacian": Param(3.1, "re for the Laplacian (viscosity, PPE), in l0", low=1.0,
                           low_open=True, high=6.0),
    },
    "scheme": {
        "preset": Param("default", "the set of models for the families a case does not name: "
                                   "default or paper", kind=str),
        "clamp_negative_pressure": Param(True, "set P < 0 to 0 after the solve", kind=bool),
        "correction_pressure": Param("clamped", "the pressure the velocity correction "
                                     "applies: the clamped field, or the PPE's solution "
                                     "(solved), so that an exact projection stays exact where "
                                     "the solve went below zero", kind=str,
                                     choices=("clamped", "solved")),
        "neighbor_skin": Param(0.3, "how much farther than the largest radius the neighbour "
                                    "search reaches, in l0: its lists serve the next steps until "
                                    "a particle has moved half of it (0: a search every step; "
                                    "the same results either way)", low=0.0, high=2.0),
        "compressibility": Param(0.0, "quasi-compressibility alpha of the PPE (0: incompressible)",
                                 low=0.0, high=1.0e-3, unit="1/Pa"),
    },
    # the run's checks are the health module's; the memory check is made here, before a build
    "health": {
        **HEALTH_PARAMS,
        "memory_fraction": Param(0.8, "largest share of the machine's available memory a case "
                                      "may need (its estimate), checked before it is built",
                                 low=0.0, low_open=True, high=100.0),
    },
    "output": {
        "every": Param(0.01, "simulated time between snapshots", low=0.0, low_open=True,
                       unit="s"),
        "snapshots": Param(True, "write particle snapshots", kind=bool),
        "progress_every": Param(2.0, "wall-clock seconds between progress lines", low=0.0,
                                unit="s"),
        "plots": Param(True, "draw the plots into plots/ when the run ends", kind=bool),
        "checkpoint_every": Param(0.5, "simulated time between checkpoints (0: none)", low=0.0,
                                  unit="s"),
        "checkpoint_wall_every": Param(600.0, "wall-clock time between checkpoints (0: none)",
                                       low=0.0, unit="s"),
        "checkpoints_kept": Param(2, "the newest checkpoints kept (0: every one, each stage's "
                                     "state for a later look or rerun)", kind=int, low=0),
        "plot_times": Param([], "times of the particle snapshots to draw (none: six spread "
                                "over the run)", kind=list, low=0.0, unit="s"),
    },
}

TOP_LEVEL = list(SECTIONS) + ["geometry", "motion", "components", "probes", "stages"]


@dataclass
class Case:
    """A validated case: ``values`` holds every field with defaults filled in."""

    values: dict[str, Any]
    text: str = ""
    source: str = ""
    #: what was set on top of the file, {dotted path: value}, in the order applied
    overrides: dict[str, Any] = field(default_factory=dict)
    components: dict[str, Any] = field(default_factory=dict)

    @property
    def spacing(self) -> float:
        return self.values["case"]["spacing"]


def load_case(path: str | Path, overrides=(), registry: Registry | None = None) -> Case:
    """Read, override and validate a case file."""
    text = read_text(path, "case file")
    return case_from_text(text, overrides, registry, source=str(path))


def case_from_text(text: str, overrides=(), registry: Registry | None = None,
                   source: str = "<text>") -> Case:
    """Parse, override and validate; ``overrides`` as :func:`override_mapping` takes them."""
    raw = parse_toml(text, source)
    mapping = override_mapping(overrides)
    for dotted, value in mapping.items():
        set_dotted(raw, dotted, copy.deepcopy(value))
    case = validate(raw, registry)
    case.text, case.source, case.overrides = text, source, mapping
    return case


#: more time steps than this in one run is a unit slip, not a case (a year of wall time at 30 ms)
MOST_STEPS = 1e9


def validate(raw: dict, registry: Registry | None = None) -> Case:
    registry = registry or default_registry()
    raw = copy.deepcopy(raw)
    for key in raw:
        if key not in TOP_LEVEL:
            raise CaseError(key, suggest(key, TOP_LEVEL))
    values = {name: check_table(raw.get(name, {}), params, name)
              for name, params in SECTIONS.items()}
    check_folder_name("case.name", values["case"]["name"])
    steps = values["time"]["end"] / values["time"]["dt"]
    if not steps <= MOST_STEPS:
        raise CaseError("time.dt", f"time.end / time.dt = {steps:.3g} steps; more than "
                                   f"{MOST_STEPS:.0e} is taken for a unit slip and refused")
    if values["time"]["end"] < values["time"]["dt"]:
        raise CaseError("time.end", f"{values['time']['end']!r} s is shorter than one time step "
                                    f"(time.dt = {values['time']['dt']!r} s)")
    values["geometry"] = check_geometry(raw.get("geometry"), values["case"]["spacing"])
    components = _components(raw, registry, values["scheme"]["preset"])
    if "gradient" not in raw.get("influence_radius", {}):
        values["influence_radius"]["gradient"] = float(components["gradient"].radius)
    components["motion"].check_end_time(values["time"]["end"])
    _check_motion(components["motion"], values)
    values["motion"] = components["motion"].describe()
    values["components"] = {family: c.describe() for family, c in components.items()
                            if family != "motion"}
    values["probes"] = _probes(raw.get("probes", []), values, registry)
    values["stages"] = check_stages(raw.get("stages", []), registry)
    return Case(values, components=components)


def _check_motion(motion, values: dict) -> None:
    """The tank's corners, sampled over the run, may not travel farther than a hundred tank
    sizes, nor faster than half a spacing per step: beyond either the neighbour search and the
    wall treatment break down (an amplitude of 1e300 crashed the process in the binning)."""
    tank = values["geometry"]["tank"]
    spacing, dt, end = values["case"]["spacing"], values["time"]["dt"], values["time"]["end"]
    size = max(tank["width"], tank["height"])
    corners = np.array([[0.0, 0.0], [tank["width"], 0.0], [0.0, tank["height"]],
                        [tank["width"], tank["height"]]])
    farthest = fastest = 0.0
    with np.errstate(all="ignore"):
        for t in np.linspace(0.0, end, 2001):
            moved, velocity = motion.rigid_transform(float(t), corners)
            farthest = max(farthest, float(np.max(np.abs(moved - corners))))
            fastest = max(fastest, float(np.max(np.linalg.norm(velocity, axis=1))))
    if not np.isfinite(farthest) or farthest > 100.0 * size:
        raise CaseError("motion", f"moves the tank {farthest:.3g} m, more than 100 tank sizes "
                                  f"({100.0 * size:.3g} m)")
    if not np.isfinite(fastest) or fastest * dt > 0.5 * spacing:
        raise CaseError("motion", f"moves the walls at up to {fastest:.3g} m/s, "
                                  f"{fastest * dt / spacing:.3g} spacings per step; at most 0.5 "
                                  f"(lower time.dt, or the amplitude or frequency)")


def _components(raw: dict, registry: Registry, preset: str = "default") -> dict:
    from ..models import PRESETS, preset_entry

    if preset not in PRESETS:
        raise CaseError("scheme.preset", f"unknown preset {preset!r}; known: "
                                         f"{', '.join(PRESETS)}")
    defaults = PRESETS[preset]
    tables = raw.get("components", {})
    if not isinstance(tables, dict):
        raise CaseError("components", f"got {tables!r}; expected a table of families")
    families = [f for f in FAMILIES if f != "motion"]
    for family in tables:
        if family not in families:
            raise CaseError(join("components", family), suggest(family, families))
    components = {}
    for family in families:
        preset_table = preset_entry(defaults[family])
        table = tables.get(family, preset_table)
        if isinstance(table, dict) and "type" not in table:
            table = {**preset_table, **table}
        components[family] = registry.create(family, table, f"components.{family}")
    motion = raw.get("motion", {"type": defaults["motion"]})
    if isinstance(motion, dict) and "type" not in motion:
        motion = {"type": defaults["motion"], **motion}
    components["motion"] = registry.create("motion", motion, "motion")
    return components


def _probes(raw: Any, values: dict, registry: Registry) -> list[dict]:
    if not isinstance(raw, list):
        raise CaseError("probes", "expected a list of tables ([[probes]])")
    out, names = [], set()
    for k, probe in enumerate(raw):
        where = f"probes.{k}"
        if not isinstance(probe, dict):
            raise CaseError(where, f"got {probe!r}; expected a table")
        kind = probe.get("type", "pressure")
        if not isinstance(kind, str) or kind not in registry.probes:
            raise CaseError(f"{where}.type", f"{kind!r} is not a probe type; known: "
                                             f"{', '.join(sorted(registry.probes))}")
        cls = registry.probes[kind].cls
        probe = check_table(probe, cls.schema(), where)
        # a column of probes.csv: an identifier (no comma or newline to break a row, nothing
        # the table reader would rename), and not one of the table's own columns
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]{0,63}", probe["name"]) \
                or probe["name"] in ("step", "time"):
            raise CaseError(f"{where}.name", f"{probe['name'][:40]!r} is not a probe name: "
                                             f"letters, digits and '_', not starting with a "
                                             f"digit, at most 64, not 'step' or 'time'")
        if probe["name"] in names:
            raise CaseError(f"{where}.name", f"{probe['name']!r} is used by another probe")
        names.add(probe["name"])
        probe["type"] = kind
        cls.check(probe, values, where)
        out.append(probe)
    return out
