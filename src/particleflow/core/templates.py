"""Neighbour-loop templates: an operator writes only its pair body, a template loops.

"What is computed" is a small compiled function of one pair (i, j); "how it is looped" is one
of the templates below, shared by every operator of that shape. A model binds its kernel's
weight and its pair body to a template with :func:`particleflow.core.specialise.specialise`::

    @nb.njit(cache=True, inline="always")
    def pressure_pair(field, i, j, r2, weight):       # eq. 4's coefficient of r_ij
        return (field[j] + field[i]) / r2 * weight

    loop = specialise(vector_pair_sum, kernel.weight, coefficient=pressure_pair,
                      component=along_pair)
    loop(position, pressure, indptr, indices, target, carries, re, dim / n0, out)

Rules for a pair body (a plugin's too):

- a module-level function compiled with ``nb.njit(cache=True, inline="always")``, importable by
  its module and name (the specialised loop is written out as source that imports it, which is
  what lets numba cache it across processes; a lambda or a closure falls back to a loop compiled
  anew in every process);
- its arguments are the ones the template passes (below), arrays indexed by particle, and it
  returns one float; it allocates nothing and calls no Python;
- ``weight`` is ``w(r_ij, re)`` of the bound kernel; only pairs within ``re`` whose j is in
  ``include`` reach the body, and only rows in ``target`` are computed (others are 0);
- a loop of one's own (not a template) skips the pairs at r >= re by the templates' own test,
  ``squared_distance(position, i, j) < re * re``: the lists it is given may be the search's or
  cut to a radius at or beyond ``re`` (``Neighbors.within``: the search's inner lists, also
  after particles moved a little since the search), and only that test makes them all give
  the same sums.

The templates:

- :func:`vector_pair_sum`: out[i, c] = scale sum_j coefficient(field, i, j, r2, w)
  x component(position, field, i, j, c), for c < out.shape[1] (gradients, the surface vector,
  the Laplacian of several channels);
- :func:`scalar_pair_sum`: out[i] = scale sum_j term(position, field, i, j, r2, w) (number
  density, divergence);
- :func:`matrix_rows`: the CSR rows of a symmetric pair operator A_ij = -coef entry(r2, w),
  A_ii = -sum of the row's off-diagonal terms (the PPE of a Laplacian);
- :func:`approach_update`: a velocity change of every fluid particle from its too-close,
  approaching neighbours, speed(approach, r, limit, share, parameter, dt) along the pair (the
  collision models);
- :func:`reaches`: whether a particle has a neighbour of a set within re with w > 0 (the
  first such neighbour ends its search).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .loops import squared_distance


@nb.njit(cache=True, inline="always")
def along_pair(position, field, i, j, c):
    """Component c of r_j - r_i: the direction of a pair force."""
    return position[j, c] - position[i, c]


@nb.njit(cache=True, inline="always")
def field_difference(position, field, i, j, c):
    """field[j, c] - field[i, c]: a Laplacian's channel difference."""
    return field[j, c] - field[i, c]


@nb.njit(cache=True, inline="always")
def difference_dyad(position, field, i, j, c):
    """Entry c = a D + b of (field_j - field_i) (r_j - r_i)^T (D the dimension): with the
    velocity as the field, one pair's share of grad u; with the position, of the moment matrix
    sum r_ij r_ij^T."""
    dim = position.shape[1]
    a = c // dim
    b = c - a * dim
    return (field[j, a] - field[i, a]) * (position[j, b] - position[i, b])


@nb.njit(cache=True, inline="always")
def the_weight(field, i, j, r2, weight):
    """The kernel weight itself (a Laplacian's coefficient)."""
    return weight


@nb.njit(cache=True, inline="always")
def weight_term(position, field, i, j, r2, weight):
    """The weight itself: summed, the number density."""
    return weight


@nb.njit(parallel=True)  # cached through core.specialise
def reaches(position, indptr, indices, candidates, members, re, w, out):
    """out[i] = whether candidate i has a neighbour j in ``members`` within re with
    w(r_ij) > 0 (False for the others): what a pair sum of the weights over the members
    says by being > 0, the weights being >= 0, without summing past the first."""
    re2 = re * re
    for i in nb.prange(out.size):
        out[i] = False
    asked = np.flatnonzero(candidates)
    for t in nb.prange(asked.size):
        i = asked[t]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if members[j]:
                r2 = squared_distance(position, i, j)
                if r2 < re2 and w(np.sqrt(r2), re) > 0.0:
                    out[i] = True
                    break
    return out


