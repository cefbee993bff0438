"""The MPS pressure Poisson equation as the paper writes it: the Laplacian model's matrix (eq.
5) and the divergence model's velocity divergence, each discretised on its own."""

from ...core.interfaces import Projection


class LaplacianProjection(Projection):
    """A = -<lap> of the Laplacian model, <div u*> of the divergence model (eq. 5, 7).

    An approximate projection: -D G differs from the Laplacian, so the corrected velocity keeps
    a divergence, and where -D G A^-1 exceeds 2 (disordered particles after impacts) that
    divergence grows with alternating sign from step to step (docs/theory.md)."""

    name = "laplacian"
    reference = "Koshizuka, Nobe & Oka 1998; paper eq. 5 and 7"

    def matrix(self, sim, dirichlet):
        import scipy.sparse as sp

        indptr, indices, data, anchored = sim.laplacian.matrix(
            sim.neighbourhood("laplacian"), sim.pressure_row, dirichlet)
        size = sim.pressure_particles.size
        return sp.csr_matrix((data, indices, indptr), shape=(size, size)), anchored

    def divergence(self, sim, velocity, target):
        return sim.divergence.apply(sim.neighbourhood("divergence"), velocity, target)
