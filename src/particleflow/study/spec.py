"""A study file: a base case and what varies, expanded into cases and validated before any runs.

    [study]
    name = "baffle_sweep"
    base = "../sloshing_coarse.toml"   # relative to the study file
    include_base = true                # also run the base itself (the reference for fractions)

    [set]                              # overrides given to every case
    "time.end" = 3.5

    [grid]                             # every combination of these axes
    "geometry.tank.baffles.h_over_d" = [0.2, 0.3, 0.4]
    "geometry.tank.baffles.w_over_L" = [0.1, 0.2]

    [swaps]                            # one case per entry, one swap at a time (ablation)
    "components.source" = ["pnd", { type = "mixed", gamma = 0.05 }]

    [resolutions]                      # one case per spacing; dt scaled with the spacing
    spacing = [0.008, 0.004]

    [[cases]]                          # listed override sets, each a case
    label = "5.56 mm"
    "case.spacing" = 0.0055556

    [metrics]
    after = 2.33                       # s: peaks over t >= after (the steady periods)
    smooth = 0.01                      # s: moving mean before the peak (0: raw per-step values)

Paths are dotted, as ``--set`` takes them; nested tables are read as paths too
(``[grid.geometry.tank.baffles]`` with ``h_over_d = [...]``). A swap replaces the family's
whole table, so parameters of the base's component never leak into another one.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.errors import CaseError
from ..core.toml_input import parse_toml, read_text
from ..core.params import REQUIRED, Param, check_folder_name, check_table, suggest
from ..io.case_file import Case, set_dotted, validate

SECTIONS = ("study", "set", "grid", "swaps", "resolutions", "cases", "metrics", "plots")
STUDY = {
    "name": Param(REQUIRED, "the study's name", kind=str),
    "base": Param(REQUIRED, "the base case file, relative to the study file", kind=str),
    "include_base": Param(True, "also run the base case itself", kind=bool),
}
METRICS = {
    "after": Param(0.0, "peaks over t >= after", low=0.0, unit="s"),
    "smooth": Param(0.0, "moving mean of pressures before the peak (0: raw)", low=0.0,
                    unit="s"),
}
PLOTS = {
    "probes": Param([], "pressure probes drawn in the sweep plots (default: all)", kind=list,
                    item=str),
}


@dataclass
class StudyCase:
    """One case of a study: its folder name, what kind of variation made it, and its overrides
    (dotted path -> value) on top of the base case."""

    id: str
    variation: str                 # base, grid, swap, resolution or case
    varied: dict[str, Any]         # the values this case varies, by dotted path
    overrides: dict[str, Any]      # everything set on the base ([set] first, then varied)
    case: Case | None = None       # the validated case, filled by expand()

    @property
    def fingerprint(self) -> str:
        """A digest of everything the case's results depend on: a rerun reuses a folder only
        if it matches. The output and health sections are left out: snapshot cadence, plots,
        checkpoints and health options do not change what a finished run computed."""
        return values_fingerprint(self.case.values if self.case else self.overrides)


def values_fingerprint(values: dict) -> str:
    """The digest of a case's validated values (a run manifest's ``case``), output and health
    sections left out, and each component's table completed with what its parameters added
    later say a run without them ran with (:func:`_completed`)."""
    kept = {k: v for k, v in values.items() if k not in ("output", "health")}
    if isinstance(kept.get("components"), dict):
        kept["components"] = _completed(kept["components"])
    text = json.dumps(kept, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _completed(components: dict) -> dict:
    """Each component's table with the keys a run recorded before they existed lacks, filled
    with the value such a run ran with (``Param.absent``).

    A parameter added to a component (the wall collision's ``wall_normal``, whose "pair" is
    how every earlier run collided) changed every case's digest, so the runs made before it no
    longer matched their own study cases and would have been run again. A run without the key
    now matches a case that sets the ``absent`` value, and no other: a default changed later
    does not make the old runs match it. A parameter that says no ``absent``, and a table whose
    component is not registered here (a plugin not installed), are compared as recorded."""
    from ..core.errors import CaseError
    from ..core.params import NOT_SAID
    from ..registry import default_registry

    registry = default_registry()
    completed = {}
    for family, table in components.items():
        try:
            params = registry.get(family, table.get("type")).params
        except (CaseError, AttributeError, TypeError):
            completed[family] = table
            continue
        completed[family] = {**{key: param.absent for key, param in params.items()
                                if key not in table and param.absent is not NOT_SAID},
                             **table}
    return completed


@dataclass
class Study:
    name: str
    source: Path
    base_path: Path
    base_text: str
    include_base: bool
    common: dict[str, Any]
    grid: dict[str, list]
    swaps: dict[str, list]
    resolutions: list[float]
    listed: list[dict[str, Any]]
    metrics: dict[str, float]
    plots: dict[str, Any]
    cases: list[StudyCase] = field(default_factory=list)

    @property
    def varied_paths(self) -> list[str]:
        paths: list[str] = []
        for case in self.cases:
            paths += [p for p in case.varied if p not in paths]
        return paths


def _flatten(table: Any, where: str, prefix: str = "") -> dict[str, Any]:
    """Nested tables to dotted paths; lists and scalars are leaves, and so is a table given
    for a whole component (``components.<family>``), which replaces the base's table."""
    if not isinstance(table, dict):
        raise CaseError(where, f"must be a table of dotted paths, not {table!r}")
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and not re.fullmatch(r"components\.[^.]+", path):
            out.update(_flatten(value, f"{where}.{key}", f"{path}."))
        else:
            out[path] = value
    return out


