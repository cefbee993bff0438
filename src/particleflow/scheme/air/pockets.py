"""Pockets of trapped air: which void regions they are, their volumes, and their gas from one
step to the next.

A pocket is born at the open air's pressure when the water closes a region off (gauge 0, so
its birth changes nothing), and from then on keeps p V^gamma (adiabatic, p absolute): the gas
neither leaves nor exchanges heat during an impact's milliseconds. A pocket is the same pocket
at the next step when the water particles bordering it are largely the same ones; a pocket that
splits shares its gas by volume (each part at the pressure the whole would have), pockets that
merge take the volume-weighted mean of their pressures; one that joins the open air is gone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grid import nearest_pocket


@dataclass
class Pocket:
    """One pocket's gas: ``constant`` = p V^gamma (p absolute, Pa; V the area of the 2-D
    pocket, m^2, per metre of depth), its ``volume`` and gauge ``pressure`` at the last step,
    and the particles bordering it then (``members``, by their original index)."""

    constant: float
    volume: float
    pressure: float
    members: np.ndarray


def classify(cells, edge, cell_area, min_area, closed):
    """Each region's kind: -1 the open air (a region reaching the grid's edge; in a closed
    tank also the largest region inside it, the air above the water, taken as vented), -2 a
    region smaller than ``min_area`` (m^2: taken as water), else a pocket's index 0, 1, ..."""
    kind = np.full(cells.size, -2, dtype=np.int64)
    kind[edge] = -1
    inside = np.flatnonzero(~edge)
    if closed and inside.size:
        kind[inside[np.argmax(cells[inside])]] = -1
    big = (kind == -2) & (cells * cell_area >= min_area)
    kind[big] = np.arange(int(big.sum()))
    return kind


def attach_small(label, kind, origin, cell, reach):
    """Give each region too small to be a pocket (kind -2) to the pocket whose void is nearest
    to one of its cells within ``reach``, if no open air is nearer: a piece of a pocket that a
    particle between them cuts off for a step or two stays part of its gas and its volume
    (else the pocket's volume jumps by the piece's as it comes and goes). ``kind`` is changed
    in place."""
    small = np.flatnonzero(kind == -2)
    if small.size == 0 or kind.max() < 0:
        return kind
    ix, iy = np.nonzero(label >= 0)
    regions = label[ix, iy]
    mine = kind[regions] == -2
    ix, iy, regions = ix[mine], iy[mine], regions[mine]
    centres = np.column_stack([origin[0] + (ix + 0.5) * cell, origin[1] + (iy + 0.5) * cell])
    distance, nearest = nearest_pocket(centres, origin, cell, label, kind, reach)
    near = nearest >= 0
    if near.any():
        order = np.lexsort((distance[near], regions[near]))  # by region, nearest first
        region, first = np.unique(regions[near][order], return_index=True)
        kind[region] = nearest[near][order][first]
    return kind


def bounding_boxes(label, kind, pockets, margin):
    """Each pocket's cells' index box, widened by ``margin`` cells and cut to the grid:
    (pockets, 4) as x-low, x-high (exclusive), y-low, y-high."""
    nx, ny = label.shape
    boxes = np.zeros((pockets, 4), dtype=np.int64)
    ix, iy = np.nonzero(label >= 0)
    which = kind[label[ix, iy]]
    for p in range(pockets):
        mine = which == p
        boxes[p] = (max(ix[mine].min() - margin, 0), min(ix[mine].max() + margin + 1, nx),
                    max(iy[mine].min() - margin, 0), min(iy[mine].max() + margin + 1, ny))
    return boxes


def volumes(phi, label, kind, boxes, origin, cell, reach):
    """Each pocket's volume, the sum of (1 - phi) cell^2 over the cells whose nearest void (of
    those that count) is the pocket's within ``reach``: its own cells and the water's edge
    around them, where phi passes from 1/2 to 1 (so the volume moves continuously as the water
    does, not by whole cells as the void's edge passes a cell centre)."""
    nx, ny = phi.shape
    near = np.zeros((nx, ny), dtype=np.bool_)
    for x0, x1, y0, y1 in boxes:
        near[x0:x1, y0:y1] = True
    ix, iy = np.nonzero(near)
    centres = np.column_stack([origin[0] + (ix + 0.5) * cell, origin[1] + (iy + 0.5) * cell])
    _, nearest = nearest_pocket(centres, origin, cell, label, kind, reach)
    empty = 1.0 - np.minimum(phi[ix, iy], 1.0)
    mine = nearest >= 0
    return np.bincount(nearest[mine], weights=empty[mine], minlength=len(boxes)) * cell * cell


def follow(previous, owner_of, members, volume, gamma, atmosphere, min_votes=0.1):
    """This step's pockets from the last step's: for pocket c with bordering particles
    ``members[c]`` (original indices) and ``volume[c]``, its parents are the last step's
    pockets (``owner_of``: original index -> last pocket, -1) holding at least ``min_votes``
    of its members (two at the least). A pocket part of which opens to the open air puts all
    its gas into what stays sealed (docs/theory.md, "Trapped air": what this model does not
    do). Returns the list of :class:`Pocket`."""
    parents = []
    for c, mine in enumerate(members):
        owners = owner_of[mine]
        owners = owners[owners >= 0]
        votes = np.bincount(owners, minlength=len(previous))
        parents.append(np.flatnonzero(votes >= max(2, min_votes * mine.size)))
    # each parent's volume now: its share of every child, by the parents' last volumes
    share = []
    now = np.zeros(len(previous))
    for c, mine in enumerate(parents):
        last = np.array([previous[p].volume for p in mine])
        share.append(last / last.sum() if mine.size else last)
        now[mine] += share[c] * volume[c]
    pockets = []
    for c, mine in enumerate(parents):
        if mine.size:
            absolute = sum(s * previous[p].constant / now[p] ** gamma
                           for p, s in zip(mine, share[c]))
        else:
            absolute = atmosphere
        pockets.append(Pocket(absolute * volume[c] ** gamma, float(volume[c]),
                              float(absolute - atmosphere), members[c]))
    return pockets
