"""Case files: TOML in, a validated case out, and the simulation built from it.

Every field is checked before any work: types, ranges, geometry that fits, components that exist
and parameters they accept. Unknown keys are errors with the nearest known key suggested. A case
file is only data: nothing in it is executed.
"""

from __future__ import annotations

import copy
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import CaseError
from ..core.interfaces import FAMILIES
from ..core.params import REQUIRED, Param, check_folder_name, check_table, join, suggest
from ..core.registry import Registry
from ..scheme.health import HEALTH_PARAMS
from ..scheme.stage_table import build_pipeline, check_stages
from ..registry import default_registry
from ..core.toml_input import parse_toml, read_text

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
        "gradient": Param(2.1, "re for gradient and divergence, in l0", low=1.0, low_open=True,
                          high=6.0),
        "laplacian": Param(3.1, "re for the Laplacian (viscosity, PPE), in l0", low=1.0,
                           low_open=True, high=6.0),
    },
    "scheme": {
        "preset": Param("default", "the set of models for the families a case does not name: "
                                   "default or paper", kind=str),
        "clamp_negative_pressure": Param(True, "set P < 0 to 0 after the solve", kind=bool),
        "neighbor_skin": Param(0.0, "extra neighbour-search reach, in l0", low=0.0, high=2.0),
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
        "plot_times": Param([], "times of the particle snapshots to draw (none: six spread "
                                "over the run)", kind=list, low=0.0, unit="s"),
    },
}

