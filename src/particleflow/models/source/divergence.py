"""The velocity-divergence source term (projection method)."""

from ...core.interfaces import Source


class DivergenceSource(Source):
    """rho/dt div(u*): smooth pressures, but n drifts from n0 over long runs."""

    name = "divergence"
    reference = "Chorin projection; e.g. Tanaka & Masunaga 2010, gamma = 0 of eq. 7"

    def rhs(self, inputs):
        return inputs.density / inputs.dt * inputs.divergence()
