"""P = 0 on the free-surface particles themselves (paper section 2; Koshizuka & Oka 1996)."""

from ...core.interfaces import SurfacePressure


class ZeroSurfacePressure(SurfacePressure):
    """Every free-surface particle is a Dirichlet row with P = 0: the free surface is put
    through the centres of the surface particles."""

    name = "zero"
    reference = "Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421-434; paper section 2"
    params = {}

    def extrapolation(self, sim, surface, dirichlet):
        return None
