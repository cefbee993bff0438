"""The probe CSV of a run folder, read back as arrays."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_probes(folder: str | Path) -> dict[str, np.ndarray]:
    """The probe CSV of a run folder as arrays by column (step, time, one per probe)."""
    data = np.genfromtxt(Path(folder) / "probes.csv", delimiter=",", names=True)
    return {name: np.atleast_1d(data[name]) for name in data.dtype.names}
