"""The probe CSV of a run folder, read back as arrays."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_columns(path: str | Path) -> dict[str, np.ndarray]:
    """A table a run writes (a header line, then numbers) as arrays by column."""
    data = np.genfromtxt(Path(path), delimiter=",", names=True)
    return {name: np.atleast_1d(data[name]) for name in data.dtype.names}


def read_probes(folder: str | Path) -> dict[str, np.ndarray]:
    """The probe CSV of a run folder as arrays by column (step, time, one per probe)."""
    return read_columns(Path(folder) / "probes.csv")
