"""Harmonic translation x = -A cos(omega t) (paper eq. 10)."""

import numpy as np

from ...core.interfaces import Motion
from ...core.params import Param


class HarmonicMotion(Motion):
    """Displacement -A cos(omega t) along ``direction``: the tank starts at rest at -A.

    Positions are given relative to the t = 0 placement, so the displacement used is
    A (1 - cos(omega t)) and the velocity A omega sin(omega t).
    """

    name = "harmonic"
    reference = "paper eq. 10"
    params = {
        "amplitude": Param(0.02, "A", low=0.0, unit="m"),
        "omega": Param(5.39, "angular frequency", low=0.0, low_open=True, unit="rad/s"),
        # two components: cases are 2-D (a longer vector was normalised over all its components
        # and then cut to two, silently shrinking the amplitude)
        "direction": Param([1.0, 0.0], "vector along the motion (normalised)", kind=list,
                           length=2),
    }

    def setup(self):
        direction = np.asarray(self.direction, dtype=np.float64)
        norm = np.linalg.norm(direction)
        if norm == 0:
            from ...core.errors import CaseError

            raise CaseError("motion.direction", "must not be the zero vector")
        self._unit = direction / norm

    def rigid_transform(self, t, points):
        shift = self.amplitude * (1.0 - np.cos(self.omega * t))
        speed = self.amplitude * self.omega * np.sin(self.omega * t)
        unit = self._unit[: points.shape[1]]
        return points + shift * unit, np.broadcast_to(speed * unit, points.shape).copy()
