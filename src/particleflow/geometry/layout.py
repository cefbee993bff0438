"""The particles of a validated geometry table: fluid blocks, the tank, its baffles."""

from __future__ import annotations

import numpy as np

from ..core.errors import CaseError
from . import shapes


def layout(table: dict, spacing: float, wall_layers: int, dummy_layers: int,
           reach: float = np.inf):
    """Positions, kinds, faces and face offsets (geometry.shapes.baffles) of every particle,
    fluid first, in the tank frame at t = 0; ``reach`` (in l0): how far from the fluid an inner
    wall layer carries pressure."""
    tank = table["tank"]
    blocks = list(table["blocks"])
    if tank["fill_depth"] > 0:
        blocks.insert(0, {"origin": [0.0, 0.0], "size": [tank["width"], tank["fill_depth"]]})
    fluid = [shapes.fluid_block(b["origin"], b["size"], spacing, f"geometry.blocks.{k}")
             for k, b in enumerate(blocks)]
    fluid = np.concatenate(fluid) if fluid else np.empty((0, 2))
    plates = None
    if tank.get("baffles"):
        b = tank["baffles"]
        plates = shapes.baffles(tank["width"], spacing, b["height"], b["width"], b["layers"],
                                wall_layers)
        # the fill is laid out across the whole tank; the plates' cells are emptied of fluid
        fluid = shapes.without_overlap(fluid, plates[0], spacing)
    solids = [shapes.tank(tank["width"], tank["height"], spacing, wall_layers, dummy_layers,
                          roof=tank["roof"], reach=reach,
                          blocked=None if plates is None else plates[0])]
    if plates is not None:
        solids.append(plates)
    keys = np.round(fluid / spacing * 2).astype(np.int64)
    if np.unique(keys, axis=0).shape[0] != keys.shape[0]:
        raise CaseError("geometry.blocks", "fluid blocks overlap each other or the fill depth")
    return shapes.assemble([(fluid, shapes.fluid_kinds(len(fluid)))] + solids)
