"""Small case files shared by the tests (coarse and short, so the suite stays fast)."""

from pathlib import Path

import numpy as np

from particleflow import testing

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: the dam break of 0.146 m x 0.292 m at l0 = a/10 (particleflow.testing's, shared with tools/)
TINY_DAM_BREAK = testing.TINY_DAM_BREAK

#: the paper's tank at 20 mm (3 wall/dummy layers, roof), still: for geometry tests
COARSE_TANK = """
[case]
name = "coarse_tank"
spacing = 0.02
[time]
dt = 1.0e-3
end = 0.5
[geometry.tank]
width = 0.8
height = 0.5
fill_depth = 0.24
roof = true
[output]
every = 0.05
progress_every = 0.0
"""


def lattice_disorder(points, site, spacing):
    """Mean distance, in l0, of the points from the nearest site of the lattice through site."""
    offset = (points - site) / spacing
    return float(np.abs(offset - np.round(offset)).mean())
