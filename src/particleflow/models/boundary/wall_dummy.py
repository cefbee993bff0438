"""Walls of pressure-carrying wall particles backed by dummy particles (Koshizuka et al. 1998)."""

import math

from ...core.interfaces import Boundary
from ...core.params import Param
from ...core.state import DUMMY, WALL


class WallDummyBoundary(Boundary):
    """One layer of wall particles (in the PPE) and enough dummy layers behind it that a wall
    particle and a fluid particle next to the wall both have full neighbourhoods."""

    name = "wall-dummy"
    reference = "Koshizuka, Nobe & Oka 1998"
    params = {"dry_ratio": Param(0.97, "a wall particle whose number density is below this "
                                       "times n0 is dry (P = 0)", low=0.0, high=1.0)}

    def dry(self, number_density, n0, kind):
        # wet wall particles have fluid where the missing lattice neighbours would be
        return (kind == WALL) & (number_density < self.dry_ratio * n0)

    def carries_pressure(self, kind):
        return kind != DUMMY

    def layers(self, spacing, radii):
        # a fluid particle one spacing from the wall sees layers at 1..k spacings with k < re_max
        largest = max(radii.values()) / spacing
        for_fluid = math.ceil(largest - 1e-9) - 2
        # a wall particle needs its own number-density neighbourhood filled behind it
        for_wall = math.ceil(radii["number_density"] / spacing - 1e-9) - 1
        return 1, max(for_fluid, for_wall, 1)
