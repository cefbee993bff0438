"""``elevation``: the height of the free surface at x (both in the tank frame), found along the
vertical as the lowest height where the fluid's kernel sum falls to half of what a full
neighbourhood would hold there (SPH codes' wave gauges). A splashed particle above a crest does
not count: one particle holds less than half the sum."""

from __future__ import annotations

import numpy as np

from ..core.params import REQUIRED, Param
from ..core.probe import GaugeProbe
from .loops import lattice_sum, surface_height


class ElevationProbe(GaugeProbe):
    probe_type = "elevation"
    reference = "kernel-sum wave gauge (half the interior sum), as SPH codes' gauges"
    params = {
        "x": Param(REQUIRED, "gauge position across the tank, tank frame", unit="m"),
        "support": Param(3.0, "radius of the kernel sum that finds the surface, in l0",
                         low=2.0, high=10.0),
    }

    def __init__(self, table, values):
        super().__init__(table, values)
        tank = values["geometry"]["tank"]
        self.x = table["x"]
        self.spacing = spacing = values["case"]["spacing"]
        support = table["support"]
        #: the roof's height: water pressed against it reads the roof, not the wall above
        self.ceiling = tank["height"] if tank["roof"] else np.inf
        self.radius = support * spacing
        # the kernel sum of a full lattice around a point: the interior value of the sum
        self.normal = lattice_sum(self.radius, spacing)

    def read(self, simulation) -> float:
        state = simulation.state
        origin, axes = self.frame(simulation)
        height = surface_height(state.position, simulation.fluid, ~simulation.fluid, origin,
                                axes, self.x, self.radius, 0.25 * self.spacing, 0.0,
                                self.normal)
        return float(min(height, self.ceiling))
