"""Harmonic roll: rotation about a fixed point, theta(t) = -Theta cos(omega t)."""

import numpy as np

from ...core.errors import CaseError
from ...core.interfaces import Motion
from ...core.params import Param


class RollMotion(Motion):
    """Rotation by theta(t) = Theta (1 - cos(omega t)) about ``centre`` (counter-clockwise
    positive), i.e. -Theta cos(omega t) relative to the placement at t = 0, like ``harmonic``:
    the tank starts at rest. Velocities are theta'(t) e_z x (x - centre), exactly rigid.
    """

    name = "roll"
    reference = "rotational (pitch/roll) excitation of sloshing tanks, e.g. Faltinsen & Timokha 2009"
    params = {
        "amplitude": Param(0.05, "Theta", low=0.0, high=np.pi / 2, unit="rad"),
        "omega": Param(5.39, "angular frequency", low=0.0, low_open=True, unit="rad/s"),
        "centre": Param([0.4, 0.25], "rotation centre in the tank frame at t = 0", kind=list,
                        length=2, unit="m"),
    }

    def setup(self):
        self._centre = np.asarray(self.centre, dtype=np.float64)

    def angle(self, t):
        return self.amplitude * (1.0 - np.cos(self.omega * t))

    def rigid_transform(self, t, points):
        if points.shape[1] != 2:
            raise CaseError("motion.type", "roll is a rotation in the plane: 2-D cases only")
        theta = self.angle(t)
        rate = self.amplitude * self.omega * np.sin(self.omega * t)
        c, s = np.cos(theta), np.sin(theta)
        arm = points - self._centre
        turned = np.column_stack([c * arm[:, 0] - s * arm[:, 1], s * arm[:, 0] + c * arm[:, 1]])
        velocity = rate * np.column_stack([-turned[:, 1], turned[:, 0]])
        return self._centre + turned, velocity
