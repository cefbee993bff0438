"""Koshizuka's number-density test."""

from ...core.interfaces import FreeSurface
from ...core.params import Param
from ...core.state import FLUID


class NumberDensitySurface(FreeSurface):
    """Surface where n*_i < beta n0."""

    name = "pnd"
    reference = "Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421-434"
    params = {"beta": Param(0.97, "threshold n*/n0", low=0.0, low_open=True, high=1.0)}

    def detect(self, inputs):
        return (inputs.number_density < self.beta * inputs.n0) & (inputs.kind == FLUID)
