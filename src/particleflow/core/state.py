"""The particle state: a struct of arrays, one row per particle."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Particle kinds. Fluid particles move by the equations; wall particles carry pressure and
#: move with the tank; dummy particles only fill the number density behind the walls.
FLUID, WALL, DUMMY = 0, 1, 2
KIND_NAMES = {FLUID: "fluid", WALL: "wall", DUMMY: "dummy"}


@dataclass
class ParticleState:
    """Positions and fields of all particles (SI units).

    ``reference_position`` is where each particle sat at t = 0; wall and dummy particles are
    placed by the motion model relative to it.
    """

    position: np.ndarray
    velocity: np.ndarray
    kind: np.ndarray
    pressure: np.ndarray = field(default=None)
    number_density: np.ndarray = field(default=None)
    surface: np.ndarray = field(default=None)
    reference_position: np.ndarray = field(default=None)
    #: a renormalising gradient's per-particle correction, relaxed from step to step
    #: (models/gradient/renormalisation.py); zero: no correction
    renormalisation: np.ndarray = field(default=None)
    #: the side of a plate a solid particle belongs to (+1 top, -1 bottom, 0 none) and its
    #: height above the plate's mid-plane (m, tank frame); core/faces.py
    face: np.ndarray = field(default=None)
    face_offset: np.ndarray = field(default=None)
    #: the PPE's solution before negative pressures were clamped (Pa): the next solve's warm
    #: start (from the clamped field CG took three iterations more in 26; docs/performance.md)
    ppe_pressure: np.ndarray = field(default=None)
    time: float = 0.0
    step: int = 0

    def __post_init__(self):
        self.position = np.ascontiguousarray(self.position, dtype=np.float64)
        n, dim = self.position.shape
        self.velocity = np.ascontiguousarray(self.velocity, dtype=np.float64).reshape(n, dim)
        self.kind = np.ascontiguousarray(self.kind, dtype=np.int8)
        if self.kind.shape != (n,):
            raise ValueError(f"kind must have shape ({n},), got {self.kind.shape}")
        if self.pressure is None:
            self.pressure = np.zeros(n)
        if self.number_density is None:
            self.number_density = np.zeros(n)
        if self.surface is None:
            self.surface = np.zeros(n, dtype=np.bool_)
        if self.reference_position is None:
            self.reference_position = self.position.copy()
        if self.renormalisation is None:
            self.renormalisation = np.zeros((n, dim * dim + 1))
        self.face = (np.zeros(n, dtype=np.int8) if self.face is None
                     else np.ascontiguousarray(self.face, dtype=np.int8))
        self.face_offset = (np.zeros(n) if self.face_offset is None
                            else np.ascontiguousarray(self.face_offset, dtype=np.float64))
        if self.ppe_pressure is None:
            self.ppe_pressure = self.pressure.copy()

    @property
    def count(self) -> int:
        return self.position.shape[0]

    @property
    def dimensions(self) -> int:
        return self.position.shape[1]

    @property
    def is_fluid(self) -> np.ndarray:
        return self.kind == FLUID

    @property
    def is_boundary(self) -> np.ndarray:
        """Wall and dummy particles: the ones that move with the tank."""
        return self.kind != FLUID

    def keep(self, mask: np.ndarray) -> None:
        """Keep only the particles where ``mask`` holds (every per-particle array, in order)."""
        for name in PER_PARTICLE:
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[mask]))


#: the per-particle arrays of a state (what :meth:`ParticleState.keep` slices)
PER_PARTICLE = ("position", "velocity", "kind", "pressure", "number_density", "surface",
                "reference_position", "renormalisation", "face", "face_offset", "ppe_pressure")
