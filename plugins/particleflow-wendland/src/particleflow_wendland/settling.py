"""A stage for the time step: damping that lets an initial state settle before the run's
physics begins (the damping period of SPH codes such as DualSPHysics)."""

import math

from particleflow.core.params import Param
from particleflow.core.pipeline import PluginStage


class SettlingDamping(PluginStage):
    """Until ``until`` s, every fluid velocity is multiplied by exp(-rate dt) each step, so
    start-up waves die out; after that the stage does nothing. Place it after the correction:

        [[stages]]
        name = "settling-damping"
        after = "correction"
        until = 0.2
    """

    name = "settling-damping"
    reference = "initial damping period, e.g. DualSPHysics' DampingDt"
    params = {"until": Param(0.2, "s of simulated time during which the damping acts",
                             low=0.0),
              "rate": Param(20.0, "damping rate, 1/s", low=0.0)}

    def __call__(self, simulation) -> None:
        state = simulation.state
        if state.time + simulation.settings.dt > self.until:
            return
        state.velocity[simulation.fluid] *= math.exp(-self.rate * simulation.settings.dt)
