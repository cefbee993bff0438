"""Number-density test first, the vector test for the doubtful band (MLParticle-SJTU practice)."""

import numpy as np

from ...core.interfaces import FreeSurface
from ...core.params import Param
from ...core.state import FLUID
from .vector_f import surface_vector_norms


class CombinedSurface(FreeSurface):
    """n* < beta_low n0: surface; n* >= beta_high n0: inside; in between: |F| > alpha_ratio |F0|.

    With ``hysteresis`` = h > 0 (0.1 by default) a particle turns surface on the plain test and
    stays surface while it passes the looser thresholds beta (1 + h), alpha (1 - h): one standing
    at a threshold no longer turns surface and back from one step to the next (in the violent
    stage 1.2 fluid flags a step turned with h = 0). Turning is never stricter than the plain
    test: a margin there (tried first) missed the top particle at a wall, whose n*/n0 = 0.75
    and |F| = 0.83 |F0| pass the plain test only. h = 0 is the plain test.

    Above the band the held flag is a Dirichlet row the soft band does not soften: a fluid
    particle in the corner of a baffle plate and the side wall (the vector test sees fluid on
    one side only) stayed surface at P = 840 Pa while its n*/n0 rose from 1.01 to 1.07, then
    turned inside at 10 kPa in one step (docs/validation.md, "The baffled tanks remade with
    the soft waterline"). ``hold_above_band = false`` ends the hold at beta_high."""

    name = "combined"
    reference = "Zhang, Tang & Wan (MLParticle-SJTU): PND test with the vector-F test of eq. 8-9"
    params = {
        "beta_low": Param(0.8, "below this n*/n0 a particle is on the surface", low=0.0, high=1.0),
        "beta_high": Param(0.97, "at or above this n*/n0 a particle is inside", low=0.0, high=1.0),
        "alpha_ratio": Param(0.9, "alpha / |F0| for the doubtful band", low=0.0, low_open=True),
        "hysteresis": Param(0.1, "relative margin by which a surface particle stays surface",
                            low=0.0, high=0.5),
        "hold_above_band": Param(True, "whether the hysteresis may hold a particle surface "
                                       "at or above beta_high (up to beta_high (1 + h)); "
                                       "false: there it is inside, so with band = 'soft' no "
                                       "row turns from Dirichlet to free in one step",
                                 kind=bool),
        "band": Param("flags", "the doubtful band in the PPE: 'flags' (a particle's row is "
                               "Dirichlet or free as its flag says) or 'soft' (free, pulled "
                               "to P = 0 by a share that grows from 0 at beta_high to 1 at "
                               "beta_low)", kind=str, choices=("flags", "soft")),
        "band_target": Param("zero", "with band = soft: what a band row is pulled to, P = 0 "
                                     "or 'surface', the value the surface-pressure model "
                                     "extrapolates for it as a surface particle (at share 1 "
                                     "the row is then the surface's condition)", kind=str,
                             choices=("zero", "surface")),
    }

    def setup(self):
        from ...core.errors import CaseError

        if self.beta_low > self.beta_high:
            raise CaseError("components.free_surface.beta_low",
                            f"{self.beta_low} must not exceed beta_high = {self.beta_high}")

    def detect(self, inputs):
        ratio = inputs.number_density / inputs.n0
        fluid = inputs.kind == FLUID
        previous = inputs.previous if self.hysteresis > 0.0 else None
        margin = self.hysteresis if previous is not None else 0.0
        # the staying thresholds bound the band where F is needed
        doubtful = (ratio >= self.beta_low) & (ratio < self.beta_high * (1.0 + margin)) & fluid
        norms = surface_vector_norms(inputs, doubtful)
        reference = inputs.reference_vector_norm

        def test(margin):
            low, high = self.beta_low * (1.0 + margin), self.beta_high * (1.0 + margin)
            if not self.hold_above_band:
                high = min(high, self.beta_high)
            band = (ratio >= low) & (ratio < high)
            return (ratio < low) | (band & (norms > self.alpha_ratio * (1.0 - margin) * reference))

        if previous is None:
            return test(0.0) & fluid
        return (test(0.0) | (test(margin) & np.asarray(previous, dtype=np.bool_))) & fluid

    def band_share(self, inputs):
        """With ``band = "soft"``: (beta_high - n*/n0) / (beta_high - beta_low) over the fluid
        in [beta_low, beta_high), 0 elsewhere (below beta_low the number-density test makes a
        particle surface, a Dirichlet row: the share's limit there). Continuous in n*, so a
        particle entering or leaving the band changes its row gradually."""
        if self.band != "soft" or self.beta_high <= self.beta_low:
            return None
        ratio = inputs.number_density / inputs.n0
        share = (self.beta_high - ratio) / (self.beta_high - self.beta_low)
        inside = (inputs.kind == FLUID) & (ratio >= self.beta_low) & (ratio < self.beta_high)
        return np.where(inside, np.clip(share, 0.0, 1.0), 0.0)
