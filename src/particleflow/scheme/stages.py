"""The stages of the default MPS time step (see docs/theory.md for the equations).

Each stage is a function of the simulation; the pipeline runs them in order:

1. ``move_walls``: walls and dummies take the motion's position and velocity at t + dt
2. ``explicit``: u* = u + dt (nu lap u + g), r* = r + dt u* for the fluid (eq. 2 without P)
3. ``neighbors``: cell-linked lists at r*, used by every later stage of the step
4. ``collision``: velocity correction of too-close pairs
5. ``density``: n* at r*
6. ``surface``: the free-surface (Dirichlet) mask
7. ``pressure``: assemble and solve the PPE (eq. 7) for P^{n+1}
8. ``correction``: u = u* - dt/rho grad P (eq. 4), r = r* + dt (u - u*)
9. ``shift``: the shifting model's displacement (none in the paper's scheme)

The simulation then advances the clock and reads the probes.
"""

from __future__ import annotations

import functools
import time

import numba as nb
import numpy as np
import scipy.sparse as sp

from ..core.errors import SimulationError
from ..core.interfaces import CollisionInputs, SourceInputs, SurfaceInputs, WallInputs
from ..core.sparse import FactoredMatrix
from ..core.loops import (neighbours_of, number_density, number_density_rate,
                          surface_neighbours)
from .updates import correction_update, explicit_update


def move_walls(sim) -> None:
    state = sim.state
    boundary = state.is_boundary
    t_next = state.time + sim.settings.dt
    position, velocity = sim.motion.rigid_transform(t_next, state.reference_position[boundary])
    state.position[boundary] = position
    state.velocity[boundary] = velocity


def explicit(sim) -> None:
    state, s = sim.state, sim.settings
    fluid = sim.fluid
    if sim.neighbors is None:
        sim.find_neighbors()
    viscous = sim.laplacian.apply(sim.neighbourhood("laplacian"), state.velocity, fluid,
                                  sim.all_particles)
    explicit_update(state.position, state.velocity, viscous, fluid, s.dt, s.viscosity,
                    s.gravity)


def neighbors(sim) -> None:
    try:
        sim.find_neighbors()
    except ValueError as error:  # particles thrown far out of the tank: the run has blown up
        raise SimulationError(f"step {sim.state.step + 1} (t = {sim.state.time:.6g} s): "
                              f"{error}") from None


def collision(sim) -> None:
    state = sim.state
    # the surface stage comes later in the step: the mask here is the step before's
    sim.collision.apply(CollisionInputs(state.position, state.velocity, state.kind,
                                        sim.neighbors, sim.settings.dt, sim.settings.spacing,
                                        state.surface, sim.projection.holds_water_off_walls))


def density(sim) -> None:
    re = sim.settings.radii["number_density"]
    sim.state.number_density = number_density(sim.state.position, sim.neighbors, re,
                                              sim.kernel)
    if sim.hidden_neighbors is not None:
        # a plate's wall particle counts the plate behind it, though no pair term sees it
        sim.state.number_density += number_density(sim.state.position, sim.hidden_neighbors,
                                                    re, sim.kernel)


def surface(sim) -> None:
    state = sim.state
    inputs = SurfaceInputs(state.position, state.number_density, sim.neighbors, state.kind,
                           sim.settings.radii["number_density"], sim.n0["number_density"],
                           sim.kernel, sim.surface_vector_norm, state.surface & sim.fluid)
    fluid_surface = np.asarray(sim.free_surface.detect(inputs), dtype=np.bool_) & sim.fluid
    radii = sim.settings.radii
    reach = max(radii["gradient"], radii["laplacian"])
    band_share = sim.free_surface.band_share(inputs)

    def surface_rows():
        # how much each fluid row is the surface's: the band's share, else its flag
        rows = (fluid_surface if band_share is None
                else np.where(band_share > 0.0, band_share, fluid_surface))
        return surface_neighbours(state.position, sim.neighbors, reach, sim.kernel, rows,
                                  sim.settings.spacing)

    walls = WallInputs(state.number_density, state.kind, sim.n0["number_density"],
                       # cached: a model may ask in its dry and its waterline test alike
                       functools.cache(lambda: neighbours_of(state.position, sim.neighbors,
                                                             reach, sim.kernel, sim.fluid)),
                       functools.cache(lambda: neighbours_of(state.position, sim.neighbors,
                                                             reach, sim.kernel, fluid_surface)),
                       lambda: surface_neighbours(state.position, sim.neighbors, reach,
                                                  sim.kernel, fluid_surface,
                                                  sim.settings.spacing),
                       surface_rows)
    dry_walls = np.asarray(sim.boundary.dry(walls), dtype=np.bool_)
    waterline = sim.boundary.waterline(walls)
    sim.waterline = (np.zeros(state.count, dtype=np.bool_) if waterline is None
                     else np.asarray(waterline, dtype=np.bool_) & ~dry_walls)
    state.surface = fluid_surface | dry_walls | sim.waterline
    # a model's soft band: those particles' rows stay free, pulled to P = 0 (pressure stage)
    sim.surface_share = band_share
    # a wall model's soft waterline: free rows pulled to the surface's extrapolation
    sim.wall_share = sim.boundary.waterline_share(walls)
    if sim.wall_share is not None:
        sim.wall_share = np.where(dry_walls, 0.0, np.asarray(sim.wall_share, dtype=float))
        sim.surface_share = (sim.wall_share if sim.surface_share is None
                             else np.maximum(sim.surface_share, sim.wall_share))


