"""The mixed source term (Tanaka & Masunaga 2010, as written by Lee et al. 2011; paper eq. 7)."""

import numpy as np

from ...core.interfaces import Source
from ...core.params import Param
from .weight import RELAXATION_TIME, density_weight


class MixedSource(Source):
    """(1 - gamma) rho/dt div(u*) - gamma rho/dt^2 (n* - n0)/n0  (eq. 7).

    The paper gives no gamma; MLParticle-SJTU papers use 0.01-0.05. Default 0.01: mostly the
    smooth divergence term, with a small density term that stops the drift of n away from n0.
    ``near_surface = "skip"`` (the default; the paper preset has ``"correct"``) leaves the
    density term out for the particles whose kernel holds a free-surface particle: their n* is
    short of n0 by the fluid missing above them, not by expansion. With ``relaxation_time``
    tau > 0, gamma = dt/tau, so the density term is as stiff at any dt (models/source/weight.py).
    """

    name = "mixed"
    reference = "Tanaka & Masunaga 2010; Lee et al., Comput. Methods Appl. Mech. Eng. 200 (2011); eq. 7"
    params = {"gamma": Param(0.01, "weight of the number-density term", low=0.0, high=1.0),
              "density_error": Param("two-sided", "which n* - n0 the density term corrects: "
                                     "both signs, or compression only (n* > n0)", kind=str,
                                     choices=("two-sided", "compression")),
              "near_surface": Param("skip", "the density term where the kernel is cut by the "
                                    "free surface: correct (eq. 7 everywhere) or skip", kind=str,
                                    choices=("correct", "skip")),
              "relaxation_time": RELAXATION_TIME}

    def weight(self, dt: float) -> float:
        """Eq. 7's gamma for a step of ``dt``."""
        return density_weight(self.gamma, self.relaxation_time, dt)

    def rhs(self, inputs):
        divergence_part = inputs.density / inputs.dt * inputs.divergence()
        gamma = self.weight(inputs.dt)
        if gamma == 0.0:
            return divergence_part  # no density term: spare the truncated-kernel mask
        error = inputs.number_density - inputs.n0
        if self.density_error == "compression":
            error = np.maximum(error, 0.0)
        if self.near_surface == "skip":
            # next to the surface n* < n0 because fluid is missing from the kernel, not because
            # the fluid expanded: eq. 7 would pull those rows down by rho g l0 (docs/theory.md)
            error = np.where(inputs.truncated(), 0.0, error)
        density_part = inputs.density / inputs.dt**2 * error / inputs.n0
        return (1.0 - gamma) * divergence_part - gamma * density_part
