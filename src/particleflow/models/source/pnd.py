"""The original number-density source term (Koshizuka & Oka 1996)."""

from ...core.interfaces import Source
from ...core.params import Param


class NumberDensitySource(Source):
    """-relaxation rho/dt^2 (n* - n0)/n0."""

    name = "pnd"
    reference = "Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421-434"
    params = {"relaxation": Param(1.0, "factor on the density deviation", low=0.0, low_open=True,
                                  high=1.0)}

    def rhs(self, inputs):
        return (-self.relaxation * inputs.density / inputs.dt**2
                * (inputs.number_density - inputs.n0) / inputs.n0)
