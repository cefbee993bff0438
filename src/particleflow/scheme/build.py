"""The simulation a validated case describes: its particles, components, probes and stages."""

from __future__ import annotations

import numpy as np

from ..core.errors import CaseError
from ..core.registry import Registry
from ..geometry.memory import check_memory
from ..registry import default_registry
from .stage_table import build_pipeline

# ``case`` below is a validated case (io.case_file.Case): only its ``values`` table is read, so
# this layer needs nothing of io, which sits above it


def fresh_components(case, registry: Registry | None = None) -> dict:
    """New instances of the case's components, built from its validated values: a simulation
    must not share a component (the AMG solver's hierarchy, a cached matrix) with another built
    from the same case."""
    registry = registry or default_registry()
    v = case.values
    components = {family: registry.create(family, dict(table), f"components.{family}")
                  for family, table in v["components"].items()}
    components["motion"] = registry.create("motion", dict(v["motion"]), "motion")
    return components


def _check_images(boundary, projection, gradient) -> None:
    """Refuse, before any particle is laid out, models that cannot take a boundary's mirror
    images: a projection whose matrix has no place for them, a gradient without eq. 4's pair
    form (the images join its rows in the correction)."""
    if not projection.takes_images:
        raise CaseError("components.boundary.type",
                        f"{boundary.name!r} walls need a projection that takes their mirror "
                        f"images ('exact', 'laplacian'), not {projection.name!r}")
    if not (hasattr(gradient, "pair_weight") and hasattr(gradient, "matrix_rows")):
        raise CaseError("components.gradient.type",
                        f"{boundary.name!r} walls need a gradient of eq. 4's pair form (the "
                        f"images join its pairs), not {gradient.name!r}")
    if getattr(gradient, "correction", "none") != "none":
        raise CaseError("components.gradient.correction",
                        f"{boundary.name!r} walls take eq. 4's plain pair form: a renormalised "
                        f"pair's matrices are not defined across a wall (use "
                        f"components.boundary.type = \"wall-dummy\" with a renormalised "
                        f"gradient)")


def build_simulation(case, registry: Registry | None = None):
    """The simulation a validated case describes, with components of its own."""
    from ..geometry.layout import layout
    from ..core.state import ParticleState
    from ..scheme.settings import Settings
    from ..scheme.simulation import Simulation

    v = case.values
    spacing = v["case"]["spacing"]
    radii = {use: ratio * spacing for use, ratio in v["influence_radius"].items()}
    components = fresh_components(case, registry)
    boundary, projection = components["boundary"], components["projection"]
    if boundary.needs_images:
        _check_images(boundary, projection, components["gradient"])
    boundary.configure(v["geometry"], spacing)
    wall_layers, dummy_layers = components["boundary"].layers(spacing, radii)
    check_memory(v, wall_layers + dummy_layers)
    position, kind, face, face_offset = layout(v["geometry"], spacing, wall_layers,
                                               dummy_layers,
                                               reach=v["influence_radius"]["gradient"])
    state = ParticleState(position, np.zeros_like(position), kind, face=face,
                          face_offset=face_offset)
    settings = Settings(
        spacing=spacing, density=v["fluid"]["density"], viscosity=v["fluid"]["viscosity"],
        gravity=np.array(v["fluid"]["gravity"], dtype=np.float64), dt=v["time"]["dt"],
        end_time=v["time"]["end"], radii=radii,
        clamp_negative_pressure=v["scheme"]["clamp_negative_pressure"],
        correction_pressure=v["scheme"]["correction_pressure"],
        neighbor_skin=v["scheme"]["neighbor_skin"] * spacing,
        compressibility=v["scheme"]["compressibility"])
    registry = registry or default_registry()
    probes = [registry.probes[probe["type"]].cls(probe, v) for probe in v["probes"]]
    pipeline = build_pipeline(v.get("stages", []), registry)
    for _, stage in pipeline.placed():
        stage.configure(v)
    return Simulation(state, components, settings, probes, pipeline)
