"""particleflow: a framework for particle methods built from named, swappable parts.

The first method is MPS (Moving Particle Semi-implicit). Layers, lowest first:
``core`` (interfaces, state, neighbour search, registry, pipeline), ``models`` (built-in
components), ``geometry`` (tank, baffles and fluid as particles), ``probes`` (the probe types),
``scheme`` (the MPS time step and the simulation that runs it), ``io`` (case files in, run
folders out), ``analysis`` and ``study`` above them, and ``cli`` and ``api`` on top.
"""

__version__ = "0.1.0"

#: the Python API (particleflow/api.py, docs/api.md), imported on first use so that
#: ``import particleflow`` stays light for the command line
API = ("Case", "load_case", "case_from_dict", "with_overrides", "build_simulation", "advance",
       "run", "read_probes", "read_snapshots", "read_manifest")
__all__ = ["__version__", *API]


def __getattr__(name):
    if name in API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'particleflow' has no attribute {name!r}")
