"""The families of components: one abstract interface each, with its contract.

One style for every family: a model's method takes one bundle of what it reads first, then the
arrays it acts on. The bundles (core/bundles.py):

- :class:`Neighbourhood` for the operators (gradient, Laplacian, divergence): the positions
  ``position`` (N, D) float64, the ``neighbors`` (a :class:`~particleflow.core.neighbors.Neighbors`,
  CSR lists holding every particle within ``re``, and maybe more: the simulation hands out lists
  cut to ``re`` where it has them, so a loop must skip the pairs at r >= re itself, by the
  templates' test ``squared_distance(...) < re * re``), the radius of influence ``re`` in
  metres, the reference number density ``n0`` at ``re``, the ``kernel`` whose compiled
  ``weight`` the loops call, and the Laplacian's ``lam`` (eq. 6);
- :class:`SourceInputs` (PPE source), :class:`SurfaceInputs` (free surface),
  :class:`WallInputs` (a boundary's dry walls) and :class:`CollisionInputs` (collision);
- the simulation itself, during its stage, for the families that work on the whole step
  (projection, surface pressure, shifting, a wall model's extrapolation).

The operators work on whole arrays and hand compiled functions to compiled loops, so choosing a
model by name costs nothing per particle.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass

import numpy as np

from .bundles import (CollisionInputs, Neighbourhood, SourceInputs, SurfaceInputs,
                      WallInputs)
from .component import Component
from .lattice import laplacian_lambda, reference_number_density


class Kernel(Component):
    """Weight function w(r, re). Contract: w >= 0, w = 0 for r >= re, non-increasing on [0, re).

    ``weight`` must be a numba-compiled function ``(r: float, re: float) -> float``; loops take it
    as an argument. Singular kernels (infinite at r = 0) return a large finite value there.
    ``derivative`` and ``second_derivative`` (optional, same signature) are dw/dr and
    d2w/dr2, 0 for r >= re: the models that differentiate the kernel (the higher-order source
    and Laplacian) need them, and the kernel contract checks them against difference quotients.
    """

    family = "kernel"
    weight = None
    derivative = None
    second_derivative = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # a compiled function stored on a class would bind like a method: keep it a plain function
        for name in ("weight", "derivative", "second_derivative"):
            raw = cls.__dict__.get(name)
            if raw is not None and not isinstance(raw, staticmethod):
                setattr(cls, name, staticmethod(raw))

    def slope(self, r, re, order: int = 1):
        """dw/dr (``order`` 1) or d2w/dr2 (2) at the radii ``r`` (array), for tests and tools."""
        function = self.derivative if order == 1 else self.second_derivative
        if function is None:
            raise NotImplementedError(f"kernel {self.name!r} has no derivative of order {order}")
        r = np.asarray(r, dtype=np.float64)
        return np.vectorize(function, otypes=[np.float64])(r, float(re))

    def __call__(self, r, re):
        r = np.asarray(r, dtype=np.float64)
        return np.vectorize(self.weight, otypes=[np.float64])(r, float(re))


class Gradient(Component):
    """Pressure gradient <grad P>_i for the particles in ``target`` (zero elsewhere).

    Only neighbours in ``carries`` (the particles that carry pressure) contribute.
    """

    family = "gradient"
    #: the radius of influence the model is made for, in l0: a case's influence_radius.gradient
    #: when it gives none
    radius = 2.1

    @abstractmethod
    def apply(self, hood: Neighbourhood, field, target, carries) -> np.ndarray:
        """Return an (N, D) array; ``hood.n0`` is :meth:`reference_density` at ``hood.re``."""

    def reference_density(self, kernel, dimensions, spacing, re) -> float:
        """The n0 that eq. 4 divides by: the kernel's, unless the model weighs pairs its own way."""
        return reference_number_density(kernel, dimensions, spacing, re)

    def prepare_step(self, sim) -> None:
        """Called at the start of every pressure stage, before the step's first use of the
        gradient (the PPE's matrix and source, then the correction): a gradient that carries
        state from step to step updates it here. Nothing by default."""


