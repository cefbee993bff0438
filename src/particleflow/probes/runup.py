"""``runup``: the top of the highest fluid particle (its centre + l0/2) within half a window of
x. At a wall this is the run-up; every splash above the gauge counts, as on a wave probe
wire."""

from __future__ import annotations

import numpy as np

from ..core.params import REQUIRED, Param
from ..core.probe import GaugeProbe
from .loops import column_top


class RunUpProbe(GaugeProbe):
    probe_type = "runup"
    reference = "highest fluid particle in a column (a wave-probe wire)"
    params = {
        "x": Param(REQUIRED, "gauge position across the tank, tank frame", unit="m"),
        "window": Param(2.0, "width of the column searched, in l0", low=0.0, low_open=True,
                        high=20.0),
    }

    def __init__(self, table, values):
        super().__init__(table, values)
        self.x = table["x"]
        self.spacing = values["case"]["spacing"]
        self.window = table["window"] * self.spacing

    def read(self, simulation) -> float:
        state = simulation.state
        origin, axes = self.frame(simulation)
        top = column_top(state.position, simulation.fluid, origin, axes, self.x,
                         0.5 * self.window)
        return float(top + 0.5 * self.spacing) if np.isfinite(top) else 0.0
