"""The process-wide registry: the built-in models plus every installed plugin.

It lives above core so that core imports nothing of the layers built on it: the built-ins
(``particleflow.models``) register through the same hook a plugin implements.
"""

from __future__ import annotations

from functools import lru_cache

from .core.registry import Registry


@lru_cache(maxsize=1)
def default_registry() -> Registry:
    from . import __version__, models, probes

    return Registry(builtins=[models, probes],
                    builtin_distribution=f"particleflow {__version__}")
