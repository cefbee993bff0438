"""No collision model (for ablations)."""

from ...core.interfaces import Collision


class NoCollision(Collision):
    name = "none"
    reference = "-"

    def apply(self, inputs):
        return None