@nb.njit(parallel=True)  # cached through core.specialise
def vector_pair_sum(position, field, indptr, indices, target, include, re, scale, w,
                    coefficient, component, out):
    """out[i, c] = scale sum_j coefficient(...) component(..., c) over j in include, r < re."""
    n = position.shape[0]
    channels = out.shape[1]
    re2 = re * re
    for i in nb.prange(n):
        for c in range(channels):
            out[i, c] = 0.0
    targets = np.flatnonzero(target)  # balanced: the fluid comes first in the particle order
    for t in nb.prange(targets.size):
        i = targets[t]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not include[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            a = coefficient(field, i, j, r2, w(np.sqrt(r2), re))
            for c in range(channels):
                out[i, c] += a * component(position, field, i, j, c)
        for c in range(channels):
            out[i, c] *= scale
    return out


@nb.njit(parallel=True)  # cached through core.specialise
def scalar_pair_sum(position, field, indptr, indices, target, include, re, scale, w, term,
                    out):
    """out[i] = scale sum_j term(position, field, i, j, r2, w(r)) over j in include, r < re."""
    n = position.shape[0]
    re2 = re * re
    for i in nb.prange(n):
        out[i] = 0.0
    targets = np.flatnonzero(target)
    for t in nb.prange(targets.size):
        i = targets[t]
        total = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not include[j]:
                continue
            r2 = squared_distance(position, i, j)
            if r2 < re2:
                total += term(position, field, i, j, r2, w(np.sqrt(r2), re))
        out[i] = scale * total
    return out


@nb.njit(parallel=True)  # cached through core.specialise
def matrix_rows(position, indptr, indices, rows, unknown, dirichlet, re, coef, identity, w,
                entry):
    """CSR of A over the particles ``rows`` (ascending; ``unknown[i]`` is particle i's row or
    -1 for particles outside the system), A_ij = -coef entry(r2, w) for free neighbours j,
    A_ii = coef sum_j entry(r2, w) over every neighbour in the system; a Dirichlet neighbour
    (value 0) adds to the diagonal only. A Dirichlet row is ``identity`` on the diagonal and
    nothing else, so the system keeps its size and order and stays symmetric. Returns
    ``(indptr, columns, data, anchored)``; ``anchored[r]``: row r is Dirichlet or couples to a
    Dirichlet particle."""
    re2 = re * re
    nrows = rows.size
    size = np.zeros(nrows + 1, dtype=np.int64)
    for r in nb.prange(nrows):
        i = rows[r]
        count = 1
        if not dirichlet[i]:
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if unknown[j] < 0 or dirichlet[j]:
                    continue
                r2 = squared_distance(position, i, j)
                if r2 < re2:
                    count += 1
        size[r + 1] = count
    for r in range(nrows):
        size[r + 1] += size[r]
    cols = np.empty(size[nrows], dtype=np.int64)
    data = np.empty(size[nrows])
    anchored = np.zeros(nrows, dtype=np.bool_)
    for r in nb.prange(nrows):
        i = rows[r]
        slot = size[r]
        if dirichlet[i]:
            cols[slot] = r
            data[slot] = identity
            anchored[r] = True
            continue
        diagonal_slot = -1
        diagonal = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if unknown[j] < 0:
                continue
            r2 = squared_distance(position, i, j)
            if r2 >= re2:
                continue
            a = coef * entry(r2, w(np.sqrt(r2), re))
            diagonal += a
            if dirichlet[j]:
                if a > 0.0:
                    anchored[r] = True
                continue
            if diagonal_slot < 0 and j > i:
                diagonal_slot = slot
                slot += 1
            cols[slot] = unknown[j]
            data[slot] = -a
            slot += 1
        if diagonal_slot < 0:
            diagonal_slot = slot
        cols[diagonal_slot] = r
        data[diagonal_slot] = diagonal
    return size, cols, data, anchored


@nb.njit(cache=True, inline="always")
def weight_entry(r2, weight):
    """The kernel weight as a matrix entry (the Laplacian of eq. 5)."""
    return weight


@nb.njit(parallel=True)  # cached through core.specialise
def approach_update(position, velocity, fluid, wall_reach, indptr, indices, fluid_distance,
                    parameter, dt, speed):
    """Each fluid i and neighbour j closer than ``fluid_distance`` (j fluid) or
    ``wall_reach[i]`` (j not fluid; 0: i collides with no wall) that approach each other at
    ``approach`` > 0: u_i changes by -speed(approach, r, limit, share, parameter, dt)
    (r_j - r_i)/r, share 1/2 for a fluid pair (equal masses share it) and 1 at a wall (which
    does not move). Every pair sees the velocities from before the update; a fluid particle's
    position then moves by dt times its velocity change."""
    n, dim = position.shape
    new_velocity = velocity.copy()
    moving = np.flatnonzero(fluid)
    for t in nb.prange(moving.size):
        i = moving[t]
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            limit = fluid_distance if fluid[j] else wall_reach[i]
            r2 = squared_distance(position, i, j)
            if r2 >= limit * limit or r2 == 0.0:
                continue
            r = np.sqrt(r2)
            approach = 0.0
            for d in range(dim):
                approach += (velocity[i, d] - velocity[j, d]) * (position[j, d] - position[i, d]) / r
            if approach <= 0.0:
                continue
            change = speed(approach, r, limit, 0.5 if fluid[j] else 1.0, parameter, dt)
            for d in range(dim):
                new_velocity[i, d] -= change * (position[j, d] - position[i, d]) / r
    for t in nb.prange(moving.size):
        i = moving[t]
        for d in range(dim):
            position[i, d] += dt * (new_velocity[i, d] - velocity[i, d])
            velocity[i, d] = new_velocity[i, d]


@nb.njit(parallel=True)  # cached through core.specialise
def weight_rows(position, indptr, indices, target, include, re, w):
    """CSR (particles by particles) of the kernel weights w(r_ij) of the rows in ``target``
    to their neighbours j in ``include`` within ``re``: the weights of an interpolation (a
    Shepard average once each row is divided by its sum). Returns ``(indptr, columns, data)``."""
    n = position.shape[0]
    re2 = re * re
    size = np.zeros(n + 1, dtype=np.int64)
    for i in nb.prange(n):
        if not target[i]:
            continue
        count = 0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if include[j] and j != i and squared_distance(position, i, j) < re2:
                count += 1
        size[i + 1] = count
    for i in range(n):
        size[i + 1] += size[i]
    cols = np.empty(size[n], dtype=np.int64)
    data = np.empty(size[n])
    for i in nb.prange(n):
        slot = size[i]
        if not target[i]:
            continue
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not include[j] or j == i:
                continue
            r2 = squared_distance(position, i, j)
            if r2 < re2:
                cols[slot] = j
                data[slot] = w(np.sqrt(r2), re)
                slot += 1
    return size, cols, data
