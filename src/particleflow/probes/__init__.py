"""The built-in probe types, registered through the hook a plugin's probes use too."""

from ..core.hookspecs import hookimpl
from .air_pocket import AirPocketProbe
from .axis import CentroidProbe, ExtentProbe, MomentumProbe
from .elevation import ElevationProbe
from .force import WallForceProbe
from .pressure import PressureProbe
from .runup import RunUpProbe

BUILTINS = (PressureProbe, WallForceProbe, ElevationProbe, RunUpProbe, ExtentProbe, CentroidProbe,
            MomentumProbe, AirPocketProbe)


@hookimpl
def particleflow_probes():
    return list(BUILTINS)
