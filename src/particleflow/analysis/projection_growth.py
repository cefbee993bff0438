"""How the pressure projection acts on the velocity divergence from one step to the next.

One step maps the divergence of the predicted velocity, e = <div u*> at the PPE's free rows, to
the divergence after the correction. With the PPE  -lap P = -(1 - gamma) rho/dt <div u*>  (the
divergence part of the source, eq. 7) and the correction  u = u* - dt/rho <grad P>  (eq. 4):

    <div u> = (I - (1 - gamma) M) <div u*>,   M = -D G A^-1

with D the divergence operator, G the gradient, A = -lap the PPE matrix (all as matrices over
the current particles). An exact projection has M = I. An eigenvalue mu of M gives the growth
factor 1 - (1 - gamma) mu per step of its mode: beyond 2 the mode grows with alternating sign,
between 1 and 2 it alternates while it decays. The matrices are built by applying the
simulation's own components to unit fields, so any registered model is measured as it runs.

The free-surface particles are taken as Dirichlet rows (P = 0: the `zero` surface pressure),
whatever the case's surface model: the spectrum is that of the projection over the fluid
beneath the surface. This is for small cases (a few thousand particles): the matrices are dense.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp

from ..core.state import FLUID, WALL


@dataclass
class ProjectionSpectrum:
    eigenvalues: np.ndarray      # of M, sorted by decreasing real part
    vectors: np.ndarray          # columns: the modes, as divergence fields on the free rows
    free_particles: np.ndarray   # the particle of each free row
    gamma: float

    @property
    def growth(self) -> np.ndarray:
        """1 - (1 - gamma) mu: the factor per step of each mode's divergence."""
        return 1.0 - (1.0 - self.gamma) * self.eigenvalues


def prepare(sim) -> None:
    """Run the stages before the pressure solve, so that neighbours, number density and the
    surface are those the PPE of the next step would use."""
    names = sim.pipeline.names
    for name in names[:names.index("pressure")]:
        sim.pipeline.stage(name)(sim)


def gradient_matrix(sim, columns: np.ndarray) -> np.ndarray:
    """Dense (fluid count x D, len(columns)): <grad P> at the fluid for P = 1 at each column's
    particle (0 elsewhere): the gradient the correction applies (the projection's own, with a
    wall's images and less their heads, where it has built one this step; else the gradient
    model's)."""
    state = sim.state
    fluid = np.flatnonzero(sim.fluid)
    out = np.empty((fluid.size * state.position.shape[1], columns.size))
    field = np.zeros(state.count)
    hood = sim.neighbourhood("gradient")
    base = sim.projection.correction_gradient(sim, field)

    def gradient_of(values):
        if base is None:
            return sim.gradient.apply(hood, values, sim.fluid, sim.carries)
        return sim.projection.correction_gradient(sim, values) - base

    for c, particle in enumerate(columns):
        field[particle] = 1.0
        out[:, c] = gradient_of(field)[fluid].ravel()
        field[particle] = 0.0
    return out


def divergence_matrix(sim, target: np.ndarray) -> np.ndarray:
    """Dense (target count, fluid count x D): <div u> at the target particles for a unit
    velocity of one fluid particle along one axis."""
    state = sim.state
    fluid = np.flatnonzero(sim.fluid)
    dim = state.position.shape[1]
    mask = np.zeros(state.count, dtype=np.bool_)
    mask[target] = True
    out = np.empty((target.size, fluid.size * dim))
    velocity = np.zeros_like(state.position)
    velocity[~sim.fluid] = state.velocity[~sim.fluid]  # the walls' own: their part is affine
    base = sim.projection.divergence(sim, velocity, mask)[target]
    for k, particle in enumerate(fluid):
        for d in range(dim):
            velocity[particle, d] = 1.0
            divergence = sim.projection.divergence(sim, velocity, mask)
            out[:, k * dim + d] = divergence[target] - base
            velocity[particle, d] = 0.0
    return out


def ppe_matrix(sim) -> tuple[sp.csr_matrix, np.ndarray]:
    """A = -lap over the free rows (the PPE the stage solves) and those rows' particles."""
    from ..scheme.stages import _assemble

    matrix = _assemble(sim, sim.state.surface.copy())[0].tocsr()
    rows = sim.pressure_particles
    free = ~sim.state.surface[rows]
    return matrix[free][:, free].tocsr(), rows[free]


