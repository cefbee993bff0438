"""Probes of the whole fluid along one axis: ``extent``, the largest fluid coordinate (the
surge front of a dam break), and ``centroid``, the fluid's centre of mass in the tank frame (a
whole-tank signal of the sloshing mode, free of the particle-scale noise a single gauge
picks up)."""

from __future__ import annotations

from ..core.params import Param
from ..core.probe import Probe


class _AxisProbe(Probe):
    params = {"axis": Param(0, "0 for x, 1 for y (tank frame)", kind=int, low=0, high=1)}

    def __init__(self, table, values):
        super().__init__(table, values)
        self.axis = table["axis"]


class ExtentProbe(_AxisProbe):
    probe_type = "extent"
    reference = "largest fluid coordinate (a dam break's surge front)"

    def read(self, simulation) -> float:
        return float(simulation.state.position[simulation.fluid, self.axis].max())


class CentroidProbe(_AxisProbe):
    probe_type = "centroid"
    reference = "fluid centre of mass, tank frame"

    def read(self, simulation) -> float:
        state = simulation.state
        points = simulation.motion.to_tank_frame(state.time, state.position[simulation.fluid])
        return float(points[:, self.axis].mean())