class Laplacian(Component):
    """Laplacian <lap phi>_i and its matrix form for the pressure Poisson equation."""

    family = "laplacian"

    @abstractmethod
    def apply(self, hood: Neighbourhood, field, target, include) -> np.ndarray:
        """Laplacian of ``field`` (shape (N, C)) at the ``target`` particles, over ``include``."""

    @abstractmethod
    def matrix(self, hood: Neighbourhood, unknown, dirichlet):
        """The matrix A = -lap over the pressure-carrying particles, as CSR arrays.

        ``unknown[i]`` is the row of particle i (-1 for particles that carry no pressure); rows
        of ``dirichlet`` particles (P = 0) are a positive multiple of the identity, uncoupled
        from the rest, so the system keeps its size and order as the surface changes. Returns
        ``(indptr, indices, data, anchored)``: ``anchored[r]`` says that row r is Dirichlet or
        couples to a Dirichlet particle. A must be symmetric, with sorted column indices.
        """

    def reference_lambda(self, kernel, dimensions, spacing, re) -> float:
        """The lambda that eq. 5 divides by (``hood.lam``): eq. 6's, unless the model
        normalises its pairs its own way."""
        return laplacian_lambda(kernel, dimensions, spacing, re)


class Divergence(Component):
    """Velocity divergence <div u>_i at the ``target`` particles."""

    family = "divergence"

    @abstractmethod
    def apply(self, hood: Neighbourhood, velocity, target, carries=None) -> np.ndarray:
        """Return an (N,) array. ``carries``: the neighbours that enter the sums (a boolean
        mask; None: every one). Walls that are mirror images, not particles, leave their
        particles out of the pressure's divergence (models/boundary/mirror.py)."""


class Source(Component):
    """Right-hand side of the PPE: <lap P^{n+1}>_i = source_i."""

    family = "source"

    @abstractmethod
    def rhs(self, inputs: SourceInputs) -> np.ndarray:
        """Return the (N,) right-hand side in Pa/m^2."""


class FreeSurface(Component):
    """Which particles are on the free surface (Dirichlet P = 0 in the PPE)."""

    family = "free_surface"

    @abstractmethod
    def detect(self, inputs: SurfaceInputs) -> np.ndarray:
        """Return an (N,) boolean mask."""

    def band_share(self, inputs: SurfaceInputs) -> np.ndarray | None:
        """None (the default: the flags alone set the PPE's surface rows), or an (N,) array in
        [0, 1], a function of continuous quantities only: the share of the surface condition
        a particle's row takes. Where it is > 0 the row stays free and is pulled to P = 0 by
        a diagonal term that grows from 0 (share 0) to a Dirichlet row's weight (share 1), so
        no row changes by a whole condition in one step (docs/theory.md, "Single-step
        strikes"). The pressure stage takes it over the flags for those particles."""
        return None

    #: what a band row is pulled to: ``"zero"`` (P = 0) or ``"surface"`` (the value the
    #: surface-pressure model's extrapolation gives the particle as a surface particle, so
    #: that at share 1 the row is the surface's own condition; P = 0 where that model has
    #: none). A model with a band may make it a parameter of the same name.
    band_target = "zero"


class SurfacePressure(Component):
    """The pressure the free-surface particles take in the PPE.

    The free surface is where p = 0; a surface particle's centre lies about half a spacing
    inside it. :meth:`extrapolation` returns None when the surface particles themselves take
    P = 0 (Dirichlet rows, the paper's condition), or a sparse matrix S over the pressure rows,
    the identity on the other rows and, on a surface particle's row, weights >= 0 adding up to
    at most 1 over rows that are no surface particle: P = S P. The pressure stage then solves
    the Galerkin-reduced system S^T A S, as for a wall model's extrapolation
    (:meth:`Boundary.pressure_extrapolation`)."""

    family = "surface_pressure"

    @abstractmethod
    def extrapolation(self, sim, surface: np.ndarray, dirichlet: np.ndarray):
        """None, or S (CSR, pressure rows by pressure rows) for this step's ``surface`` mask
        (fluid surface particles) and ``dirichlet`` mask (particles with P = 0, e.g. dry
        walls), at the positions of the pressure stage."""


