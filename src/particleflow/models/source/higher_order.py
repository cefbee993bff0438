"""The higher-order source of Khayyer & Gotoh (2009): the time derivative of the number density
taken exactly from the kernel's slope, instead of differenced from n* - n0; and their
error-compensating source (2011), which adds terms that grow with the density error."""

import numpy as np

from ...core.interfaces import Source
from ...core.params import Param
from .weight import RELAXATION_TIME, density_weight

GAMMA = Param(0.0, "weight of eq. 7's number-density term mixed in (0: the source alone)",
              low=0.0, high=1.0)


def density_term(inputs):
    """rho/dt^2 (n* - n0)/n0: eq. 7's number-density part, before its sign and weight."""
    return inputs.density / inputs.dt**2 * (inputs.number_density - inputs.n0) / inputs.n0


class HigherOrderSource(Source):
    """-rho/(n0 dt) Dn*/Dt, Dn/Dt = sum_j dw/dr (u_j - u_i) . r_ij / r_ij (Khayyer & Gotoh 2009,
    HS; with w = re/r - 1 it is their sum of re/r^3 (x_ij u_ij + y_ij v_ij)); with ``gamma``,
    (1 - gamma) HS - gamma rho/dt^2 (n* - n0)/n0, eq. 7's mixing with HS in place of div u*.

    It is the continuity equation (1/n) Dn/Dt = -div u written with the number density's own
    derivative, so it sees every particle's motion the way n does; alone it carries no
    restoring term for n already away from n0."""

    name = "higher-order"
    reference = "Khayyer & Gotoh, Coastal Eng. 56 (2009) 419-440 (HS)"
    params = {"gamma": GAMMA, "relaxation_time": RELAXATION_TIME}

    def weight(self, dt: float) -> float:
        """The gamma of the density term mixed in, for a step of ``dt``."""
        return density_weight(self.gamma, self.relaxation_time, dt)

    def compensation(self, inputs, number_density_rate, higher_order):
        """What is added to HS (nothing here)."""
        return 0.0

    def rhs(self, inputs):
        number_density_rate = inputs.number_density_rate()
        higher_order = -inputs.density / (inputs.n0 * inputs.dt) * number_density_rate
        compensated = higher_order + self.compensation(inputs, number_density_rate, higher_order)
        gamma = self.weight(inputs.dt)
        return (1.0 - gamma) * compensated - gamma * density_term(inputs)


class ErrorCompensatingSource(HigherOrderSource):
    """HS + |alpha| HS - |beta| rho/dt^2 (n* - n0)/n0, alpha = (n* - n0)/n0,
    beta = dt/n0 Dn*/Dt (Khayyer & Gotoh 2011, ECS): the instantaneous density error weighs a
    second HS term, the rate of change weighs a density term, each with the sign of its parent,
    so they act only while n drifts or changes and vanish for a fluid at n0 and at rest.

    Khayyer & Gotoh take alpha and beta at the previous step k; here they are taken at the
    predicted state (n*, Dn*/Dt) that the rest of the source uses, which the solver has without
    keeping an extra field."""

    name = "error-compensating"
    reference = "Khayyer & Gotoh, J. Comput. Phys. 230 (2011) 3093-3118 (ECS)"

    def compensation(self, inputs, number_density_rate, higher_order):
        error = (inputs.number_density - inputs.n0) / inputs.n0
        change = inputs.dt / inputs.n0 * number_density_rate
        return np.abs(error) * higher_order - np.abs(change) * density_term(inputs)
