"""A tank at rest."""

import numpy as np

from ...core.interfaces import Motion


class FixedMotion(Motion):
    name = "fixed"
    reference = "-"

    def rigid_transform(self, t, points):
        return points.copy(), np.zeros_like(points)
