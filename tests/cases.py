"""Small case files shared by the tests (coarse and short, so the suite stays fast)."""

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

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
