"""The built-in models, registered through the same pluggy hook a plugin implements."""

from ..core.hookspecs import hookimpl
from .boundary.extrapolated import ExtrapolatedWallBoundary
from .boundary.mirror import MirrorBoundary
from .boundary.wall_dummy import WallDummyBoundary
from .collision.dynamic_stabilisation import DynamicStabilisation
from .collision.koshizuka import KoshizukaCollision
from .collision.none import NoCollision
from .divergence.mps import MPSDivergence
from .free_surface.combined import CombinedSurface
from .free_surface.pnd import NumberDensitySurface
from .free_surface.vector_f import VectorFSurface
from .gradient.cmps import CMPSGradient
from .gradient.corrected import CorrectedGradient
from .gradient.koshizuka import KoshizukaGradient
from .gradient.momentum_conserving import MomentumConservingGradient
from .gradient.quintic_pair import QuinticPairGradient
from .gradient.wendland_pair import WendlandPairGradient
from .kernel.koshizuka import KoshizukaKernel
from .kernel.nonsingular import NonsingularKernel
from .laplacian.higher_order import HigherOrderLaplacian
from .laplacian.koshizuka import KoshizukaLaplacian
from .linear_solver.amg_cg import AmgCG
from .linear_solver.cg import CG
from .linear_solver.direct import DirectSolver
from .motion.fixed import FixedMotion
from .motion.harmonic import HarmonicMotion
from .motion.roll import RollMotion
from .motion.tabulated import TabulatedMotion
from .projection.exact import ExactProjection
from .projection.laplacian import LaplacianProjection
from .shifting.fickian import FickianShifting
from .shifting.none import NoShifting
from .source.divergence import DivergenceSource
from .source.higher_order import ErrorCompensatingSource, HigherOrderSource
from .source.mixed import MixedSource
from .source.pnd import NumberDensitySource
from .surface_pressure.extrapolated import ExtrapolatedSurfacePressure
from .surface_pressure.zero import ZeroSurfacePressure

BUILTINS = (
    NonsingularKernel, KoshizukaKernel,
    MomentumConservingGradient, KoshizukaGradient, WendlandPairGradient, CMPSGradient,
    CorrectedGradient, QuinticPairGradient,
    KoshizukaLaplacian, HigherOrderLaplacian,
    MPSDivergence,
    MixedSource, NumberDensitySource, DivergenceSource, HigherOrderSource,
    ErrorCompensatingSource,
    VectorFSurface, NumberDensitySurface, CombinedSurface,
    ZeroSurfacePressure, ExtrapolatedSurfacePressure,
    WallDummyBoundary, ExtrapolatedWallBoundary, MirrorBoundary,
    KoshizukaCollision, NoCollision, DynamicStabilisation,
    AmgCG, CG, DirectSolver,
    FixedMotion, HarmonicMotion, RollMotion, TabulatedMotion,
    LaplacianProjection, ExactProjection,
    NoShifting, FickianShifting,
)

#: What a case gets for a family it does not name: the best set measured (docs/validation.md,
#: "Ranking the remedies"). Against the paper's (PAPER below): eq. 4's pair form with a quintic
#: weight at 2.8 l0, whose particle lattice does not shear out (still water at 0.0001 against
#: 0.0104 m/s with the Wendland pair); the number-density-then-vector surface test, a surface
#: particle staying surface on thresholds 10 % looser (fewer flags that turn back each step in
#: the violent stage); the exact projection, whose corrected velocity is divergence-free in the
#: gradient's own discretisation (no step-to-step pressure alternation), its Laplacian share
#: acting on the pressure's change only (a steady pressure is the exact projection's), with the
#: projection's own divergence as the whole source (eq. 7's density term pumped noise into
#: still water) and the free surface half a spacing beyond its particles; and the tank's walls
#: as mirror images of the fluid, so the water next to a wall slides along it (with
#: pressure-carrying wall particles eq. 4's pairs leaned along the wall and held it: the wall
#: pressure 13-15 % off linear theory at 4 mm, within 5 % with the images); the surface test's
#: doubtful band as soft rows, pulled to P = 0 by a share continuous in n*, so that no PPE row
#: changes by a whole condition in one step (the single-step strikes at the probes gone);
#: a plate's core (the carrying particles no fluid stands beside) extrapolated from its faces,
#: since as PPE unknowns the increment blend let it drift to 10-30 kPa; and below the free
#: surface the wall collision only within the fluid pairs' 0.5 l0, where the pressure has
#: failed, since a kick at 0.5-0.8 l0 takes out an approach the pressure already answers and
#: its rebound makes single-step strikes (docs/validation.md, "The plates' core drifts").
DEFAULTS = {
    "kernel": "nonsingular",
    "gradient": "quintic-pair",
    "laplacian": "koshizuka",
    "divergence": "mps",
    "source": "divergence",
    "free_surface": {"type": "combined", "band": "soft"},
    "surface_pressure": "extrapolated",
    "boundary": {"type": "mirror", "plate_core": "extrapolated"},
    "collision": {"type": "koshizuka", "wall_colliders": "surface-and-close"},
    "linear_solver": "amg-cg",
    "motion": "fixed",
    "projection": {"type": "exact", "blend": "increment"},
    "shifting": "none",
}

#: The paper's scheme, model by model (eq. 3 kernel, eq. 4 gradient, eq. 5-6 Laplacian, eq. 7
#: mixed source, eq. 8-9 surface test, the Laplacian PPE, walls dry by Koshizuka's number
#: density test): ``[scheme] preset = "paper"``.
PAPER = {
    "kernel": "nonsingular",
    "gradient": "momentum-conserving",
    "laplacian": "koshizuka",
    "divergence": "mps",
    "source": {"type": "mixed", "near_surface": "correct"},
    "free_surface": "vector-f",
    "surface_pressure": "zero",
    "boundary": {"type": "wall-dummy", "dry_test": "number-density", "pressure_layers": 1},
    "collision": "koshizuka",
    "linear_solver": "amg-cg",
    "motion": "fixed",
    "projection": "laplacian",
    "shifting": "none",
}

#: What ``[scheme] preset`` names: the models a case gets for the families it does not name.
PRESETS = {"default": DEFAULTS, "paper": PAPER}


def preset_entry(entry) -> dict:
    """A preset's entry for a family as a component table: a model's name, or a table with
    its ``type`` and the parameters in which the preset departs from the model's defaults."""
    return {"type": entry} if isinstance(entry, str) else dict(entry)


def preset_name(entry) -> str:
    """The model a preset's entry names."""
    return preset_entry(entry)["type"]


@hookimpl
def particleflow_components():
    return BUILTINS


@hookimpl
def particleflow_stages():
    from ..scheme.air.stage import TrappedAir

    return [TrappedAir]
