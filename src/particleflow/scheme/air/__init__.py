"""Air trapped in the water: pockets of gas that the liquid closes off from the open air, each
held at the pressure its adiabatic compression gives (the ``trapped-air`` stage).

- ``grid``: the compiled loops: every particle's occupancy summed on a grid of cells, the
  void where it falls below one half, the void's connected regions, and the nearest pocket of
  a particle or a cell;
- ``pockets``: which regions are pockets, their volumes, and their gas followed from step to
  step (born at the open air's pressure, then p V^gamma kept; splits and merges);
- ``stage``: the stage that leaves each particle's share of its pocket's pressure for the
  pressure stage (docs/theory.md, "Trapped air").
"""
