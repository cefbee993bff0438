"""The boundary's mirror images as terms of the projections' operators (core/images.py has the
pairs): their eq. 4 vectors merged into the gradient's rows, their heads, their eq. 5 pairs
in the Laplacian's matrix. Shared by the exact and the Laplacian projection, so both see the
same images with the same weights."""

from __future__ import annotations

import functools
import inspect
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ...core.images import ImagePairs, distance_weights, fill_image_entries, merged_rows
from ...core.specialise import specialise


@dataclass
class ImageRows:
    """A step's image pairs as a gradient's rows use them: the fluid's (merged into G's rows:
    their eq. 4 vectors and the heads' part of G P by particle, ``head``) and the plates' (no
    row of G: their divergence only)."""

    pairs: ImagePairs
    vector: np.ndarray
    head: np.ndarray
    wall_pairs: ImagePairs
    wall_vector: np.ndarray


@functools.cache
def _takes_room_of(cls) -> bool:
    return "room" in inspect.signature(cls.matrix_rows).parameters


def _takes_room(gradient) -> bool:
    """Whether the gradient's ``matrix_rows`` leaves room at each row's end (``room``): a
    plugin's may not, and its rows are then merged with the images by a copy."""
    return _takes_room_of(type(gradient))


def pair_vectors(pairs: ImagePairs, hood, weight) -> np.ndarray:
    """D/n0 w(r) r_im / r^2 per pair: eq. 4's (and the MPS divergence's) pair vector with the
    compiled pair weight ``weight`` and the neighbourhood's n0."""
    return (hood.dimensions / hood.n0) * pairs.offset * (
        specialise(distance_weights, weight)(pairs.distance, hood.re)
        / np.maximum(pairs.distance, 1e-300) ** 2)[:, None]


class ImageGradientRows:
    """Eq. 4's gradient by rows at this step's positions with the boundary's image pairs
    appended (an image's column is its source's, P_m = P_k + h_m), built once per pressure
    stage: ``(start, column, vector)`` and the step's :class:`ImageRows` (None without
    images). The gradient must have eq. 4's pair form (``matrix_rows``)."""

    def __init__(self):
        self._cached = None  # (step key, rows, ImageRows or None)

    @staticmethod
    def key(sim):
        return (sim.state.step, id(sim.neighbors))

    def build(self, sim, weight):
        """The rows and images for this step (built if not yet)."""
        key = self.key(sim)
        if self._cached is not None and self._cached[0] == key:
            return self._cached[1], self._cached[2]
        hood = sim.neighbourhood("gradient")
        images = sim.boundary.images(sim)
        extra = None
        if images is None:
            rows = sim.gradient.matrix_rows(hood, sim.fluid, sim.carries)
        else:  # with eq. 4's plain pairs only (scheme/build.py refuses others)
            pairs = images.within(hood.re)
            count, dim = hood.position.shape
            vector = pair_vectors(pairs, hood, weight)
            # the fluid's pairs join G's rows; a plate particle's (no row of G) its divergence
            fluid_owned = sim.fluid[pairs.owner]
            wall_pairs, wall_vector = pairs.select(~fluid_owned), vector[~fluid_owned]
            pairs, vector = pairs.select(fluid_owned), vector[fluid_owned]
            image_start = pairs.starts(count)
            if _takes_room(sim.gradient):  # the rows made with room for the images
                rows = sim.gradient.matrix_rows(hood, sim.fluid, sim.carries,
                                                room=np.diff(image_start))
                fill_image_entries(*rows, image_start, pairs.source, vector)
            else:
                rows = merged_rows(*sim.gradient.matrix_rows(hood, sim.fluid, sim.carries),
                                   image_start, pairs.source, vector)
            head = np.column_stack([np.bincount(pairs.owner, weights=vector[:, d] * pairs.head,
                                                minlength=count) for d in range(dim)])
            extra = ImageRows(pairs, vector, head, wall_pairs, wall_vector)
        self._cached = (key, rows, extra)
        return rows, extra

    def current(self, sim):
        """The rows and images if :meth:`build` made them at this step's positions, else
        None."""
        if self._cached is None or self._cached[0] != self.key(sim):
            return None
        return self._cached[1], self._cached[2]


def image_laplacian(sim, dirichlet, anchored):
    """The images' part of the Laplacian model's matrix (eq. 5's pairs with P_m = P_k + h_m)
    over the free rows, and its known part on the right-hand side, as ``(matrix, offset)``;
    marks in ``anchored`` the rows that couple to a Dirichlet source. None without images."""
    images = sim.boundary.images(sim)
    if images is None:
        return None
    hood = sim.neighbourhood("laplacian")
    pairs = images.within(hood.re)
    coefficient = (2.0 * hood.dimensions / (hood.n0 * hood.lam)) * specialise(
        distance_weights, hood.kernel.weight)(pairs.distance, hood.re)
    row_of = sim.pressure_row
    free = ~dirichlet[pairs.owner]
    coupled = free & ~dirichlet[pairs.source]
    size = sim.pressure_particles.size
    here, there = row_of[pairs.owner], row_of[pairs.source]
    matrix = sp.csr_matrix(
        (np.concatenate([coefficient[free], -coefficient[coupled]]),
         (np.concatenate([here[free], here[coupled]]),
          np.concatenate([here[free], there[coupled]]))), shape=(size, size))
    anchored[here[free & dirichlet[pairs.source]]] = True
    offset = np.bincount(here[free], weights=(coefficient * pairs.head)[free], minlength=size)
    return matrix, offset
