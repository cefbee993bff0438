"""particleflow: a framework for particle methods built from named, swappable parts.

The first method is MPS (Moving Particle Semi-implicit). Layers, lowest first:
``core`` (interfaces, state, neighbour search, registry, pipeline), ``models`` (built-in
components), ``cases`` (geometry, motion helpers, probes), ``solver`` (the MPS scheme and the
simulation that runs it), ``io`` (case files in, run folders out) and ``cli``.
"""

__version__ = "0.1.0"
