"""Checkpoints: the whole state a run needs to go on, as plain arrays in a .npz (no pickle).

``checkpoints/step_NNNNNNNNN.npz`` holds the particle state (positions, velocities, kinds,
pressure for the warm start, number density, surface mask, reference positions, a renormalising
gradient's relaxed correction, time, step),
the neighbour lists the next step's explicit stage reuses, and whatever each component carries
between steps (``Component.checkpoint_state``: the AMG solver's build matrix and rebuild age;
a placed stage's ``PluginStage.checkpoint_state``: the trapped air's pockets).
Probes read the state afresh each step and the motion is a function of time, so nothing else
is needed for a resumed run to repeat the uninterrupted one to the last bit.

Each file is written to a temporary name and renamed, so a checkpoint is complete or absent;
the newest ``keep`` are kept. Loading uses ``allow_pickle=False``: a checkpoint is data only.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np

from ..core.neighbors import Neighbors
from .atomic import temporary_sibling

FORMAT = 1
STATE_FIELDS = ("position", "velocity", "kind", "pressure", "number_density", "surface",
                "reference_position", "renormalisation", "ppe_pressure")
#: fields a checkpoint written before they existed may lack: the state keeps its initial value
#: (the PPE's unclamped pressure: the checkpoint's pressure, the warm start runs had before)
OPTIONAL_FIELDS = ("renormalisation", "ppe_pressure")


def checkpoint_folder(run_folder: str | Path) -> Path:
    return Path(run_folder) / "checkpoints"


def write_checkpoint(run_folder: str | Path, sim, keep: int = 2) -> Path:
    state = sim.state
    arrays = {f"state.{name}": getattr(state, name) for name in STATE_FIELDS}
    arrays["state.time"] = np.asarray(state.time, dtype=np.float64)
    arrays["state.step"] = np.asarray(state.step, dtype=np.int64)
    arrays["format"] = np.asarray(FORMAT)
    arrays["state.removed"] = np.asarray(sim.removed, dtype=np.int64)
    if sim.neighbors is not None:
        arrays["neighbors.indptr"] = sim.neighbors.indptr
        arrays["neighbors.indices"] = sim.neighbors.indices
        arrays["neighbors.radius"] = np.asarray(sim.neighbors.radius, dtype=np.float64)
    for family, component in sim.components.items():
        for key, value in component.checkpoint_state().items():
            arrays[f"component.{family}.{key}"] = np.asarray(value)
    for name, stage in sim.pipeline.placed():
        for key, value in stage.checkpoint_state().items():
            arrays[f"stage.{name}.{key}"] = np.asarray(value)
    folder = checkpoint_folder(run_folder)
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"step_{state.step:09d}.npz"
    tmp = temporary_sibling(target)
    with open(tmp, "wb") as handle:
        np.savez(handle, **arrays)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, target)
    if keep > 0:  # 0 keeps every one
        for old in sorted(folder.glob("step_*.npz"))[:-keep]:
            old.unlink(missing_ok=True)
    return target


def checkpoints(run_folder: str | Path) -> list[Path]:
    """The run's checkpoints, oldest first."""
    return sorted(checkpoint_folder(run_folder).glob("step_*.npz"))