def projection_spectrum(sim, gamma: float | None = None,
                        count: int | None = None) -> ProjectionSpectrum:
    """Eigenvalues of M = -D G A^-1 at the simulation's current state (after :func:`prepare`).

    Without ``count``: all of them, from the generalised problem (-D G) x = mu A x (M and
    A^-1 (-D G) are similar), the modes returned as divergence fields A x. With ``count``: the
    ``count`` of largest real part, by ARPACK on x -> -D G A^-1 x (for cases too large for a
    dense eigensolver), the modes as returned by it."""
    import scipy.sparse.linalg as sla

    matrix, free_particles = ppe_matrix(sim)
    g = sp.csr_matrix(gradient_matrix(sim, free_particles))
    d = sp.csr_matrix(divergence_matrix(sim, free_particles))
    product = -(d @ g)
    if count is None:
        values, vectors = la.eig(product.toarray(), matrix.toarray())
        finite = np.isfinite(values)
        values, vectors = values[finite], matrix @ vectors[:, finite]
    else:
        solve = sla.splu(matrix.tocsc())
        operator = sla.LinearOperator(matrix.shape, matvec=lambda x: product @ solve.solve(x),
                                      dtype=np.float64)
        values, vectors = sla.eigs(operator, k=count, which="LR", tol=1e-6)
    order = np.argsort(-values.real)
    if gamma is None:
        weight = getattr(sim.source, "weight", None)
        gamma = float(weight(sim.settings.dt)) if weight is not None else 0.0
    return ProjectionSpectrum(values[order], vectors[:, order], free_particles, gamma)


def where(sim, spectrum: ProjectionSpectrum, mode: int) -> dict[str, float]:
    """Where one mode lives: its weight (sum of squares) on wall rows, on fluid rows next to a
    Dirichlet particle, and in the rest of the fluid."""
    field = np.abs(spectrum.vectors[:, mode]) ** 2
    field /= field.sum()
    kind = sim.state.kind[spectrum.free_particles]
    near = _next_to_dirichlet(sim)[spectrum.free_particles]
    return {"wall": float(field[kind == WALL].sum()),
            "fluid_next_to_surface": float(field[(kind == FLUID) & near].sum()),
            "fluid_inside": float(field[(kind == FLUID) & ~near].sum())}


def _next_to_dirichlet(sim) -> np.ndarray:
    state, neighbors = sim.state, sim.neighbors
    near = np.zeros(state.count, dtype=np.bool_)
    surface = state.surface
    for i in range(state.count):
        js = neighbors.of(i)
        near[i] = bool(surface[js].any()) if js.size else False
    return near


def number_density_jacobian(sim, rows: np.ndarray) -> np.ndarray:
    """Dense (len(rows), fluid count x D): d n_i / d r_q of the number density at the row
    particles for a displacement of one fluid particle q along one axis, divided by n0."""
    state, s = sim.state, sim.settings
    re = s.radii["number_density"]
    fluid = np.flatnonzero(sim.fluid)
    column = np.full(state.count, -1)
    column[fluid] = np.arange(fluid.size)
    dim = state.position.shape[1]
    out = np.zeros((rows.size, fluid.size * dim))
    h = 1e-6 * re
    for r, i in enumerate(rows):
        js = sim.neighbors.of(i).astype(np.int64)
        delta = state.position[js] - state.position[i]
        distance = np.sqrt((delta**2).sum(axis=1))
        near = distance < re
        js, delta, distance = js[near], delta[near], distance[near]
        slope = (sim.kernel(distance + h, re) - sim.kernel(distance - h, re)) / (2 * h)
        contribution = (slope / distance)[:, None] * delta / sim.n0["number_density"]
        for j, c in zip(js, contribution):
            if column[j] >= 0:
                out[r, column[j] * dim:(column[j] + 1) * dim] += c
        if column[i] >= 0:
            out[r, column[i] * dim:(column[i] + 1) * dim] -= contribution.sum(axis=0)
    return out


def step_map(sim, gamma: float | None = None) -> np.ndarray:
    """The linearised step on (a, e) = (dt x velocity perturbation, position perturbation) of
    the fluid, with the surface, neighbours and operators frozen at the current state:

        a* = a, e* = e + a, Q = dt^2/rho P = A^-1 ((1-gamma) (-D a) + gamma N e*) ... (eq. 7),
        a' = a* - G Q, e' = e* - G Q

    (Q solves -lap Q = -(1-gamma) D a + gamma dn/n0; N = dn/n0 per displacement.) Its
    eigenvalues are the growth factors per step of the coupled pressure-velocity update;
    modulus above 1 grows, a negative real part alternates."""
    if gamma is None:
        weight = getattr(sim.source, "weight", None)
        gamma = float(weight(sim.settings.dt)) if weight is not None else 0.0
    matrix, free_particles = ppe_matrix(sim)
    g = gradient_matrix(sim, free_particles)
    d = divergence_matrix(sim, free_particles)
    n = number_density_jacobian(sim, free_particles)
    solve = la.lu_factor(matrix.toarray())
    # source term of eq. 7 times dt^2/rho, for the state (a, e): (1-gamma) D a - gamma N (e + a)
    # and the PPE  A Q = -(source)
    q_a = la.lu_solve(solve, -((1.0 - gamma) * d - gamma * n))
    q_e = la.lu_solve(solve, gamma * n)
    size = d.shape[1]
    top = np.hstack([np.eye(size) - g @ q_a, -g @ q_e])
    bottom = np.hstack([np.eye(size) - g @ q_a, np.eye(size) - g @ q_e])
    return np.vstack([top, bottom])
