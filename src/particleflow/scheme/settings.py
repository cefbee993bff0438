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
    #: extra neighbour-search reach beyond the largest radius, m
    neighbor_skin: float = 0.0
    #: quasi-compressibility alpha of the PPE, 1/Pa (0: incompressible); see stages.pressure
    compressibility: float = 0.0

    @property
    def dimensions(self) -> int:
        return len(self.gravity)

    @property
    def search_radius(self) -> float:
        return max(self.radii.values()) + self.neighbor_skin
