"""The weight of eq. 7's number-density term: a fixed gamma, or one set by a relaxation time.

Eq. 7's density term, gamma rho/dt^2 (n* - n0)/n0, takes out about the fraction gamma of the
density error n* - n0 in each step, so with gamma fixed the error relaxes in a time dt/gamma:
halving dt makes the term twice as stiff. Measured at 8 mm in still water: with gamma = 0.01
the mean speed after 0.5 s is 0.0004 m/s at dt = 2e-4 s and 0.033 m/s at dt = 1e-4 s
(docs/validation.md). Given a relaxation time tau instead, gamma = dt/tau: the same fraction of
the error per second at any dt, and a run that converges as dt shrinks.
"""

from ...core.params import Param

RELAXATION_TIME = Param(0.0, "if > 0, the time in which the density term takes out the density "
                        "error: gamma = dt / relaxation_time (at most 1), the same at any dt; "
                        "0: gamma as given", low=0.0, unit="s")


def density_weight(gamma: float, relaxation_time: float, dt: float) -> float:
    """The gamma of eq. 7 for a step of ``dt`` seconds."""
    if relaxation_time > 0.0:
        return min(dt / relaxation_time, 1.0)
    return gamma