def _axes(raw: dict, section: str) -> dict[str, list]:
    axes = _flatten(raw.get(section, {}), section)
    for path, values in axes.items():
        if not isinstance(values, list) or not values:
            raise CaseError(f"{section}.{path}", f"must be a non-empty list of values, not "
                                                  f"{values!r}")
    return axes


def value_label(value: Any) -> str:
    if isinstance(value, dict):
        rest = [f"{k}={value_label(v)}" for k, v in value.items() if k != "type"]
        return "+".join(([str(value["type"])] if "type" in value else []) + rest)
    return f"{value:g}" if isinstance(value, float) else str(value)


def _identifier(varied: dict[str, Any]) -> str:
    text = "_".join(f"{path.rsplit('.', 1)[-1]}={value_label(v)}" for path, v in varied.items())
    return re.sub(r"[^A-Za-z0-9_.=+-]", "-", text) or "base"


def load_study(path: str | Path) -> Study:
    """Read a study file and its base case, expand and validate every case (no runs)."""
    path = Path(path)
    raw = parse_toml(read_text(path, "study file"), str(path))
    return study_from_dict(raw, path)


def study_from_dict(raw: dict, source: Path) -> Study:
    for key in raw:
        if key not in SECTIONS:
            raise CaseError(key, suggest(key, list(SECTIONS)))
    head = check_table(raw.get("study", {}), STUDY, "study")
    base_path = (source.parent / head["base"]).resolve()
    base_text = read_text(base_path, "the base case", "study.base")
    listed = raw.get("cases", [])
    if not isinstance(listed, list) or not all(isinstance(c, dict) for c in listed):
        raise CaseError("cases", "must be an array of tables ([[cases]])")
    resolutions = raw.get("resolutions", {})
    if not isinstance(resolutions, dict) or set(resolutions) - {"spacing"}:
        raise CaseError("resolutions", "takes one key, spacing = [list of l0 in m]")
    spacings = resolutions.get("spacing", [])
    if not isinstance(spacings, list) or not all(
            isinstance(s, (int, float)) and s > 0 for s in spacings):
        raise CaseError("resolutions.spacing", f"must be a list of positive numbers (m), not "
                                               f"{spacings!r}")
    check_folder_name("study.name", head["name"])
    study = Study(
        name=head["name"], source=source, base_path=base_path, base_text=base_text,
        include_base=head["include_base"], common=_flatten(raw.get("set", {}), "set"),
        grid=_axes(raw, "grid"), swaps=_axes(raw, "swaps"),
        resolutions=[float(s) for s in spacings],
        listed=[_flatten(c, f"cases.{i}") for i, c in enumerate(listed)],
        metrics=check_table(raw.get("metrics", {}), METRICS, "metrics"),
        plots=check_table(raw.get("plots", {}), PLOTS, "plots"))
    expand(study)
    return study