class Boundary(Component):
    """How walls are represented: which particles carry pressure, how many layers are needed."""

    family = "boundary"

    @abstractmethod
    def carries_pressure(self, kind: np.ndarray) -> np.ndarray:
        """Mask of particles whose pressure is solved for or used by the gradient."""

    @abstractmethod
    def layers(self, spacing: float, radii: dict[str, float]) -> tuple[int, int]:
        """(wall layers, dummy layers) needed for full neighbourhoods next to a wall."""

    @abstractmethod
    def dry(self, inputs: WallInputs) -> np.ndarray:
        """Mask of the wall particles that take P = 0 (no fluid to push against them).

        The free-surface model decides for fluid particles only: its tests are built for fluid
        neighbourhoods, and a wall particle with fluid pressed against it looks one-sided too.
        """

    def waterline(self, inputs: WallInputs) -> np.ndarray | None:
        """Mask of the wall particles at the waterline that take the free-surface model's
        pressure (extrapolated from the fluid beneath, like the fluid's surface particles)
        instead of being unknowns or dry; None (the default): none."""
        return None

    def waterline_share(self, inputs: WallInputs) -> np.ndarray | None:
        """Per wet wall particle, a share in [0, 1] by which its row, left free, is pulled to
        the surface model's extrapolated pressure (the soft band's pull, scheme/stages.py):
        a waterline taken in continuously; None (the default): none."""
        return None

    def pressure_extrapolation(self, sim, dirichlet):
        """None (the default): every pressure-carrying wall particle is a PPE unknown. A wall
        model that derives the walls' pressure from the fluid's returns ``(T, h)`` over the
        pressure rows instead: P_rows = T P + h, T (sparse, rows x rows) the identity on the
        fluid rows and zero in the wall rows' columns; the pressure stage then solves the
        Galerkin-reduced system T^T A T P = T^T (b - A h)."""
        return None

    #: whether the pressure sees the walls only through :meth:`images` (a projection that
    #: takes image pairs is then required)
    needs_images = False

    def configure(self, geometry: dict, spacing: float) -> None:
        """Read the case's validated ``geometry`` table before the particles are laid out
        (a wall model that needs the walls' shape, not only their particles); refuse a
        geometry it cannot represent with a CaseError."""

    def images(self, sim):
        """This step's mirror-image pairs (:class:`particleflow.core.images.ImagePairs`), or
        None (the default): the walls' particles carry the pressure."""
        return None

    def carriers(self, state) -> np.ndarray:
        """Mask of the pressure carriers of ``state``: :meth:`carries_pressure` of the kinds by
        default (a model may tell walls of one kind apart by their place, as the mirror
        wall's plates)."""
        return self.carries_pressure(state.kind)

    def pressure_points(self, sim):
        """Points beyond the particles that carry a pressure the probes should read, as
        ``(positions, pressures, faces, face offsets)`` (a wall's mirror images, with their
        sources' plate faces), or None (the default)."""
        return None

    def show_pressure(self, sim) -> None:
        """Before a snapshot is written, set the pressure of wall particles that carry none
        (a wall whose pressure the fluid's images give); nothing by default."""


class Collision(Component):
    """Correction of the velocities of pairs that come too close (in place)."""

    family = "collision"

    @abstractmethod
    def apply(self, inputs: CollisionInputs) -> None:
        """Adjust ``inputs.velocity`` and ``inputs.position`` of the fluid particles in place."""


