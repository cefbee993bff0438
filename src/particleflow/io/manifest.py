"""The run folder's manifest.json: what ran, with which parts, on which versions."""

from __future__ import annotations

import json
import platform
import sys
from datetime import datetime, timezone
from importlib import metadata

from ..core.state import KIND_NAMES

PACKAGES = ("particleflow", "numpy", "scipy", "numba", "pyamg", "meshio", "pluggy", "matplotlib")


def package_versions() -> dict[str, str]:
    versions = {"python": sys.version.split()[0]}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def probe_notices(simulation) -> list[str]:
    """What the probes say a user should know before trusting their series (a pressure probe
    inside a baffle plate)."""
    return [probe.notice for probe in simulation.probes if getattr(probe, "notice", None)]


def build_manifest(case, simulation, registry) -> dict:
    state = simulation.state
    providers = {family: registry.families[family][c.name].distribution
                 for family, c in case.components.items() if c.name in registry.families[family]}
    return {
        "format": "particleflow-run/1",
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "status": "running",
        "case_source": case.source,
        "overrides": case.overrides,
        "components": case.values["components"] | {"motion": case.values["motion"]},
        "component_distributions": providers,
        "case": case.values,
        "case_text": case.text,
        "stages": list(simulation.pipeline.names),
        "notices": probe_notices(simulation),
        "particles": {"total": int(state.count)} | {
            name: int((state.kind == code).sum()) for code, name in KIND_NAMES.items()},
        "reference": {"n0": simulation.n0, "lambda": simulation.lam,
                      "surface_vector_norm": simulation.surface_vector_norm},
        "versions": package_versions(),
        "platform": platform.platform(),
    }


def dumps(manifest: dict) -> str:
    return json.dumps(manifest, indent=2, default=float) + "\n"