def _base_values(study: Study) -> dict:
    return parse_toml(study.base_text, str(study.base_path))


def expand(study: Study) -> list[StudyCase]:
    """Fill ``study.cases``; each is validated as a case file is, and an error names the case
    and the path."""
    base = _base_values(study)
    base_dt = base.get("time", {}).get("dt")
    base_spacing = base.get("case", {}).get("spacing")
    planned: list[tuple[str, dict]] = []
    if study.include_base:
        planned.append(("base", {}))
    if study.grid:
        paths = list(study.grid)
        for combination in itertools.product(*(study.grid[p] for p in paths)):
            planned.append(("grid", dict(zip(paths, combination))))
    for path, entries in study.swaps.items():
        for entry in entries:
            if re.fullmatch(r"components\.[^.]+", path) and not isinstance(entry, dict):
                entry = {"type": entry}
            planned.append(("swap", {path: entry}))
    for spacing in study.resolutions:
        varied: dict[str, Any] = {"case.spacing": spacing}
        if base_dt is not None and base_spacing:
            varied["time.dt"] = base_dt * spacing / base_spacing
        planned.append(("resolution", varied))
    for entry in study.listed:
        entry = dict(entry)
        label = entry.pop("label", None)
        planned.append(("case", entry if label is None else {"label": label, **entry}))
    if not planned:
        raise CaseError("study", "varies nothing: give [grid], [swaps], [resolutions] or "
                                 "[[cases]], or include_base = true")
    names, listed = [], -1
    for variation, varied in planned:
        listed += variation == "case"
        label = varied.pop("label", None) if variation == "case" else None
        if label is not None:
            names.append(check_folder_name(f"cases.{listed}.label", str(label)))
        else:
            names.append(re.sub(r"[^A-Za-z0-9_.=+-]", "-", _identifier(varied)).lstrip("."))
    cases = []
    for identifier, (variation, varied) in zip(unique_names(names), planned):
        overrides = {**study.common, **varied}
        cases.append(StudyCase(identifier, variation, varied, overrides,
                               case=validate_case(study, base, identifier, overrides)))
    study.cases = cases
    return cases


def unique_names(names: list[str]) -> list[str]:
    """The names with each repeat given the first suffix ``-N`` (N = 2, 3, ...) that no other
    name has or gets, so two cases can never share a folder (``same``, ``same``, ``same-2``
    became two cases in one folder when the suffix was counted per name)."""
    taken, used, out = set(names), set(), []
    for name in names:
        candidate, number = name, 1
        while candidate in used or (candidate != name and candidate in taken):
            number += 1
            candidate = f"{name}-{number}"
        used.add(candidate)
        out.append(candidate)
    return out


def validate_case(study: Study, base: dict, identifier: str, overrides: dict) -> Case:
    try:
        return case_with_overrides(study.base_text, str(study.base_path), overrides, base)
    except CaseError as error:
        raise CaseError(f"case {identifier!r}: {error.path}", error.message) from None


def case_with_overrides(base_text: str, base_source: str, overrides: dict,
                        base: dict | None = None) -> Case:
    """The base case with ``overrides`` (dotted path -> value) set, validated. Workers call
    this too: a case travels to them as text and overrides, not as built objects."""
    raw = copy.deepcopy(base) if base is not None else parse_toml(base_text, base_source)
    for path, value in overrides.items():
        set_dotted(raw, path, copy.deepcopy(value))
    case = validate(raw)
    case.text, case.source = base_text, base_source
    case.overrides = dict(overrides)
    return case
