"""Walls of pressure-carrying wall particles backed by dummy particles (Koshizuka et al. 1998)."""

import math

import numpy as np

from ...core.interfaces import Boundary
from ...core.params import Param
from ...core.state import DUMMY, WALL


class WallDummyBoundary(Boundary):
    """One layer of wall particles (in the PPE) and enough dummy layers behind it that a wall
    particle and a fluid particle next to the wall both have full neighbourhoods.

    A wall particle with no fluid to push against takes P = 0 (dry). ``dry_test =
    "waterline"`` (the default): dry when no fluid particle lies within the reach of its
    pressure (the gradient's and the Laplacian's radii), so it turns dry or wet only where its
    weight in every fluid particle's equations is zero; a wall particle with fluid in reach but
    its number density below ``dry_ratio`` n0 (at the waterline) takes the free-surface model's
    pressure, extrapolated from the fluid beneath like the fluid's own surface particles, so it
    neither flips between P = 0 and a PPE unknown while fluid is next to it, nor, as an unknown
    with little fluid to fix it, takes hundreds of pascals above the water (measured: 400-600 Pa
    at 8 mm, which held the contact line down). ``"number-density"`` (Koshizuka's test, the
    paper's): dry when n < ``dry_ratio`` n0; a wall particle at the waterline then flips while
    fluid presses on it, and each flip gave it an impulsive pressure for a step (1.6 kPa in
    still water at 8 mm, and 14 Pa at P1, 180 mm below; docs/validation.md, "Wet and dry
    walls")."""

    name = "wall-dummy"
    reference = "Koshizuka, Nobe & Oka 1998"
    params = {
        "dry_test": Param("waterline", "which wall particles take P = 0: 'waterline' (no fluid "
                                       "within the reach of their pressure; the surface's "
                                       "pressure where n < dry_ratio n0) or 'number-density' "
                                       "(n below dry_ratio n0)",
                          kind=str, choices=("waterline", "number-density")),
        "dry_ratio": Param(0.97, "below this times n0 a wall particle is at the waterline "
                                 "('waterline') or dry ('number-density')",
                           low=0.0, high=1.0),
        "waterline_test": Param("short", "which wet wall particles with n < dry_ratio n0 are "
                                         "at the waterline (dry_test 'waterline'): 'short' "
                                         "(every one), 'near-surface' (those with a "
                                         "free-surface fluid particle within the reach of "
                                         "their pressure) or 'soft' (none outright: a free "
                                         "row pulled to the surface's pressure by a share "
                                         "that grows with the surface particles' weight "
                                         "and with the shortfall of n)",
                                kind=str, choices=("short", "near-surface", "soft")),
        "waterline_weight": Param("rows", "with waterline_test 'soft': how the surface "
                                          "neighbours are counted: 'rows' (each fluid "
                                          "particle as much as its PPE row is the "
                                          "surface's: 1 for a surface row, its share in a "
                                          "soft band, so no flag turning in the band makes "
                                          "the waterline's pull jump) or 'flags' (each "
                                          "flagged surface counts whole, the rule before "
                                          "2026-12-24)",
                                  kind=str, choices=("flags", "rows")),
        "pressure_layers": Param(0, "wall layers whose pressure the PPE solves for and the "
                                    "gradient uses, the rest being dummies; 0: as many as the "
                                    "gradient's radius reaches from the fluid next to the wall",
                                 kind=int, low=0, high=4),
    }

    @staticmethod
    def _reached(inputs):
        """Wall particles with a fluid particle within the reach of their pressure."""
        return (inputs.kind == WALL) & inputs.fluid_in_reach()

    def _short(self, inputs):
        return (inputs.kind == WALL) & (inputs.number_density < self.dry_ratio * inputs.n0)

    def dry(self, inputs):
        if self.dry_test == "number-density":
            # wet wall particles have fluid where the missing lattice neighbours would be
            return self._short(inputs)
        return (inputs.kind == WALL) & ~self._reached(inputs)  # 'waterline', 'no-fluid'

    def waterline(self, inputs):
        if self.dry_test != "waterline":
            return None
        if self.waterline_test == "soft":  # waterline_share's pull instead
            return np.zeros(inputs.kind.shape, dtype=np.bool_)
        found = self._short(inputs) & self._reached(inputs)
        if self.waterline_test == "near-surface" and inputs.surface_in_reach is not None:
            # under water a wall particle is short of neighbours where the fluid beside it is
            # sparse (a plate's face in the flow around its tip), not at a waterline; taking
            # the surface's pressure there (0 for most) made most of a submerged plate's noise
            # (docs/validation.md, "Where the baffled tanks' noise is made")
            found &= inputs.surface_in_reach()
        return found

    def waterline_share(self, inputs):
        """With ``waterline_test = "soft"``: per wet wall particle, how strongly its row is
        pulled to the surface's extrapolated pressure, min(1, s) x shortfall, s the surface
        neighbours' weight in units of one at a spacing and the shortfall (dry_ratio - n/n0)
        / (dry_ratio - 0.8), clipped to [0, 1]: 0 under water and away from the surface,
        both continuous in the positions (s also in the surface flags with
        ``waterline_weight = "rows"``). None otherwise."""
        if (self.dry_test != "waterline" or self.waterline_test != "soft"
                or inputs.surface_neighbours is None):
            return None
        ratio = inputs.number_density / inputs.n0
        shortfall = np.clip((self.dry_ratio - ratio) / max(self.dry_ratio - 0.8, 1e-9), 0.0, 1.0)
        # a flag turning inside the soft band (where the PPE's row changes gradually) made
        # a plate face's pull fall from 0.5 to 0 in one step and its pressure jump by 11 kPa
        # (docs/validation.md, "The plates' waterline counted by the fluid's rows")
        count = (inputs.surface_rows if self.waterline_weight == "rows"
                 and inputs.surface_rows is not None else inputs.surface_neighbours)
        near = np.minimum(count(), 1.0)
        return np.where(self._reached(inputs), near * shortfall, 0.0)

    def carries_pressure(self, kind):
        return kind != DUMMY

    def pressure_layer_count(self, spacing, radii) -> int:
        """The pressure-carrying layers: ``pressure_layers``, or with 0 those at k l0 < re of
        the gradient from the fluid's first column (which lies l0 from the first layer), so its
        gradient is not cut by the wall (at 2.8 l0 one layer left 2.4 % of the pair-weight sum
        out, and the column slid along the wall in still water; docs/theory.md)."""
        chosen = getattr(self, "pressure_layers", 1)  # the extrapolated wall keeps one
        if chosen:
            return chosen
        return max(1, math.ceil(radii["gradient"] / spacing - 1e-9) - 1)

    def layers(self, spacing, radii):
        # a fluid particle one spacing from the wall sees layers at 1..k spacings with k < re_max
        largest = max(radii.values()) / spacing
        for_fluid = math.ceil(largest - 1e-9) - 1
        # a wall particle needs its own number-density neighbourhood filled behind it
        for_wall = math.ceil(radii["number_density"] / spacing - 1e-9) - 1
        carrying = self.pressure_layer_count(spacing, radii)
        return carrying, max(for_fluid - carrying, for_wall, 1)