def read_checkpoint(path: str | Path) -> dict[str, np.ndarray]:
    """Every array of a checkpoint; ValueError if the file is damaged or of another format."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as error:
        raise ValueError(f"checkpoint {path} cannot be read: {error}") from None
    if int(arrays.get("format", -1)) != FORMAT:
        raise ValueError(f"checkpoint {path} is not of format {FORMAT}")
    return arrays


def latest_checkpoint(run_folder: str | Path) -> tuple[Path, dict] | None:
    """The newest checkpoint that reads back whole (a damaged one is skipped), or None."""
    for path in reversed(checkpoints(run_folder)):
        try:
            return path, read_checkpoint(path)
        except ValueError:
            continue
    return None


def check_arrays(sim, arrays: dict[str, np.ndarray]) -> None:
    """Refuse (ValueError) a checkpoint whose arrays would not fit this simulation: the
    compiled loops index with them unchecked, so a crafted or damaged file could crash the
    process instead of failing cleanly."""
    state = sim.state
    for name in STATE_FIELDS + ("time", "step"):
        if f"state.{name}" not in arrays and name not in OPTIONAL_FIELDS:
            raise ValueError(f"the checkpoint has no state.{name}")
    removed = arrays.get("state.removed", np.zeros(0, dtype=np.int64))
    if not np.array_equal(removed, sim.removed):
        raise ValueError("the checkpoint's removed particles differ from the simulation's")
    if arrays["state.kind"].shape != state.kind.shape or not np.array_equal(
            arrays["state.kind"], state.kind):
        raise ValueError("the checkpoint's particles do not match the case (another case, or "
                         "the case file changed)")
    for name in STATE_FIELDS:
        if f"state.{name}" not in arrays:
            continue
        value, current = arrays[f"state.{name}"], getattr(state, name)
        if value.shape != current.shape or value.dtype.kind != current.dtype.kind:
            raise ValueError(f"state.{name} has shape {value.shape} and type {value.dtype}, "
                             f"not {current.shape} {current.dtype}")
        if value.dtype.kind == "f" and not np.all(np.isfinite(value)):
            raise ValueError(f"state.{name} holds values that are not finite")
    step, time = arrays["state.step"], arrays["state.time"]
    if step.shape != () or time.shape != () or step.dtype.kind not in "iu" \
            or time.dtype.kind != "f" or not 0 <= int(step) <= sim.steps_total \
            or not np.isfinite(time) or abs(float(time) - int(step) * sim.settings.dt) > \
            1e-6 * max(1.0, float(time)):
        raise ValueError(f"step {step} at t = {time} s is not a step of this run (0 to "
                         f"{sim.steps_total}, dt = {sim.settings.dt} s)")
    lists = [key in arrays for key in ("neighbors.indptr", "neighbors.indices",
                                       "neighbors.radius")]
    if any(lists) and not all(lists):
        raise ValueError("the checkpoint's neighbour lists are incomplete")
    if all(lists):
        radius = arrays["neighbors.radius"]
        if radius.shape != () or radius.dtype.kind != "f" or not np.isfinite(radius) \
                or float(radius) <= 0.0:
            raise ValueError("the checkpoint's neighbour radius is not a positive length")
        indptr, indices = arrays["neighbors.indptr"], arrays["neighbors.indices"]
        if (indptr.ndim != 1 or indices.ndim != 1 or indptr.size != state.count + 1
                or indptr.dtype.kind not in "iu" or indices.dtype.kind not in "iu"
                or indptr[0] != 0 or int(indptr[-1]) != indices.size
                or np.any(np.diff(indptr.astype(np.int64)) < 0)
                or (indices.size and int(indices.max()) >= state.count)):
            raise ValueError("the checkpoint's neighbour lists are not lists of this case's "
                             "particles")


def restore_checkpoint(sim, arrays: dict[str, np.ndarray]) -> None:
    """Put a checkpoint's state into a simulation built from the same case (checked first)."""
    removed = arrays.get("state.removed")
    if removed is not None and removed.size:
        # fluid that left the domain before the checkpoint: take it out of the case as built
        if (removed.ndim != 1 or removed.dtype.kind not in "iu"
                or np.any(np.diff(removed.astype(np.int64)) <= 0) or removed[0] < 0
                or int(removed[-1]) >= sim.state.count
                or not sim.fluid[removed.astype(np.int64)].all()):
            raise ValueError("the checkpoint's removed particles are not fluid particles of "
                             "this case")
        sim.remove_particles(removed)
    state = sim.state
    check_arrays(sim, arrays)
    for name in STATE_FIELDS:
        if f"state.{name}" in arrays:
            setattr(state, name, arrays[f"state.{name}"].copy())
    if "state.ppe_pressure" not in arrays:
        state.ppe_pressure = state.pressure.copy()
    state.time = float(arrays["state.time"])
    state.step = int(arrays["state.step"])
    if "neighbors.indptr" in arrays:
        sim.neighbors = Neighbors(arrays["neighbors.indptr"].copy(),
                                  arrays["neighbors.indices"].copy(),
                                  float(arrays["neighbors.radius"]))
    for family, component in sim.components.items():
        prefix = f"component.{family}."
        component.restore_state({key[len(prefix):]: value for key, value in arrays.items()
                                 if key.startswith(prefix)})
    for name, stage in sim.pipeline.placed():
        prefix = f"stage.{name}."
        stage.restore_state({key[len(prefix):]: value for key, value in arrays.items()
                             if key.startswith(prefix)})
    sim.refresh_masks()
    sim.read_probes()
