"""A probe type: the fluid's kinetic energy, a whole-tank measure of how much the water moves
(still water should hold it near zero; sloshing shows it breathing twice a period)."""

import numpy as np

from particleflow.core.probe import Probe


class KineticEnergyProbe(Probe):
    """1/2 sum m |u|^2 over the fluid, with m = rho l0^dim (J, per metre of depth in 2-D).

        [[probes]]
        type = "kinetic-energy"
        name = "energy"
    """

    probe_type = "kinetic-energy"
    reference = "the particles' kinetic energy"

    def __init__(self, table, values):
        super().__init__(table, values)
        dim = len(values["fluid"]["gravity"])
        self.mass = values["fluid"]["density"] * values["case"]["spacing"] ** dim

    def read(self, simulation) -> float:
        velocity = simulation.state.velocity[simulation.fluid]
        return float(0.5 * self.mass * np.einsum("ij,ij->", velocity, velocity))
