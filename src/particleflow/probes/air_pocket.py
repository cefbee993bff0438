"""``air-pocket``: the trapped air's pockets (the ``trapped-air`` stage) as one number a step:
the highest gauge pressure among them, their total volume, or their count (0 without pockets
or without the stage)."""

from __future__ import annotations

from ..core.params import Param
from ..core.probe import Probe


class AirPocketProbe(Probe):
    probe_type = "air-pocket"
    reference = "the trapped-air stage's pockets (scheme/air)"
    params = {"quantity": Param("pressure", "'pressure' (the highest gauge pressure of the "
                                            "pockets, Pa), 'volume' (their total area, m^2 per "
                                            "metre of depth) or 'count'", kind=str,
                                choices=("pressure", "volume", "count"))}

    def __init__(self, table, values):
        super().__init__(table, values)
        self.quantity = table["quantity"]

    def read(self, simulation) -> float:
        pockets = getattr(simulation, "air_pockets", [])
        if self.quantity == "count":
            return float(len(pockets))
        if self.quantity == "volume":
            return float(sum(p.volume for p in pockets))
        return float(max((p.pressure for p in pockets), default=0.0))
