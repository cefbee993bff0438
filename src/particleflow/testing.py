"""Helpers for testing components against their family's contract: the registry's names,
models built with their example parameters, and regular or perturbed lattices.

Used by the project's tests and tools (tools/operator_error_scan.py), and open to a plugin
author who wants to test a model the same way.
"""

from __future__ import annotations

import numpy as np

from .core.interfaces import Neighbourhood
from .core.lattice import laplacian_lambda, reference_number_density
from .core.neighbors import find_neighbors
from .registry import default_registry

REGISTRY = default_registry()

#: a dam break small enough for a test or a fuzzing input (a water column of 0.146 m x 0.292 m
#: at l0 = a/10, about 1,000 particles), with a front and a corner-pressure probe
TINY_DAM_BREAK = """
[case]
name = "tiny_dam_break"
spacing = 0.0146
[time]
dt = 5.0e-4
end = 0.5
[geometry.tank]
width = 0.584
height = 0.438
[[geometry.blocks]]
origin = [0.0, 0.0]
size = [0.146, 0.292]
[[probes]]
type = "extent"
name = "front"
axis = 0
[[probes]]
type = "pressure"
name = "corner"
position = [0.0, 0.0146]
[output]
every = 0.05
progress_every = 0.0
"""


def registered(family: str) -> list[str]:
    """Every name of a family: built-ins and installed plugins, so a plugin is tested by being
    installed."""
    return REGISTRY.names(family)


def component(family: str, name: str, **params):
    """A registered model; with no parameters given, its ``example`` (if it has one)."""
    if not params:
        params = dict(REGISTRY.get(family, name).example)
    return REGISTRY.create(family, {"type": name, **params})


def lattice(count: int, spacing: float, perturbation: float = 0.0, seed: int = 0) -> np.ndarray:
    """A count x count square lattice with each point moved by up to ``perturbation`` l0."""
    index = np.stack(np.meshgrid(np.arange(count), np.arange(count), indexing="ij"), -1)
    points = index.reshape(-1, 2).astype(np.float64) * spacing
    rng = np.random.default_rng(seed)
    return points + perturbation * spacing * rng.uniform(-1.0, 1.0, points.shape)


def interior(points: np.ndarray, spacing: float, reach: float) -> np.ndarray:
    """Points whose neighbourhood of radius ``reach`` lies inside the lattice."""
    low, high = points.min(axis=0), points.max(axis=0)
    margin = reach + spacing
    return np.all((points > low + margin) & (points < high - margin), axis=1)


def neighbourhood(points: np.ndarray, spacing: float, re: float, kernel, operator=None,
                  neighbors=None) -> Neighbourhood:
    """The bundle an operator sums over on ``points`` (a lattice of ``spacing``): n0 and lambda
    the ``operator``'s own (:meth:`~particleflow.core.interfaces.Gradient.reference_density`,
    :meth:`~particleflow.core.interfaces.Laplacian.reference_lambda`) where it has them, else
    the kernel's."""
    dim = points.shape[1]
    if hasattr(operator, "reference_density"):
        n0 = operator.reference_density(kernel, dim, spacing, re)
    else:
        n0 = reference_number_density(kernel, dim, spacing, re)
    if hasattr(operator, "reference_lambda"):
        lam = operator.reference_lambda(kernel, dim, spacing, re)
    else:
        lam = laplacian_lambda(kernel, dim, spacing, re)
    if neighbors is None:
        neighbors = find_neighbors(points, re)
    return Neighbourhood(points, neighbors, re, n0, kernel, lam)


__all__ = ["REGISTRY", "TINY_DAM_BREAK", "registered", "component", "lattice", "interior",
           "find_neighbors", "neighbourhood"]
