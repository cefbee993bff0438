"""Physical and numerical constants of one run (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Settings:
    spacing: float                    # l0, m
    density: float                    # rho, kg/m^3
    viscosity: float                  # kinematic nu, m^2/s
    gravity: np.ndarray               # m/s^2
    dt: float                         # s
    end_time: float                   # s
    #: radii of influence in metres, by use: number_density (also free surface), gradient (also
    #: divergence), laplacian (viscosity and PPE)
    radii: dict[str, float] = field(default_factory=dict)
    clamp_negative_pressure: bool = True
    #: what the correction applies: the clamped field ("clamped", MPS-Basic) or the PPE's own
    #: solution ("solved"), which keeps an exact projection exact where P < 0; see
    #: stages.correction
    correction_pressure: str = "clamped"
    #: how much farther than the largest radius the neighbour search reaches, m, so that its
    #: lists serve later steps until a particle has moved about half of it (core/neighbors.py,
    #: SkinLists; the lists each step are the search's at that radius either way)
    neighbor_skin: float = 0.0
    #: quasi-compressibility alpha of the PPE, 1/Pa (0: incompressible); see stages.pressure
    compressibility: float = 0.0

    @property
    def dimensions(self) -> int:
        return len(self.gravity)

    @property
    def search_radius(self) -> float:
        """The radius of each step's neighbour lists: the largest radius of influence."""
        return max(self.radii.values())
