"""The two faces of a plate: pairs that would reach through a baffle are taken out of the
neighbour lists.

A plate (geometry.shapes.baffles) is a few lattice rows of wall and dummy particles. With a
gradient that reaches further than two spacings the fluid above a three-row plate sees its
middle row, which must then carry the pressure of the fluid above it, and the fluid below sees
the same row, which must carry theirs: one particle cannot do both, and one that tried (a PPE
unknown coupled to the fluid on both sides) passed pressure through the plate. So the plates'
particles belong to a face (+1 top, -1 bottom; ``state.face``), a row both faces need is laid
out twice at the same place, once per face (+2 and -2), and a pair is taken out of the lists where

- a fluid particle and a faced particle lie on different sides of the plate's mid-plane
  (``state.face_offset`` is the faced particle's height above it, in the tank frame), or
- two faced particles belong to different faces (the plate's own two sides, or a row and its
  twin, which share a place).

Unfaced particles (the tank, the plates' tips and dummy cores) see and are seen by every
particle, so a case without plates keeps every pair. The solid pairs taken out are returned
too, less the twins of the rows seen on this side: a wall particle's number density counts the
whole plate behind it once (the waterline test and the wall's source read it), as it did
before the plate had faces.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .neighbors import Neighbors
from .state import FLUID


@nb.njit(cache=True, inline="always")
def _visible(position, kind, face, offset, normal, i, j):
    i, j = np.int64(i), np.int64(j)
    if face[i] == 0 and face[j] == 0:
        return True
    if face[i] != 0 and face[j] != 0:
        return (face[i] > 0) == (face[j] > 0)
    faced, other = j, i
    if face[i] != 0:
        faced, other = i, j
    if kind[other] != FLUID:
        return True
    height = offset[faced]
    for d in range(position.shape[1]):
        height += normal[d] * (position[other, d] - position[faced, d])
    return (height >= 0.0) == (face[faced] > 0)


@nb.njit(cache=True, inline="always")
def _counted(kind, face, i, j):
    """A hidden pair the number density counts: solid behind a face, unless its place is also
    held by its twin on this side (face +-2: a row laid out once per face)."""
    return kind[i] != FLUID and kind[j] != FLUID and abs(face[j]) != 2


@nb.njit(cache=True, parallel=True)
def _split(indptr, indices, position, kind, face, offset, normal):
    n = indptr.size - 1
    seen = np.zeros(n + 1, dtype=np.int64)
    hidden = np.zeros(n + 1, dtype=np.int64)
    for i in nb.prange(n):
        for k in range(indptr[i], indptr[i + 1]):
            j = np.int64(indices[k])
            if _visible(position, kind, face, offset, normal, i, j):
                seen[i + 1] += 1
            elif _counted(kind, face, i, j):
                hidden[i + 1] += 1
    seen_ptr = np.cumsum(seen)
    hidden_ptr = np.cumsum(hidden)
    seen_idx = np.empty(seen_ptr[n], dtype=indices.dtype)
    hidden_idx = np.empty(hidden_ptr[n], dtype=indices.dtype)
    for i in nb.prange(n):
        a, b = seen_ptr[i], hidden_ptr[i]
        for k in range(indptr[i], indptr[i + 1]):
            j = np.int64(indices[k])
            if _visible(position, kind, face, offset, normal, i, j):
                seen_idx[a] = indices[k]
                a += 1
            elif _counted(kind, face, i, j):
                hidden_idx[b] = indices[k]
                b += 1
    return (seen_ptr.astype(indptr.dtype), seen_idx, hidden_ptr.astype(indptr.dtype),
            hidden_idx)


def split_by_faces(neighbors: Neighbors, position, kind, face, offset,
                   normal) -> tuple[Neighbors, Neighbors | None]:
    """The pairs the plates' faces leave visible, and the solid pairs they hide (None without
    faced particles). ``normal``: the plates' upward normal in the world frame (the tank's
    (0, 1) turned with it)."""
    if not face.any():
        return neighbors, None
    seen_ptr, seen_idx, hidden_ptr, hidden_idx = _split(
        neighbors.indptr, neighbors.indices, position, kind, face, offset,
        np.ascontiguousarray(normal, dtype=np.float64))
    return (Neighbors(seen_ptr, seen_idx, neighbors.radius, neighbors.position),
            Neighbors(hidden_ptr, hidden_idx, neighbors.radius, neighbors.position))


def seen_from(point, position, face, offset, normal) -> np.ndarray:
    """The particles a point in the fluid sees by the rule above (a probe's point: a wall
    probe beside a plate averages only the face on its side)."""
    height = offset + (np.asarray(point, dtype=np.float64) - position) @ np.asarray(normal)
    return (face == 0) | ((height >= 0.0) == (face > 0))
