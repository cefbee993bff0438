"""The built-in models, registered through the same pluggy hook a plugin implements."""

from ..core.hookspecs import hookimpl
from .boundary.wall_dummy import WallDummyBoundary
from .collision.koshizuka import KoshizukaCollision
from .collision.none import NoCollision
from .divergence.mps import MPSDivergence
from .free_surface.combined import CombinedSurface
from .free_surface.pnd import NumberDensitySurface
from .free_surface.vector_f import VectorFSurface
from .gradient.koshizuka import KoshizukaGradient
from .gradient.momentum_conserving import MomentumConservingGradient
from .gradient.wendland_pair import WendlandPairGradient
from .kernel.koshizuka import KoshizukaKernel
from .kernel.nonsingular import NonsingularKernel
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
from .source.divergence import DivergenceSource
from .source.mixed import MixedSource
from .source.pnd import NumberDensitySource

BUILTINS = (
    NonsingularKernel, KoshizukaKernel,
    MomentumConservingGradient, KoshizukaGradient, WendlandPairGradient,
    KoshizukaLaplacian,
    MPSDivergence,
    MixedSource, NumberDensitySource, DivergenceSource,
    VectorFSurface, NumberDensitySurface, CombinedSurface,
    WallDummyBoundary,
    KoshizukaCollision, NoCollision,
    AmgCG, CG, DirectSolver,
    FixedMotion, HarmonicMotion, RollMotion, TabulatedMotion,
    LaplacianProjection, ExactProjection,
)

#: What a case gets for a family it does not name.
DEFAULTS = {
    "kernel": "nonsingular",
    "gradient": "momentum-conserving",
    "laplacian": "koshizuka",
    "divergence": "mps",
    "source": "mixed",
    "free_surface": "vector-f",
    "boundary": "wall-dummy",
    "collision": "koshizuka",
    "linear_solver": "amg-cg",
    "motion": "fixed",
    "projection": "laplacian",
}


@hookimpl
def particleflow_components():
    return BUILTINS
