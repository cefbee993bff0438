"""The built-in probe types, registered through the hook a plugin's probes use too."""

from ..core.hookspecs import hookimpl
from .axis import CentroidProbe, ExtentProbe
from .elevation import ElevationProbe
from .pressure import PressureProbe
from .runup import RunUpProbe

BUILTINS = (PressureProbe, ElevationProbe, RunUpProbe, ExtentProbe, CentroidProbe)


@hookimpl
def particleflow_probes():
    return list(BUILTINS)
