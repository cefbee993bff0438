"""Particle snapshots as a VTU time series (meshio) with a ParaView .pvd index."""

from __future__ import annotations

import os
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

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        (self.folder / "snapshots").mkdir(parents=True, exist_ok=True)
        self.entries: list[tuple[float, str]] = []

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
