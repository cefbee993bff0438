"""The bundles the families' methods take (see core/interfaces.py): one per kind of caller, so
a model reads what it needs by name and a new field reaches every model without a new
signature."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .interfaces import Kernel


@dataclass(frozen=True)
class Neighbourhood:
    """What an operator sums over (see the module): built by the simulation for each use
    (:meth:`~particleflow.scheme.simulation.Simulation.neighbourhood`), or by hand in tests."""

    position: np.ndarray
    neighbors: object
    re: float
    n0: float
    kernel: Kernel
    #: eq. 6's lambda, which only the Laplacian divides by
    lam: float = float("nan")
    #: a renormalising gradient's per-particle correction for this step (the state's), or
    #: None: the gradient computes it from the positions (models/gradient/renormalisation.py)
    renormalisation: np.ndarray | None = None

    @property
    def dimensions(self) -> int:
        return self.position.shape[1]


@dataclass
class SourceInputs:
    """What a PPE source term may use, at the predicted state (r*, u*). ``divergence`` (the
    projection's <div u*>) and ``number_density_rate`` (Dn*/Dt, the exact derivative of the
    number density as the particles move with u*) are computed only when asked for."""

    density: float
    dt: float
    number_density: np.ndarray
    n0: float
    divergence: "callable"
    number_density_rate: "callable" = None
    #: () -> (N,) bool: particles whose number-density neighbourhood holds a free-surface
    #: particle (their n* is short of n0 by the missing fluid, not by expansion)
    truncated: "callable" = None


@dataclass
class SurfaceInputs:
    position: np.ndarray
    number_density: np.ndarray
    neighbors: object
    kind: np.ndarray
    re: float
    n0: float
    kernel: Kernel
    reference_vector_norm: float  # |F0| of a particle at a flat free surface of the lattice
    #: (N,) bool: the fluid particles on the surface at the last step (None: no history); a
    #: test with hysteresis keeps them there on a looser criterion
    previous: np.ndarray | None = None


@dataclass
class WallInputs:
    """What a boundary model reads to tell dry wall particles (P = 0) from wet ones."""

    number_density: np.ndarray
    kind: np.ndarray
    n0: float
    #: () -> (N,) bool: particles with a fluid particle within the reach of their pressure
    #: (the larger of the gradient's and the Laplacian's radii; farther fluid does not feel
    #: it); a pass over the pairs, made once a step and only when asked for
    fluid_in_reach: "callable"
    #: () -> (N,) bool: particles with one of this step's free-surface fluid particles within
    #: that reach (None: not known, as for a caller without a surface)
    surface_in_reach: "callable | None" = None
    #: () -> (N,) float: sum over those free-surface particles within that reach of
    #: w(r) / w(l0), as many surface neighbours at one spacing as their weight is worth
    surface_neighbours: "callable | None" = None
    #: () -> (N,) float: the same sum with each fluid particle weighted by how much its PPE
    #: row is the surface's: 1 for a surface (Dirichlet) row, its share in a free-surface
    #: model's soft band, 0 otherwise (None: not known)
    surface_rows: "callable | None" = None


@dataclass
class CollisionInputs:
    """What a collision model works on: it changes ``position`` and ``velocity`` in place."""

    position: np.ndarray
    velocity: np.ndarray
    kind: np.ndarray
    neighbors: object
    dt: float
    spacing: float
    #: (N,) bool: the free-surface mask of the step before (None: not known, as for a caller
    #: outside a time step)
    surface: "np.ndarray | None" = None
    #: whether the projection's pressure holds particles below the surface off the walls
    #: (Projection.holds_water_off_walls)
    pressure_holds_walls: bool = True
