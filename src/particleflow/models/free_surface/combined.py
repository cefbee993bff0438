"""Number-density test first, the vector test for the doubtful band (MLParticle-SJTU practice)."""

import numpy as np

from ...core.interfaces import FreeSurface
from ...core.params import Param
from ...core.state import FLUID
from .vector_f import surface_vector_norms


class CombinedSurface(FreeSurface):
    """n* < beta_low n0: surface; n* >= beta_high n0: inside; in between: |F| > alpha_ratio |F0|.

    With ``hysteresis`` = h > 0 a particle turns surface only on the stricter thresholds
    beta (1 - h), alpha (1 + h) and stays surface while it passes the looser beta (1 + h),
    alpha (1 - h): a particle standing at a threshold no longer turns surface and back from
    one step to the next."""

    name = "combined"
    reference = "Zhang, Tang & Wan (MLParticle-SJTU): PND test with the vector-F test of eq. 8-9"
    params = {
        "beta_low": Param(0.8, "below this n*/n0 a particle is on the surface", low=0.0, high=1.0),
        "beta_high": Param(0.97, "at or above this n*/n0 a particle is inside", low=0.0, high=1.0),
        "alpha_ratio": Param(0.9, "alpha / |F0| for the doubtful band", low=0.0, low_open=True),
        "hysteresis": Param(0.0, "relative margin between turning surface and staying surface",
                            low=0.0, high=0.5),
    }

    def setup(self):
        from ...core.errors import CaseError

        if self.beta_low > self.beta_high:
            raise CaseError("components.free_surface.beta_low",
                            f"{self.beta_low} must not exceed beta_high = {self.beta_high}")
        if self.alpha_ratio * (1.0 + self.hysteresis) >= 1.0:
            raise CaseError("components.free_surface.hysteresis",
                            f"alpha_ratio (1 + hysteresis) = "
                            f"{self.alpha_ratio * (1.0 + self.hysteresis):.3g} must stay below 1: "
                            "a flat free surface (|F| = |F0|) would never turn surface")

    def detect(self, inputs):
        ratio = inputs.number_density / inputs.n0
        fluid = inputs.kind == FLUID
        previous = inputs.previous if self.hysteresis > 0.0 else None
        margin = self.hysteresis if previous is not None else 0.0
        # the loosest thresholds bound the band where F is needed
        doubtful = (ratio >= self.beta_low * (1.0 - margin)) \
            & (ratio < self.beta_high * (1.0 + margin)) & fluid
        norms = surface_vector_norms(inputs, doubtful)
        reference = inputs.reference_vector_norm

        def test(sign):
            low, high = self.beta_low * (1.0 + sign * margin), self.beta_high * (1.0 + sign * margin)
            band = (ratio >= low) & (ratio < high)
            alpha = self.alpha_ratio * (1.0 - sign * margin)
            return (ratio < low) | (band & (norms > alpha * reference))

        if previous is None:
            return test(0.0) & fluid
        return (test(-1.0) | (test(1.0) & np.asarray(previous, dtype=np.bool_))) & fluid