def _assemble(sim, dirichlet):
    """The PPE matrix over every pressure-carrying particle, as a :class:`FactoredMatrix`
    (a projection may give it factored, or as CSR); Dirichlet rows are identity rows."""
    matrix, anchored = sim.projection.matrix(sim, dirichlet)
    return FactoredMatrix.of(matrix), anchored


def _floating(matrix, anchored) -> np.ndarray:
    """Rows in groups that touch no Dirichlet particle: their PPE alone would be singular."""
    return FactoredMatrix.of(matrix).unanchored(anchored)


@nb.njit(cache=True)
def _shift_diagonal(indptr, indices, data, free, shift):
    for r in range(free.size):
        if free[r]:
            for k in range(indptr[r], indptr[r + 1]):
                if indices[k] == r:
                    data[k] += shift
                    break


def _reduce(matrix, rhs, free, transfer, head):
    """The PPE over the rows that stay unknowns when the others' pressure is T P + h (a wall
    model's or the surface model's extrapolation): T^T A T, T^T (b - A h); the extrapolated
    rows keep their place as decoupled rows with P = 0 (same size and order every step: the
    AMG hierarchy is reused), and ``restore`` maps the solution back to every row."""
    reduced = matrix.reduced(transfer)
    unknown = np.bincount(transfer.indices, minlength=transfer.shape[1]) > 0  # T keeps them
    free = free & unknown
    # the decoupled rows' diagonal only sets their own scale: a composed reduction takes it
    # from A's diagonal rather than form T^T A T for it
    diagonal = matrix.diagonal() if reduced.transfer is not None else reduced.diagonal()
    scale = float(diagonal[free].mean()) if free.any() else 1.0
    reduced.add_diagonal(np.where(unknown, 0.0, scale))
    # a zero head (no wall model's extrapolation, only the surface's) would cost a product
    offset = rhs - matrix.product(head) if head.any() else rhs
    reduced_rhs = np.where(free, transfer.T @ offset, 0.0)

    def restore(solution):
        return transfer @ solution + head

    return reduced, reduced_rhs, free, restore


def _surface_condition(sim, dirichlet, surface):
    """The surface model's map S of the fluid surface rows (None: P = 0 there, Dirichlet)."""
    fluid_surface = surface & (sim.fluid | sim.waterline) & ~dirichlet
    return sim.surface_pressure.extrapolation(sim, fluid_surface, dirichlet), fluid_surface


def _transfer(sim, dirichlet, surface_map):
    """P over the rows as T P + h: the wall model's extrapolation after the surface's, or
    None when every row is its own unknown."""
    walls = sim.boundary.pressure_extrapolation(sim, dirichlet)
    if walls is None:
        return None if surface_map is None else (surface_map, np.zeros(surface_map.shape[0]))
    transfer, head = walls
    return (transfer, head) if surface_map is None else ((transfer @ surface_map).tocsr(), head)


#: a band row's pull at share 1: its diagonal times this, as good as a Dirichlet row
BAND_PULL_LIMIT = 1e4


def _soft_band(sim):
    """The surface flags the PPE takes and the soft band (None without one): a free-surface
    model's :meth:`band_share` > 0 makes a particle's row free whatever its flag."""
    share = sim.surface_share
    if share is None:
        return sim.state.surface, None
    band = share > 0.0
    if not band.any():
        return sim.state.surface, None
    return sim.state.surface & ~band, band


def _band_pull(matrix, share, rows):
    """The diagonal a soft band adds: the row's own diagonal times share / (1 - share), so
    P_i is the free row's value scaled by (1 - share) for a row alone; 0 at share 0, a
    Dirichlet row's weight as share -> 1 (capped at BAND_PULL_LIMIT)."""
    pull = np.minimum(share / np.maximum(1.0 - share, 1.0 / BAND_PULL_LIMIT), BAND_PULL_LIMIT)
    return np.where(rows, matrix.diagonal() * pull, 0.0)


