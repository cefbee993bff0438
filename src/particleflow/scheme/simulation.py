"""The simulation: the particle state, the chosen components and the pipeline that steps them."""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np
from threadpoolctl import threadpool_limits

from ..core.interfaces import Neighbourhood
from ..core.lattice import reference_number_density, surface_vector_norm
from ..core.neighbors import SkinLists
from ..core.pipeline import Pipeline
from ..core.state import ParticleState
from .settings import Settings
from .stages import mps_stages
from .threads import ThreadPolicy

#: how far beyond the shorter radius the search's inner lists reach, as a share of it: loops
#: at that radius keep taking them while no particle has moved more than half this reach
#: since the search (a collision moves a few particles; the next step's explicit stage sees
#: the correction's move too). At 4 mm in the violent stage the largest move was 0.03 l0,
#: 0.003 l0 at the median: 3 % of 2.1 l0 keeps every call on the inner lists there, at 6 %
#: more pairs in each; a larger move gets the whole lists (the same sums, more pairs)
INNER_MARGIN = 0.03


class Simulation:
    """Owns the algorithm's skeleton only: the physics lives in the components and the stages.

    ``components`` maps each family name to a component instance (see
    :data:`particleflow.core.interfaces.FAMILIES`).
    """

    def __init__(self, state: ParticleState, components: dict, settings: Settings,
                 probes=(), pipeline: Pipeline | None = None):
        self.state = state
        self.settings = settings
        self.components = dict(components)
        for family, component in self.components.items():
            setattr(self, family, component)
        self.probes = list(probes)
        self.pipeline = pipeline or Pipeline(mps_stages())
        self.neighbors = None
        #: the search's lists with the skin, reused while no particle has moved too far
        self.neighbor_lists = SkinLists(settings.neighbor_skin)
        #: the solid pairs the plates' faces hide (core/faces.py), None without plates
        self.hidden_neighbors = None
        self.solve_info = None
        #: the free-surface model's soft band this step (None: the flags alone)
        self.surface_share = None
        self.wall_share = None  # the boundary's soft waterline shares (surface stage)
        self.ppe_system = None  # the last PPE (matrix, rhs, solution, free rows) solved
        # the trapped air's part of the pressure by particle and its pockets (the trapped-air
        # stage), and the PPE's clamped part the correction applies when there is air
        self.air_pressure = None
        self.air_pockets = []
        self.corrected_pressure = None
        self.timings: dict[str, float] = {}
        self.probe_values: list[float] = []
        #: the compiled loops' thread count, adapted to the machine's load (scheme/threads.py)
        self.threads = ThreadPolicy()
        self._reference_constants()
        #: each particle's index in the case as built; fluid that left the domain and was
        #: removed (Health's ``on_escape = "remove"``) is listed in ``removed`` by that index
        self.original_index = np.arange(state.count)
        self.removed = np.zeros(0, dtype=np.int64)
        self.refresh_masks()

    def remove_particles(self, indices) -> None:
        """Take fluid particles out of the simulation for good (spray that left the tank).

        Every per-particle array shrinks; the masks, the PPE's row map and (at the next step)
        the neighbour lists are rebuilt, and the linear solver rebuilds its hierarchy for the
        new size. Only fluid may go: walls define the tank."""
        indices = np.unique(np.asarray(indices, dtype=np.int64))
        if indices.size == 0:
            return
        if indices[0] < 0 or indices[-1] >= self.state.count or not self.fluid[indices].all():
            raise ValueError("only existing fluid particles can be removed")
        keep = np.ones(self.state.count, dtype=np.bool_)
        keep[indices] = False
        self.removed = np.sort(np.concatenate([self.removed, self.original_index[indices]]))
        self.original_index = self.original_index[keep]
        self.state.keep(keep)
        self.neighbors = None
        self.neighbor_lists.forget()
        self.ppe_system = None  # its rows were the particles before the removal
        self.refresh_masks()

    def find_neighbors(self) -> None:
        """This step's neighbour lists, less the pairs that reach through a plate."""
        from ..core.faces import split_by_faces

        state = self.state
        # the shorter radii's lists come with the search (Neighbors.within): 2.1 l0 loops
        # then skip no pairs of the 2.8 l0 lists, up to a move of INNER_MARGIN / 2 of the
        # radius after the search (a collision's, and until the next search the explicit
        # stage's)
        radius = self.settings.search_radius
        shorter = {r for r in self.settings.radii.values() if r < radius}
        neighbors = self.neighbor_lists.find(state.position, radius,
                                             min(shorter.pop() * (1.0 + INNER_MARGIN), radius)
                                             if len(shorter) == 1 else 0.0)
        normal = self.plate_normal(state.time + self.settings.dt) if state.face.any() else None
        self.neighbors, self.hidden_neighbors = split_by_faces(
            neighbors, state.position, state.kind, state.face, state.face_offset, normal)

    def plate_normal(self, time: float) -> np.ndarray:
        """The plates' upward normal at ``time``: the tank's y axis, turned with the tank."""
        axes = np.zeros((2, self.state.dimensions))
        axes[1, 1] = 1.0
        moved, _ = self.motion.rigid_transform(time, axes)
        return moved[1] - moved[0]

    def _reference_constants(self) -> None:
        s, dim = self.settings, self.settings.dimensions
        self.n0 = {use: reference_number_density(self.kernel, dim, s.spacing, radius)
                   for use, radius in s.radii.items()}
        # eq. 4's own n0: a gradient may weigh pairs with a function other than the kernel
        self.n0["pressure_gradient"] = self.gradient.reference_density(
            self.kernel, dim, s.spacing, s.radii["gradient"])
        self.lam = self.laplacian.reference_lambda(self.kernel, dim, s.spacing,
                                                   s.radii["laplacian"])
        self.surface_vector_norm = surface_vector_norm(self.kernel, dim, s.spacing,
                                                       s.radii["number_density"])

    #: which radius and reference density each operator use takes: the gradient's own n0
    #: (its pair weight may differ from the kernel), the divergence the kernel's at the same re
    _OPERATOR_USES = {"gradient": ("gradient", "pressure_gradient"),
                      "divergence": ("gradient", "gradient"),
                      "laplacian": ("laplacian", "laplacian")}

    def neighbourhood(self, use: str) -> Neighbourhood:
        """The bundle an operator sums over for ``use`` ("gradient", "divergence" or
        "laplacian"), at the current positions and neighbour lists."""
        radius, density = self._OPERATOR_USES[use]
        # the lists cut to the use's radius where the positions are the search's (bit-equal
        # sums, fewer pairs: core/neighbors.py, Neighbors.within)
        re = self.settings.radii[radius]
        lists = (None if self.neighbors is None  # before the first search
                 else self.neighbors.within(re, self.state.position))
        return Neighbourhood(self.state.position, lists, re,
                             self.n0[density], self.kernel,
                             self.lam if use == "laplacian" else float("nan"),
                             None if use == "laplacian" else self.state.renormalisation)

    def refresh_masks(self) -> None:
        """Masks that depend only on the particle kinds (call after changing the kinds)."""
        kind = self.state.kind
        self.fluid = self.state.is_fluid
        self.carries = np.asarray(self.boundary.carriers(self.state), dtype=np.bool_)
        self.all_particles = np.ones(kind.size, dtype=np.bool_)
        # the PPE has one row per pressure-carrying particle, in particle order, every step
        self.pressure_particles = np.flatnonzero(self.carries)
        self.pressure_row = np.full(kind.size, -1, dtype=np.int64)
        self.pressure_row[self.pressure_particles] = np.arange(self.pressure_particles.size)
        # wall particles that take the free surface's pressure (set by the surface stage)
        self.waterline = np.zeros(kind.size, dtype=np.bool_)

    def read_probes(self) -> list[float]:
        self.probe_values = [probe.read(self) for probe in self.probes]
        return self.probe_values

    def step(self) -> dict[str, float]:
        """Advance one time step; returns the seconds spent per stage and sub-stage."""
        self.timings = {}
        self.threads.before_step()
        begin = time.perf_counter()
        seconds = self.pipeline.run(self)
        self.state.time += self.settings.dt
        self.state.step += 1
        start = time.perf_counter()
        self.read_probes()
        end = time.perf_counter()
        seconds["probes"] = end - start
        seconds.update(self.timings)
        self.threads.after_step(self.state.step, end - begin)
        return seconds

    @property
    def steps_total(self) -> int:
        return int(round(self.settings.end_time / self.settings.dt))

    @property
    def finished(self) -> bool:
        return self.state.step >= self.steps_total


@contextmanager
def single_threaded_blas():
    """BLAS threads spinning next to numba's slow the loops down 3-100x on 2 cores; pyamg's
    hierarchy build (the coarsest level's pseudo-inverse) is the step's only BLAS user, and one
    thread is as fast for its small dense problem. The limit holds only for the BLAS libraries
    loaded when it is entered; no result depends on it, as the solvers' dot products do not go
    through BLAS (core/reductions.py)."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield
