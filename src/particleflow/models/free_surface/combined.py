"""Number-density test first, the vector test for the doubtful band (MLParticle-SJTU practice)."""

from ...core.interfaces import FreeSurface
from ...core.params import Param
from ...core.state import FLUID
from .vector_f import surface_vector_norms


class CombinedSurface(FreeSurface):
    """n* < beta_low n0: surface; n* >= beta_high n0: inside; in between: |F| > alpha_ratio |F0|."""

    name = "combined"
    reference = "Zhang, Tang & Wan (MLParticle-SJTU): PND test with the vector-F test of eq. 8-9"
    params = {
        "beta_low": Param(0.8, "below this n*/n0 a particle is on the surface", low=0.0, high=1.0),
        "beta_high": Param(0.97, "at or above this n*/n0 a particle is inside", low=0.0, high=1.0),
        "alpha_ratio": Param(0.9, "alpha / |F0| for the doubtful band", low=0.0, low_open=True),
    }

    def setup(self):
        if self.beta_low > self.beta_high:
            from ...core.errors import CaseError

            raise CaseError("components.free_surface.beta_low",
                            f"{self.beta_low} must not exceed beta_high = {self.beta_high}")

    def detect(self, inputs):
        ratio = inputs.number_density / inputs.n0
        fluid = inputs.kind == FLUID
        doubtful = (ratio >= self.beta_low) & (ratio < self.beta_high) & fluid
        norms = surface_vector_norms(inputs, doubtful)
        surface = (ratio < self.beta_low) | (doubtful &
                                             (norms > self.alpha_ratio * inputs.reference_vector_norm))
        return surface & fluid
