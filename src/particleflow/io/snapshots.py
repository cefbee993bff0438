"""Particle snapshots as a VTU time series (meshio) with a ParaView .pvd index."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import meshio
import numpy as np

from .atomic import temporary_sibling, write_atomic

FIELDS = ("velocity", "pressure", "number_density", "kind", "surface")


def snapshot_mesh(state) -> meshio.Mesh:
    n, dim = state.position.shape

    def padded(a):  # ParaView wants 3-D points and vectors
        return np.hstack([a, np.zeros((n, 3 - dim))]) if dim < 3 else a

    return meshio.Mesh(
        padded(state.position),
        [("vertex", np.arange(n, dtype=np.int64)[:, None])],
        point_data={
            "velocity": padded(state.velocity),
            "pressure": state.pressure.copy(),
            "number_density": state.number_density.copy(),
            "kind": state.kind.astype(np.int32),
            "surface": state.surface.astype(np.int32),
        },
    )


class SnapshotSeries:
    """``snapshots/snapshot_NNNNNN.vtu`` plus ``snapshots.pvd`` listing them with their times."""

    def __init__(self, folder: Path, resume_at: float | None = None):
        """A new series, or with ``resume_at`` the existing one up to that time (a resumed
        run writes the later snapshots again)."""
        self.folder = Path(folder)
        (self.folder / "snapshots").mkdir(parents=True, exist_ok=True)
        self.entries: list[tuple[float, str]] = []
        if resume_at is not None:
            self.entries = [(t, name) for t, name in read_index(self.folder)
                            if t <= resume_at * (1 + 1e-12) + 1e-12]

    def write(self, state) -> Path:
        name = f"snapshots/snapshot_{state.step:07d}.vtu"
        target = self.folder / name
        tmp = temporary_sibling(target)
        meshio.write(tmp, snapshot_mesh(state), file_format="vtu")
        os.replace(tmp, target)
        self.entries.append((state.time, name))
        self._write_index()
        return target

    def _write_index(self) -> None:
        lines = ['<?xml version="1.0"?>',
                 '<VTKFile type="Collection" version="0.1">', "  <Collection>"]
        lines += [f'    <DataSet timestep="{t:.9g}" part="0" file="{name}"/>'
                  for t, name in self.entries]
        lines += ["  </Collection>", "</VTKFile>", ""]
        write_atomic(self.folder / "snapshots.pvd", "\n".join(lines))


def read_index(folder: Path) -> list[tuple[float, str]]:
    """The (time, file) entries of a run folder's snapshots.pvd (none if it is missing)."""
    index = Path(folder) / "snapshots.pvd"
    if not index.exists():
        return []
    root = ElementTree.parse(index).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