def _band_target(sim, band, fluid_surface, dirichlet):
    """R with (R P)_i = P_i - t_i on a band row, t_i what the surface-pressure model
    extrapolates for particle i as a surface particle (the free-surface model's
    ``band_target = "surface"``), or None: the band is pulled to P = 0. The band's and the
    surface's particles are left out of every target, so t holds only rows beneath both."""
    to_surface = getattr(sim.free_surface, "band_target", "zero") == "surface"
    walls = None if sim.wall_share is None else sim.wall_share > 0.0
    if not to_surface and (walls is None or not walls.any()):
        return None
    extrapolated = sim.surface_pressure.extrapolation(sim, (fluid_surface | band) & ~dirichlet,
                                                      dirichlet)
    if extrapolated is None:
        return None
    if not to_surface:  # the fluid's band rows pulled to P = 0, the soft waterline's to t
        extrapolated = (sp.diags(walls[sim.pressure_particles].astype(float))
                        @ extrapolated).tocsr()
    return (sp.identity(extrapolated.shape[0], format="csr") - extrapolated).tocsr()


def _pull_to(target, pull):
    """R^T diag(pull) R over the pulled rows: the energy pull_i (P_i - t_i)^2 / 2 of each,
    symmetric positive semi-definite. As pull_i grows the solution tends to the PPE's
    minimum under P_i = t_i, which is what the surface's Galerkin reduction solves: a band
    row then passes continuously from its divergence condition to the surface's."""
    pulled = np.flatnonzero(pull > 0.0)
    rows = target[pulled]
    return (rows.T @ sp.diags(pull[pulled]) @ rows).tocsr()


def pressure(sim) -> None:
    """Assemble and solve the PPE (eq. 7) for P^{n+1} over the pressure-carrying particles.

    The free-surface particles are Dirichlet rows (P = 0) or, with a surface model that
    extrapolates them (``surface_pressure``), functions of the rows beneath: P = S P. Dry
    walls are Dirichlet rows either way. A wall model's extrapolation (P_walls = T P + h)
    composes with S, and the system solved is the Galerkin-reduced (TS)^T A (TS).

    With a quasi-compressibility alpha (``settings.compressibility``, after Tanaka & Masunaga
    2010) the free rows solve  -lap P + c P = -source + c P^n,  c = rho alpha / dt^2: the
    backward-Euler step of alpha dP/dt = -div u. The P^n term keeps a fluid at rest exactly
    incompressible (the shift cancels once P stops changing); without it, still water would
    have to compress until the small density term carried the hydrostatic load (the still-water
    test reads a quarter of rho g h then). The shift strengthens the diagonal, so Krylov solvers
    need far fewer iterations.
    """
    state, s = sim.state, sim.settings
    start = time.perf_counter()
    sim.gradient.prepare_step(sim)
    rows = sim.pressure_particles
    surface, band = _soft_band(sim)
    dirichlet = surface & ~sim.fluid & ~sim.waterline
    surface_map, fluid_surface = _surface_condition(sim, dirichlet, surface)
    if surface_map is None:
        dirichlet = surface.copy()
    matrix, anchored = _assemble(sim, dirichlet)
    held = fluid_surface[rows] & (surface_map is not None)
    if band is not None:
        held |= band[rows]  # its pull to P = 0 anchors the row
    floating = _floating(matrix, anchored | held)
    if floating.any():
        # isolated drops that no surface test caught: P = 0, like the surface
        dirichlet[rows[floating]] = True
        matrix, anchored = _assemble(sim, dirichlet)
        if surface_map is not None:
            surface_map, fluid_surface = _surface_condition(sim, dirichlet, surface)
    free = ~dirichlet[rows]
    air = sim.air_pressure
    if air is not None:
        _push_by_air(sim, air)
    inputs = SourceInputs(
        s.density, s.dt, state.number_density, sim.n0["number_density"],
        lambda: sim.projection.divergence(sim, state.velocity, sim.carries & ~dirichlet),
        lambda: number_density_rate(state.position, state.velocity, sim.neighbors,
                                    s.radii["number_density"], sim.kernel),
        lambda: neighbours_of(state.position, sim.neighbors, s.radii["number_density"],
                              sim.kernel, surface & sim.fluid))
    rhs = np.where(free, -np.asarray(sim.source.rhs(inputs))[rows], 0.0)
    offset = sim.projection.rhs_offset(sim, dirichlet)
    if offset is not None:
        rhs += np.where(free, offset, 0.0)
    if band is not None:
        pull = _band_pull(matrix, sim.surface_share[rows], free & band[rows])
        target = _band_target(sim, band, fluid_surface, dirichlet)
        if target is None:
            matrix.add_diagonal(pull)
        else:
            matrix.add_rest(_pull_to(target, pull))
    if s.compressibility > 0.0:
        shift = s.density * s.compressibility / s.dt**2
        if matrix.gram is None:  # the shift where the entries are, as before the factoring
            rest = matrix.rest
            _shift_diagonal(rest.indptr, rest.indices, rest.data, free, shift)
            matrix.rest_changed()
        else:
            matrix.add_diagonal(np.where(free, shift, 0.0))
        rhs += np.where(free, shift * state.pressure[rows], 0.0)
    extrapolation = _transfer(sim, dirichlet, surface_map)
    if extrapolation is not None:
        matrix, rhs, free, restore = _reduce(matrix, rhs, free, *extrapolation)
    sim.timings["ppe_assembly"] = time.perf_counter() - start
    result = np.zeros(state.count)
    if free.any():
        solution, info = sim.linear_solver.solve(matrix, rhs,
                                                 np.where(free, state.ppe_pressure[rows], 0.0))
        sim.solve_info = info
        # kept for the health check, which names the worst rows of a PPE that did not converge
        sim.ppe_system = (matrix, rhs, solution, free)
        sim.timings["preconditioner"] = info.setup_seconds
        sim.timings["solve"] = info.solve_seconds
        solution = np.where(free, solution, 0.0)
        result[rows] = solution if extrapolation is None else restore(solution)
    state.ppe_pressure = result.copy()
    if s.clamp_negative_pressure:
        # on the whole pressure, q + P: the PPE's part may go down to -q
        np.maximum(result, 0.0 if air is None else -air, out=result)
    sim.corrected_pressure = None if air is None else result
    state.pressure = result if air is None else result + air


