"""The one way in for plugins: pluggy hooks of the project ``particleflow``.

A plugin is a module (found through the entry-point group ``particleflow``) that implements::

    from particleflow.core.hookspecs import hookimpl

    @hookimpl
    def particleflow_components():
        return [MyKernel, MyGradient]

The built-in models register through this very hook (``particleflow.models``). A plugin may
also add stages of the time step (``particleflow_stages``), which a case file then inserts or
swaps by name, as it chooses a component.
"""

import pluggy

PROJECT = "particleflow"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def particleflow_components():
    """Return an iterable of Component subclasses, each with its ``family`` and ``name``."""


@hookspec
def particleflow_probes():
    """Return an iterable of :class:`particleflow.core.probe.Probe` subclasses, each with its
    ``probe_type`` (the case file's ``[[probes]] type``)."""


@hookspec
def particleflow_stages():
    """Return an iterable of :class:`particleflow.core.pipeline.PluginStage` subclasses: stages
    of the time step a case file places by name (``[[stages]]``, docs/case-files.md)."""
