"""The mixed source term (Tanaka & Masunaga 2010, as written by Lee et al. 2011; paper eq. 7)."""

from ...core.interfaces import Source
from ...core.params import Param


class MixedSource(Source):
    """(1 - gamma) rho/dt div(u*) - gamma rho/dt^2 (n* - n0)/n0  (eq. 7).

    The paper gives no gamma; MLParticle-SJTU papers use 0.01-0.05. Default 0.01: mostly the
    smooth divergence term, with a small density term that stops the drift of n away from n0.
    """

    name = "mixed"
    reference = "Tanaka & Masunaga 2010; Lee et al., Comput. Methods Appl. Mech. Eng. 200 (2011); eq. 7"
    params = {"gamma": Param(0.01, "weight of the number-density term", low=0.0, high=1.0)}

    def rhs(self, inputs):
        divergence_part = inputs.density / inputs.dt * inputs.divergence()
        density_part = (inputs.density / inputs.dt**2
                        * (inputs.number_density - inputs.n0) / inputs.n0)
        return (1.0 - self.gamma) * divergence_part - self.gamma * density_part
