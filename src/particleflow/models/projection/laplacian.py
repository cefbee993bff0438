"""The MPS pressure Poisson equation as the paper writes it: the Laplacian model's matrix (eq.
5) and the divergence model's velocity divergence, each discretised on its own."""

import numpy as np

from ...core.interfaces import Projection
from ..gradient.momentum_conserving import rows_product
from .image_terms import ImageGradientRows, image_laplacian, pair_vectors


class LaplacianProjection(Projection):
    """A = -<lap> of the Laplacian model, <div u*> of the divergence model (eq. 5, 7).

    An approximate projection: -D G differs from the Laplacian, so the corrected velocity keeps
    a divergence, and where -D G A^-1 exceeds 2 (disordered particles after impacts) that
    divergence grows with alternating sign from step to step (docs/theory.md).

    With a boundary of mirror images (models/boundary/mirror.py) the images join all three
    operators with P_m = P_k + h_m: eq. 5's pairs in the matrix (their heads on the
    right-hand side), the divergence's pairs with the image's velocity continued evenly (u_m =
    u_k: the wall's flux is in the heads, as in the interior of the approximate projection),
    and eq. 4's pairs in the correction (a gradient of eq. 4's pair form is needed then). The
    particles the images replace enter none of them."""

    name = "laplacian"
    reference = "Koshizuka, Nobe & Oka 1998; paper eq. 5 and 7"

    takes_images = True
    # its pressure alternates step by step after the impacts, and particles below the surface
    # reached the walls' mirror plane when only the fluid pairs' reach collided them
    # (docs/validation.md, "The Laplacian run's blow-up, traced")
    holds_water_off_walls = False

    def __init__(self, **values):
        super().__init__(**values)
        self._rows = ImageGradientRows()  # the correction's G with the images, once per step
        self._offset = None  # (step key, the images' part of the right-hand side)

    @staticmethod
    def particle_matrix(sim, dirichlet):
        """The Laplacian model's matrix over the particles alone (no image pairs), and its
        anchored rows."""
        import scipy.sparse as sp

        indptr, indices, data, anchored = sim.laplacian.matrix(
            sim.neighbourhood("laplacian"), sim.pressure_row, dirichlet)
        size = sim.pressure_particles.size
        return sp.csr_matrix((data, indices, indptr), shape=(size, size)), anchored

    @classmethod
    def matrix_with_images(cls, sim, dirichlet):
        """The Laplacian model's matrix with the boundary's image pairs, its anchored rows and
        the images' heads on the right-hand side (None without images): the one place the
        two are put together (the exact projection's Laplacian share takes it too)."""
        matrix, anchored = cls.particle_matrix(sim, dirichlet)
        images = image_laplacian(sim, dirichlet, anchored)
        if images is None:
            return matrix, anchored, None
        return matrix + images[0], anchored, images[1]

    def matrix(self, sim, dirichlet):
        matrix, anchored, heads = self.matrix_with_images(sim, dirichlet)
        if heads is not None:
            self._offset = (ImageGradientRows.key(sim), heads)
        return matrix, anchored

    def rhs_offset(self, sim, dirichlet):
        """The images' heads in eq. 5's pairs (None without images)."""
        if self._offset is None or self._offset[0] != ImageGradientRows.key(sim):
            return None
        return self._offset[1]

    def divergence(self, sim, velocity, target):
        hood = sim.neighbourhood("divergence")
        images = sim.boundary.images(sim)
        if images is None:
            return sim.divergence.apply(hood, velocity, target)
        out = sim.divergence.apply(hood, velocity, target, sim.carries)
        pairs = images.within(hood.re)
        even = pairs.mirrored_divergence(pair_vectors(pairs, hood, hood.kernel.weight),
                                         np.ascontiguousarray(velocity, dtype=np.float64),
                                         share=0.0)
        return out + np.where(target, even, 0.0)

    def correction_gradient(self, sim, pressure):
        """Without images None (the correction applies the gradient model); with them eq. 4's
        rows with the image pairs, G P + g_h (a boundary that needs images is built only with
        a gradient of that form: scheme/build.py)."""
        if sim.boundary.images(sim) is None:
            return None
        (start, column, vector), extra = self._rows.build(sim,
                                                          sim.gradient.pair_weight(sim.kernel))
        gradient = rows_product(start, column, vector,
                                np.ascontiguousarray(pressure, dtype=np.float64))
        return gradient + extra.head