class Projection(Component):
    """How the PPE couples pressure to velocity: its matrix and the divergence its source sees.

    The correction is u = u* - dt/rho <grad P> (eq. 4). A projection is exact when its matrix A
    is minus the divergence of that very gradient (A = -D G): the corrected velocity then has
    zero discrete divergence at every free row. Both methods take the simulation during its
    pressure stage (positions, neighbours, surface and components of this step).
    """

    family = "projection"

    @abstractmethod
    def matrix(self, sim, dirichlet: np.ndarray):
        """The PPE matrix over the pressure-carrying particles (row r is particle
        ``sim.pressure_particles[r]``) as ``(matrix, anchored)``, the matrix a csr_matrix or,
        where it is a Gram product cheaper applied than formed, a
        :class:`~particleflow.core.sparse.FactoredMatrix`: rows of ``dirichlet``
        particles are a positive multiple of the identity, uncoupled; ``anchored[r]`` says row r
        is Dirichlet or couples to a Dirichlet particle (see :meth:`Laplacian.matrix`)."""

    @abstractmethod
    def divergence(self, sim, velocity: np.ndarray, target: np.ndarray) -> np.ndarray:
        """<div u> at the ``target`` particles (zero elsewhere), as the source term uses it."""

    @property
    def symmetric(self) -> bool:
        """Whether :meth:`matrix` is symmetric (a CG-type solver needs it)."""
        return True

    def correction_gradient(self, sim, pressure: np.ndarray) -> np.ndarray | None:
        """<grad P> at every particle for the correction, from what this step's :meth:`matrix`
        already built, or None (the correction then applies the gradient model itself)."""
        return None

    #: whether :meth:`matrix` takes a boundary's mirror-image pairs (Boundary.images)
    takes_images = False

    #: whether this projection's pressure holds a fluid particle below the free surface off a
    #: wall (it rises as the particle approaches, in the same step's solve); a wall collision
    #: that leaves such particles to the pressure collides them as well where it does not
    holds_water_off_walls = True

    def rhs_offset(self, sim, dirichlet: np.ndarray) -> np.ndarray | None:
        """What this step's :meth:`matrix` adds to the PPE's right-hand side over the rows (the
        images' heads: the known part of an affine pressure), or None."""
        return None


@dataclass
class SolveInfo:
    iterations: int
    residual: float
    setup_seconds: float
    solve_seconds: float


class LinearSolver(Component):
    """Solves A x = b for the (symmetric positive definite) PPE matrix."""

    family = "linear_solver"

    @abstractmethod
    def solve(self, matrix, rhs, x0) -> tuple[np.ndarray, SolveInfo]:
        """Return the solution and how it went; ``x0`` is the warm start. ``matrix``: a
        csr_matrix or a :class:`~particleflow.core.sparse.FactoredMatrix` (``matrix @ x``
        and ``diagonal()`` work on both; ``particleflow.core.sparse.assembled(matrix)`` gives
        its CSR form)."""


class Motion(Component):
    """Prescribed rigid-body motion of the tank (walls and dummies)."""

    family = "motion"

    @abstractmethod
    def rigid_transform(self, t: float, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at time t of points given at their t = 0 positions."""

    def check_end_time(self, end: float) -> None:
        """Refuse (CaseError on ``time.end``) a run that would outlast the motion's definition."""

    def frame(self, t: float, dim: int) -> tuple[np.ndarray, np.ndarray]:
        """The rigid map x = R p + c at time t as (c, R), read off the images of the origin and
        the unit vectors, so any rigid motion gets it (and its inverse) without writing one."""
        images, _ = self.rigid_transform(t, np.vstack([np.zeros(dim), np.eye(dim)]))
        return images[0], (images[1:] - images[0]).T

    def acceleration(self, t: float, points: np.ndarray, delta: float = 1e-4) -> np.ndarray:
        """The tank's acceleration at time t at points given at their t = 0 positions: a
        central difference of the prescribed velocity over ``delta`` s (one-sided at t = 0)."""
        before = max(t - delta, 0.0)
        _, ahead = self.rigid_transform(t + delta, points)
        _, behind = self.rigid_transform(before, points)
        return (ahead - behind) / (t + delta - before)

    def to_tank_frame(self, t: float, points: np.ndarray) -> np.ndarray:
        """Where points seen at time t were at t = 0 (the inverse of the rigid map)."""
        shift, rotation = self.frame(t, points.shape[1])
        return (points - shift) @ rotation


class Shifting(Component):
    """Particle shifting: small displacements that keep the particles evenly spread (after the
    correction, once per step). Contract: a full regular lattice at rest is left unchanged, and
    only fluid particles move."""

    family = "shifting"

    @abstractmethod
    def apply(self, sim) -> None:
        """Shift ``sim.state.position`` (and correct what moves with it) in place."""


FAMILIES: dict[str, type[Component]] = {
    cls.family: cls
    for cls in (Kernel, Gradient, Laplacian, Divergence, Source, FreeSurface, SurfacePressure,
                Boundary, Collision, LinearSolver, Motion, Projection, Shifting)
}
