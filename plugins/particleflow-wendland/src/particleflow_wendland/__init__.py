"""Smooth compact kernels for particleflow, registered through the ``particleflow`` hook.

Both are written in MPS form: w(r, re) with support re, w(0) = 1 scaled, zero at and beyond re.
"""

import numba as nb

from particleflow.core.hookspecs import hookimpl
from particleflow.core.interfaces import Kernel


@nb.njit(cache=True, inline="always")
def wendland_weight(r, re):
    """Wendland C2: (1 - q)^4 (1 + 4 q), q = r / re < 1 (Wendland 1995)."""
    if r >= re:
        return 0.0
    q = r / re
    return (1.0 - q) ** 4 * (1.0 + 4.0 * q)


@nb.njit(cache=True, inline="always")
def wendland_derivative(r, re):
    """dw/dr = -20 q (1 - q)^3 / re."""
    if r >= re:
        return 0.0
    q = r / re
    return -20.0 * q * (1.0 - q) ** 3 / re


@nb.njit(cache=True, inline="always")
def wendland_second_derivative(r, re):
    """d2w/dr2 = -20 (1 - q)^2 (1 - 4 q) / re^2."""
    if r >= re:
        return 0.0
    q = r / re
    return -20.0 * (1.0 - q) ** 2 * (1.0 - 4.0 * q) / (re * re)


@nb.njit(cache=True, inline="always")
def quintic_spline_weight(r, re):
    """Quintic spline of Morris et al. 1997 with support re (s = 3 r / re), scaled so w(0) = 1."""
    if r >= re:
        return 0.0
    s = 3.0 * r / re
    value = (3.0 - s) ** 5
    if s < 2.0:
        value -= 6.0 * (2.0 - s) ** 5
    if s < 1.0:
        value += 15.0 * (1.0 - s) ** 5
    return value / 66.0


@nb.njit(cache=True, inline="always")
def quintic_spline_derivative(r, re):
    """dw/dr of the quintic spline (ds/dr = 3 / re)."""
    if r >= re:
        return 0.0
    s = 3.0 * r / re
    value = -5.0 * (3.0 - s) ** 4
    if s < 2.0:
        value += 30.0 * (2.0 - s) ** 4
    if s < 1.0:
        value -= 75.0 * (1.0 - s) ** 4
    return value / 66.0 * 3.0 / re


@nb.njit(cache=True, inline="always")
def quintic_spline_second_derivative(r, re):
    """d2w/dr2 of the quintic spline."""
    if r >= re:
        return 0.0
    s = 3.0 * r / re
    value = 20.0 * (3.0 - s) ** 3
    if s < 2.0:
        value -= 120.0 * (2.0 - s) ** 3
    if s < 1.0:
        value += 300.0 * (1.0 - s) ** 3
    return value / 66.0 * 9.0 / (re * re)


class WendlandKernel(Kernel):
    name = "wendland"
    reference = "Wendland, Adv. Comput. Math. 4 (1995) 389-396"
    weight = wendland_weight
    derivative = wendland_derivative
    second_derivative = wendland_second_derivative


class QuinticSplineKernel(Kernel):
    name = "quintic-spline"
    reference = "Morris, Fox & Zhu, J. Comput. Phys. 136 (1997) 214-226"
    weight = quintic_spline_weight
    derivative = quintic_spline_derivative
    second_derivative = quintic_spline_second_derivative


@hookimpl
def particleflow_components():
    return [WendlandKernel, QuinticSplineKernel]


@hookimpl
def particleflow_probes():
    from .energy import KineticEnergyProbe

    return [KineticEnergyProbe]


@hookimpl
def particleflow_stages():
    from .settling import SettlingDamping

    return [SettlingDamping]
