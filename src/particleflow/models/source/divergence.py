"""The velocity-divergence source term (projection method)."""

from ...core.interfaces import Source


class DivergenceSource(Source):
    """rho/dt div(u*) (the package default, with the exact projection's divergence): nothing
    pulls n back to n0, so particles may cluster in violent flow (n up to 1.05 n0 at the 99th
    percentile in the coarse sloshing case, against 1.02 with eq. 7's density term), while still
    water stays far calmer (docs/validation.md). ``mixed`` with a ``relaxation_time`` adds a
    density term that is as stiff at any dt."""

    name = "divergence"
    reference = "Chorin projection; e.g. Tanaka & Masunaga 2010, gamma = 0 of eq. 7"

    def rhs(self, inputs):
        return inputs.density / inputs.dt * inputs.divergence()
