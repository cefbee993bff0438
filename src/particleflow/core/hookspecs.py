"""The one way in for plugins: pluggy hooks of the project ``particleflow``.

A plugin is a module (found through the entry-point group ``particleflow``) that implements::

    from particleflow.core.hookspecs import hookimpl

    @hookimpl
    def particleflow_components():
        return [MyKernel, MyGradient]

The built-in models register through this very hook (``particleflow.models``).
"""

import pluggy

PROJECT = "particleflow"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def particleflow_components():
    """Return an iterable of Component subclasses, each with its ``family`` and ``name``."""
