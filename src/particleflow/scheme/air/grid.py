"""The compiled loops of the trapped-air stage, on a grid of square cells over the particles.

The occupancy of a cell is the kernel sum of every particle (fluid and walls alike) at its
centre over a full lattice's sum, phi (1 inside the water or a wall, 0 far from both); the void
is where phi < 1/2, the level the wave gauges take for the free surface (probes/elevation.py).
"""

import numba as nb
import numpy as np

from ...probes.loops import _wendland


@nb.njit(cache=True, parallel=True)
def occupancy(position, origin, cell, nx, ny, radius, normal):
    """phi on an (nx, ny) grid of cells of size ``cell`` from ``origin``: the Wendland C2 sum
    (support ``radius``) of every particle at the cell centres over ``normal``. Gathered by
    columns of cells (each thread its own columns) from the particles binned by column."""
    n = position.shape[0]
    column = np.empty(n, dtype=np.int64)
    count = np.zeros(nx + 1, dtype=np.int64)
    for i in range(n):
        c = int((position[i, 0] - origin[0]) / cell)
        c = min(max(c, 0), nx - 1)
        column[i] = c
        count[c + 1] += 1
    for c in range(nx):
        count[c + 1] += count[c]
    order = np.empty(n, dtype=np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        order[fill[column[i]]] = i
        fill[column[i]] += 1
    reach = int(np.ceil(radius / cell))
    phi = np.zeros((nx, ny))
    for ix in nb.prange(nx):
        x = origin[0] + (ix + 0.5) * cell
        for c in range(max(ix - reach, 0), min(ix + reach + 1, nx)):
            for k in range(count[c], count[c + 1]):
                i = order[k]
                dx = position[i, 0] - x
                if abs(dx) >= radius:
                    continue
                low = max(int((position[i, 1] - radius - origin[1]) / cell), 0)
                high = min(int((position[i, 1] + radius - origin[1]) / cell) + 1, ny)
                for iy in range(low, high):
                    dy = position[i, 1] - (origin[1] + (iy + 0.5) * cell)
                    r2 = dx * dx + dy * dy
                    if r2 < radius * radius:
                        phi[ix, iy] += _wendland(np.sqrt(r2) / radius)
    for ix in nb.prange(nx):
        for iy in range(ny):
            phi[ix, iy] /= normal
    return phi


@nb.njit(cache=True)
def void_regions(phi, level):
    """The connected regions (by cell faces) of the cells with phi < ``level``: a label per
    cell (-1 outside the void), and per region its cell count and whether it reaches the
    grid's edge (the open air outside a tank or above an open one)."""
    nx, ny = phi.shape
    label = np.full((nx, ny), -1, dtype=np.int64)
    cells = np.zeros(nx * ny, dtype=np.int64)
    edge = np.zeros(nx * ny, dtype=np.bool_)
    stack = np.empty(nx * ny, dtype=np.int64)
    regions = 0
    for sx in range(nx):
        for sy in range(ny):
            if phi[sx, sy] >= level or label[sx, sy] >= 0:
                continue
            label[sx, sy] = regions
            top = 0
            stack[top] = sx * ny + sy
            top += 1
            while top > 0:
                top -= 1
                ix = stack[top] // ny
                iy = stack[top] % ny
                cells[regions] += 1
                if ix == 0 or iy == 0 or ix == nx - 1 or iy == ny - 1:
                    edge[regions] = True
                for d in range(4):
                    jx = ix + (1 if d == 0 else -1 if d == 1 else 0)
                    jy = iy + (1 if d == 2 else -1 if d == 3 else 0)
                    if 0 <= jx < nx and 0 <= jy < ny and label[jx, jy] < 0 \
                            and phi[jx, jy] < level:
                        label[jx, jy] = regions
                        stack[top] = jx * ny + jy
                        top += 1
            regions += 1
    return label, cells[:regions].copy(), edge[:regions].copy()


@nb.njit(cache=True, parallel=True)
def nearest_pocket(points, origin, cell, label, kind_of, reach):
    """For each point, the distance to the nearest void cell that counts (its region's
    ``kind_of`` >= -1: a pocket's index, or -1 for the open air; -2, a region too small to be
    a pocket, is taken as water) within ``reach``, and that cell's kind: the pocket's index,
    -1 for the open air, -2 for no void within reach (distance ``inf``)."""
    nx, ny = label.shape
    m = points.shape[0]
    distance = np.full(m, np.inf)
    nearest = np.full(m, -2, dtype=np.int64)
    span = int(np.ceil(reach / cell))
    for p in nb.prange(m):
        cx = int(np.floor((points[p, 0] - origin[0]) / cell))
        cy = int(np.floor((points[p, 1] - origin[1]) / cell))
        best = reach * reach
        which = -2
        for ix in range(max(cx - span, 0), min(cx + span + 1, nx)):
            dx = origin[0] + (ix + 0.5) * cell - points[p, 0]
            for iy in range(max(cy - span, 0), min(cy + span + 1, ny)):
                region = label[ix, iy]
                if region < 0 or kind_of[region] < -1:
                    continue
                dy = origin[1] + (iy + 0.5) * cell - points[p, 1]
                r2 = dx * dx + dy * dy
                # ties to the lower kind, so the answer does not depend on the scan's order
                if r2 < best or (r2 == best and which >= -1 and kind_of[region] < which):
                    best = r2
                    which = kind_of[region]
        if which >= -1:
            distance[p] = np.sqrt(best)
            nearest[p] = which
    return distance, nearest