TANK = {
    "width": Param(REQUIRED, "inner width L", low=0.0, low_open=True, unit="m"),
    "height": Param(REQUIRED, "inner height H", low=0.0, low_open=True, unit="m"),
    "fill_depth": Param(0.0, "depth d of water filling the whole width (0: none)", low=0.0,
                        unit="m"),
    "roof": Param(False, "close the tank at the top", kind=bool),
}
BAFFLES = {
    "h_over_d": Param(None, "height of the plates' mid-plane over the fill depth", low=0.0,
                      low_open=True),
    "height": Param(None, "height of the plates' mid-plane above the bottom (instead of "
                          "h_over_d)", low=0.0, low_open=True, unit="m"),
    "w_over_L": Param(None, "reach of each plate into the tank over the tank width", low=0.0,
                      low_open=True, high=0.5, high_open=True),
    "width": Param(None, "reach of each plate into the tank (instead of w_over_L)", low=0.0,
                   low_open=True, unit="m"),
    "layers": Param(3, "plate thickness in lattice rows (wall, dummy core, wall)", kind=int,
                    low=2, high=20),
}
BLOCK = {
    "origin": Param(REQUIRED, "lower-left corner in the tank frame", kind=list, length=2,
                    unit="m"),
    "size": Param(REQUIRED, "width and height", kind=list, length=2, low=0.0, low_open=True,
                  unit="m"),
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


def parse_value(text: str) -> Any:
    """A value given on the command line, read as TOML (``0.5``, ``"pnd"``, ``[1, 2]``).

    Bare words that are not TOML values are taken as strings, so ``type=pnd`` works.
    """
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except (tomllib.TOMLDecodeError, RecursionError, ValueError):
        return text


def set_dotted(table: dict, path: str, value: Any) -> None:
    """Set ``a.b.c`` (list items by index: ``probes.0.radius``) in a nested dict."""
    keys = path.split(".")
    if not path or any(not key for key in keys):
        raise CaseError(path, "an override needs a dotted path like time.end=0.5")
    node: Any = table
    for depth, key in enumerate(keys[:-1]):
        where = ".".join(keys[: depth + 1])
        if isinstance(node, list):
            node = _list_item(node, key, where)
            continue
        if key not in node:
            node[key] = {}
        node = node[key]
        if not isinstance(node, (dict, list)):
            raise CaseError(where, f"is a value ({node!r}), not a table")
    last = keys[-1]
    if isinstance(node, list):
        index = _index(node, last, path)
        node[index] = value
    else:
        node[last] = value


def _index(items: list, key: str, where: str) -> int:
    if not key.isdigit() or int(key) >= len(items):
        raise CaseError(where, f"{key!r} is not an index of this list of {len(items)} entries")
    return int(key)


def _list_item(items: list, key: str, where: str):
    return items[_index(items, key, where)]


def parse_overrides(overrides: list[str]) -> list[tuple[str, Any]]:
    out = []
    for item in overrides:
        if "=" not in item:
            raise CaseError(item, "an override must look like dotted.path=value")
        path, text = item.split("=", 1)
        out.append((path.strip(), parse_value(text.strip())))
    return out


def override_mapping(overrides) -> dict[str, Any]:
    """Overrides as the one form used past the command line: {dotted path: value}, in the
    order applied. Takes such a mapping, or ``path=value`` strings as the command line gives
    them (values read as TOML; a repeated path takes the last value, at the last place); a
    manifest written before the mapping existed holds such strings."""
    if isinstance(overrides, dict):
        return dict(overrides)
    out: dict[str, Any] = {}
    for path, value in parse_overrides(list(overrides)):
        out.pop(path, None)
        out[path] = value
    return out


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
    values["geometry"] = _geometry(raw.get("geometry"), values["case"]["spacing"])
    components = _components(raw, registry, values["scheme"]["preset"])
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


def _geometry(raw: Any, spacing: float) -> dict:
    from ..geometry.shapes import cell_count

    if raw is None:
        raise CaseError("geometry.tank", "missing; a case needs a tank")
    if not isinstance(raw, dict):
        raise CaseError("geometry", f"got {raw!r}; expected a table")
    for key in raw:
        if key not in ("tank", "blocks"):
            raise CaseError(join("geometry", key), suggest(key, ["tank", "blocks"]))
    if "tank" not in raw:
        raise CaseError("geometry.tank", "missing; a case needs a tank")
    tank = check_table(raw["tank"], TANK, "geometry.tank", ignore=("baffles",))
    cell_count(tank["width"], spacing, "geometry.tank.width")
    cell_count(tank["height"], spacing, "geometry.tank.height")
    if tank["fill_depth"] > tank["height"]:
        raise CaseError("geometry.tank.fill_depth", f"{tank['fill_depth']!r} m is deeper than the "
                                                    f"tank (height {tank['height']!r} m)")
    if tank["fill_depth"] > 0:
        cell_count(tank["fill_depth"], spacing, "geometry.tank.fill_depth")
    if "baffles" in raw["tank"]:
        tank["baffles"] = _baffles(raw["tank"]["baffles"], tank, spacing)
    blocks_raw = raw.get("blocks", [])
    if not isinstance(blocks_raw, list):
        raise CaseError("geometry.blocks", "expected a list of tables ([[geometry.blocks]])")
    blocks = []
    for k, block in enumerate(blocks_raw):
        where = f"geometry.blocks.{k}"
        block = check_table(block, BLOCK, where)
        for d, (low, size, top) in enumerate(zip(block["origin"], block["size"],
                                                 (tank["width"], tank["height"]))):
            if low < -1e-12 or low + size > top + 1e-9 * spacing:
                raise CaseError(f"{where}.origin", f"the block {block['origin']} + {block['size']}"
                                                   f" does not fit inside the tank [0, {top}] "
                                                   f"along axis {d}")
        blocks.append(block)
    if tank["fill_depth"] == 0 and not blocks:
        raise CaseError("geometry", "no fluid: give geometry.tank.fill_depth or [[geometry.blocks]]")
    return {"tank": tank, "blocks": blocks}


def _baffles(raw: Any, tank: dict, spacing: float) -> dict:
    """Resolve h/d, w/L or metres into one placement, refusing plates that do not fit."""
    from ..geometry.shapes import baffle_rows

    where = "geometry.tank.baffles"
    baffles = check_table(raw, BAFFLES, where)
    for relative, absolute, scale, name in (("h_over_d", "height", tank["fill_depth"], "d"),
                                            ("w_over_L", "width", tank["width"], "L")):
        given = [k for k in (relative, absolute) if baffles[k] is not None]
        if len(given) != 1:
            raise CaseError(where, f"give exactly one of {relative} and {absolute} (got "
                                   f"{' and '.join(given) or 'neither'})")
        if given[0] == relative:
            if scale <= 0:
                raise CaseError(f"{where}.{relative}", f"needs geometry.tank.fill_depth ({name})"
                                                       f" > 0; give {absolute} in metres instead")
            baffles[absolute] = baffles[relative] * scale
        elif scale > 0:
            baffles[relative] = baffles[absolute] / scale
    height, reach, layers = baffles["height"], baffles["width"], baffles["layers"]
    first = baffle_rows(height, layers, spacing)
    bottom, top = first * spacing, (first + layers) * spacing
    if bottom < spacing - 1e-9 * spacing:
        raise CaseError(f"{where}.height", f"a plate of {layers} rows at {height:g} m reaches "
                                           f"down to {bottom:g} m: it must leave at least one "
                                           f"row of fluid above the bottom")
    if top > tank["height"] - spacing + 1e-9 * spacing:
        raise CaseError(f"{where}.height", f"a plate of {layers} rows at {height:g} m reaches "
                                           f"{top:g} m, at or above the roof ({tank['height']:g} m"
                                           f" less one row)")
    columns = int(round(reach / spacing))
    if columns < 1:
        raise CaseError(f"{where}.width", f"{reach:g} m is less than one spacing ({spacing:g} m)")
    if 2 * columns >= round(tank["width"] / spacing):
        raise CaseError(f"{where}.width", f"{reach:g} m is half the tank width "
                                          f"({tank['width']:g} m) or more: the plates would meet")
    baffles["placed_height"] = (first + 0.5 * layers) * spacing
    baffles["placed_width"] = columns * spacing
    return baffles


def _components(raw: dict, registry: Registry, preset: str = "default") -> dict:
    from ..models import PRESETS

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
        table = tables.get(family, {"type": defaults[family]})
        if isinstance(table, dict) and "type" not in table:
            table = {"type": defaults[family], **table}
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


def fresh_components(case: Case, registry: Registry | None = None) -> dict:
    """New instances of the case's components, built from its validated values: a simulation
    must not share a component (the AMG solver's hierarchy, a cached matrix) with another built
    from the same case."""
    registry = registry or default_registry()
    v = case.values
    components = {family: registry.create(family, dict(table), f"components.{family}")
                  for family, table in v["components"].items()}
    components["motion"] = registry.create("motion", dict(v["motion"]), "motion")
    return components


#: memory of a run: a fixed part (Python, numba, the compiled loops) and a part per particle
#: (state, neighbour lists, PPE matrix, AMG hierarchy). Measured (peak RSS after 12 steps of
#: the coarse sloshing case at 8, 4 and 2 mm: 208, 227, 294 MB for 4,108, 14,380 and 53,524
#: particles): 1.7-1.9 kB a particle; 2.5 kB leaves room for disordered flows' longer lists
MEMORY_BASE_BYTES, MEMORY_PER_PARTICLE_BYTES = 250e6, 2.5e3


def particle_bound(values: dict, layers: int) -> int:
    """An upper bound on the particles of a case: its tank's lattice with the wall layers."""
    tank, spacing = values["geometry"]["tank"], values["case"]["spacing"]
    across = round(tank["width"] / spacing) + 2 * layers
    up = round(tank["height"] / spacing) + 2 * layers
    return int(across) * int(up)


def available_memory() -> float | None:
    """Bytes of memory available now (Linux and most Unix); None where it cannot be read."""
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES")) * float(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def memory_bytes(particles: int) -> float:
    """The estimated memory of a run of this many particles."""
    return MEMORY_BASE_BYTES + MEMORY_PER_PARTICLE_BYTES * particles


def memory_estimate(values: dict, layers: int) -> tuple[int, float]:
    """(particle bound, estimated bytes) of a case."""
    count = particle_bound(values, layers)
    return count, memory_bytes(count)


def check_memory(values: dict, layers: int) -> None:
    """Refuse a case whose estimate exceeds ``health.memory_fraction`` of the memory available
    (a 100 m x 100 m tank at 10 mm, 10^8 particles, allocated until the machine ran out)."""
    count, needed = memory_estimate(values, layers)
    available = available_memory()
    share = values["health"]["memory_fraction"]
    if available is not None and needed > share * available:
        raise CaseError("geometry.tank", f"up to {count:,} particles need about "
                                         f"{needed / 1e9:.3g} GB; {available / 1e9:.3g} GB is "
                                         f"available and health.memory_fraction = {share} "
                                         f"allows {share * available / 1e9:.3g} GB")


def build_simulation(case: Case, registry: Registry | None = None):
    """The simulation a validated case describes, with components of its own."""
    from ..geometry.layout import layout
    from ..core.state import ParticleState
    from ..scheme.settings import Settings
    from ..scheme.simulation import Simulation

    v = case.values
    spacing = v["case"]["spacing"]
    radii = {use: ratio * spacing for use, ratio in v["influence_radius"].items()}
    components = fresh_components(case, registry)
    wall_layers, dummy_layers = components["boundary"].layers(spacing, radii)
    check_memory(v, wall_layers + dummy_layers)
    position, kind = layout(v["geometry"], spacing, wall_layers, dummy_layers)
    state = ParticleState(position, np.zeros_like(position), kind)
    settings = Settings(
        spacing=spacing, density=v["fluid"]["density"], viscosity=v["fluid"]["viscosity"],
        gravity=np.array(v["fluid"]["gravity"], dtype=np.float64), dt=v["time"]["dt"],
        end_time=v["time"]["end"], radii=radii,
        clamp_negative_pressure=v["scheme"]["clamp_negative_pressure"],
        neighbor_skin=v["scheme"]["neighbor_skin"] * spacing,
        compressibility=v["scheme"]["compressibility"])
    registry = registry or default_registry()
    probes = [registry.probes[probe["type"]].cls(probe, v) for probe in v["probes"]]
    pipeline = build_pipeline(v.get("stages", []), registry)
    return Simulation(state, components, settings, probes, pipeline)