def _push_by_air(sim, air) -> None:
    """The trapped air's part q of the pressure (``sim.air_pressure``, the ``trapped-air``
    stage) as a known force: u* -= dt/rho G' q (r* with it), so that the PPE, whose source is
    this u*'s divergence, solves for the rest, P - q, with the free surface at 0 (docs/theory.md,
    "Trapped air"). G' is the correction's gradient in its difference form, sum_j (q_j - q_i)
    ... = G q - q_i G 1: a pocket's uniform pressure exerts no force on the water at its
    surface, as the gas beyond, which carries no particles, would balance it; the pair form
    would push that water into the pocket with 2 q_i."""
    state, s = sim.state, sim.settings
    ones = np.where(sim.carries, 1.0, 0.0)
    gradient = sim.projection.correction_gradient(sim, air)
    if gradient is None:
        def apply(field):
            return sim.gradient.apply(sim.neighbourhood("gradient"), field, sim.fluid,
                                      sim.carries)

        gradient = apply(air) - air[:, None] * apply(ones)
    else:  # a gradient with images is affine in P (the walls' heads): its linear part
        heads = sim.projection.correction_gradient(sim, np.zeros_like(air))
        gradient = gradient - heads - air[:, None] * (
            sim.projection.correction_gradient(sim, ones) - heads)
    correction_update(state.position, state.velocity, gradient, sim.fluid, s.dt, s.density)


def correction(sim) -> None:
    """u = u* - dt/rho grad P (eq. 4). With ``correction_pressure = "solved"`` P is the PPE's
    own solution, not the field clamped at zero: where the solve went below zero (the suction
    at a submerged plate's tip) the clamped field leaves that particle's divergence in place,
    the next solve asks for more suction, and the divergence grows step after step until the
    configuration changes and the pressure around it jumps (docs/theory.md)."""
    state, s = sim.state, sim.settings
    fluid = sim.fluid
    if s.correction_pressure == "solved":
        pressure = state.ppe_pressure
    else:  # the trapped air's part was applied before the solve
        pressure = state.pressure if sim.corrected_pressure is None else sim.corrected_pressure
    gradient = sim.projection.correction_gradient(sim, pressure)
    if gradient is None:
        gradient = sim.gradient.apply(sim.neighbourhood("gradient"), pressure, fluid,
                                      sim.carries)
    if not correction_update(state.position, state.velocity, gradient, fluid, s.dt, s.density):
        bad = np.flatnonzero(~np.isfinite(state.position).all(axis=1))
        raise SimulationError(f"non-finite positions or velocities at step {state.step + 1} "
                              f"(t = {state.time + s.dt:.6g} s), particles {bad[:10].tolist()}")


def shift(sim) -> None:
    sim.shifting.apply(sim)


def mps_stages():
    """The default MPS time step as (name, stage) pairs."""
    return [("move_walls", move_walls), ("explicit", explicit), ("neighbors", neighbors),
            ("collision", collision), ("density", density), ("surface", surface),
            ("pressure", pressure), ("correction", correction), ("shift", shift)]
