"""The run folder's layout: which names a run writes, and how a folder is made ready for one.

A run owns exactly these entries of its folder and nothing else:

- files ``manifest.json``, ``probes.csv``, ``steps.csv``, ``snapshots.pvd``, ``failed_state.vtu``
- ``snapshots/snapshot_*.vtu``, ``checkpoints/step_*.npz``, the plots ``plots/{pressure,
  elevation,snapshots}.png``, and the hidden temporary names its atomic writes use;
- ``.particleflow.lock``, the one-writer lock (io/run_lock.py), which is never removed: a lock
  file deleted while held would let a second run take a new one beside it.

Reusing a folder (``--overwrite``) removes only those, so a user's own files in it survive, and
a rerun leaves no stale snapshot that its ``.pvd`` does not list. A layout entry that is a
symbolic link is unlinked itself, never followed: the files it points to are not the run's.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..core.errors import CaseError
from .run_lock import LOCK_NAME

FILES = ("manifest.json", "probes.csv", "steps.csv", "snapshots.pvd", "failed_state.vtu")
#: folder -> the file patterns a run writes into it (temporary names included)
FOLDERS = {
    "snapshots": ("snapshot_*.vtu", ".snapshot_*.tmp.vtu"),
    "checkpoints": ("step_*.npz", ".step_*.tmp.npz"),
    "plots": ("pressure.png", "elevation.png", "snapshots.png", ".*.tmp.png", ".*.png.*.tmp"),
}
#: temporary names of atomic writes beside the files (``.NAME.XXXX.tmp``, ``.STEM.tmp.SUFFIX``)
TEMPORARY = tuple(f".{name}.*.tmp" for name in FILES) + (".failed_state.tmp.vtu",)


def owned_paths(folder: Path) -> list[Path]:
    """Every entry of ``folder`` that a run writes (links as links, not their targets)."""
    folder = Path(folder)
    found = [folder / name for name in FILES if _exists(folder / name)]
    for pattern in TEMPORARY:
        found += sorted(folder.glob(pattern))
    for sub, patterns in FOLDERS.items():
        path = folder / sub
        if path.is_symlink():
            found.append(path)
        elif path.is_dir():
            for pattern in patterns:
                found += sorted(path.glob(pattern))
    return found


def _exists(path: Path) -> bool:
    return path.is_symlink() or path.exists()


def remove_temporaries(folder: Path) -> None:
    """Remove the hidden temporary files that an interrupted write may have left."""
    for path in owned_paths(folder):
        if path.name.startswith(".") and not path.is_dir():
            path.unlink(missing_ok=True)


def is_run_folder(folder: Path) -> bool:
    return _exists(Path(folder) / "manifest.json")


def clear_owned(folder: Path) -> int:
    """Remove what a run wrote into ``folder`` (and nothing else); returns how many entries."""
    removed = 0
    for path in owned_paths(folder):
        if path.is_symlink() or not path.is_dir():
            path.unlink(missing_ok=True)
            removed += 1
    for sub in FOLDERS:
        path = Path(folder) / sub
        if path.is_dir() and not path.is_symlink() and not any(path.iterdir()):
            path.rmdir()
    return removed


def check_folder(out: str | Path, overwrite: bool = False, resume: bool = False) -> Path:
    """Refuse ``out`` unless a run may be written there, changing nothing: a file is refused,
    and so is a folder holding anything (a run, or files that are not a run's) unless
    ``overwrite`` or ``resume`` is given."""
    out = Path(out)
    if _exists(out) and not out.is_dir():
        raise CaseError("--out", f"{out} is a file, not a folder")
    if out.is_dir() and not os.access(out, os.W_OK | os.X_OK):
        raise CaseError("--out", f"{out} cannot be written to (permissions or a read-only "
                                 f"file system)")
    if out.is_dir() and not (overwrite or resume):
        if is_run_folder(out):
            raise CaseError("--out", f"{out} already holds a run; choose another folder or pass "
                                     f"--overwrite (which removes that run's files only)")
        if any(entry.name != LOCK_NAME for entry in out.iterdir()):
            raise CaseError("--out", f"{out} is not empty and holds no run (no manifest.json); "
                                     f"choose a new or empty folder, or pass --overwrite, which "
                                     f"removes only the files a run writes and keeps the rest")
    return out


def prepare_folder(out: str | Path, overwrite: bool = False, resume: bool = False) -> Path:
    """:func:`check_folder`, then make the folder; with ``overwrite`` (and not ``resume``)
    remove the files an earlier run wrote there, and only those."""
    out = check_folder(out, overwrite, resume)
    if overwrite and not resume and out.is_dir():
        clear_owned(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CaseError("--out", f"cannot make the folder {out}: {error.strerror or error}") \
            from None
    return out


def clock(seconds: float) -> str:
    """A duration as h:mm:ss (the progress lines of runs and studies)."""
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class RunFolder:
    """One run's folder: where each part of it lives, and the one way to read it back (the
    runner writes through the same paths). Older folders read as they are: a table with fewer
    columns gives fewer arrays, a manifest without a newer key gives ``manifest().get``'s
    default."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    manifest_path = property(lambda self: self.path / "manifest.json")
    probes_path = property(lambda self: self.path / "probes.csv")
    steps_path = property(lambda self: self.path / "steps.csv")
    index_path = property(lambda self: self.path / "snapshots.pvd")
    failed_state_path = property(lambda self: self.path / "failed_state.vtu")
    snapshots_dir = property(lambda self: self.path / "snapshots")
    checkpoints_dir = property(lambda self: self.path / "checkpoints")
    plots_dir = property(lambda self: self.path / "plots")

    def exists(self) -> bool:
        return is_run_folder(self.path)

    def manifest(self) -> dict:
        """manifest.json; a CaseError if the folder holds no readable run."""
        import json

        try:
            manifest = json.loads(self.manifest_path.read_text())
        except (OSError, ValueError) as error:
            raise CaseError("RUNDIR", f"{self.path} holds no readable run (manifest.json: "
                                      f"{getattr(error, 'strerror', None) or error})") from None
        if not isinstance(manifest, dict) or "case" not in manifest:
            raise CaseError("RUNDIR", f"{self.path} holds no readable run (manifest.json has "
                                      f"no case)")
        return manifest

    def probes(self) -> dict:
        """probes.csv as arrays by column (step, time, one per probe)."""
        from .probe_table import read_columns

        return read_columns(self.probes_path)

    def steps(self) -> dict:
        """steps.csv as arrays by column (ms per step, PPE iterations, ...)."""
        from .probe_table import read_columns

        return read_columns(self.steps_path)

    def snapshots(self) -> list[tuple[float, Path]]:
        """(time, file) of every snapshot the index lists."""
        from .snapshots import read_index

        return [(time, self.path / name) for time, name in read_index(self.path)]

    def snapshot_at(self, time: float) -> Path:
        """The snapshot written at ``time`` (s); ValueError naming the nearest if there is none."""
        found = self.snapshots()
        if not found:
            raise ValueError(f"{self.path} holds no snapshots")
        stamp, path = min(found, key=lambda entry: abs(entry[0] - time))
        if abs(stamp - time) > 1e-6:
            raise ValueError(f"{self.path} has no snapshot at t = {time} s (nearest {stamp:.4g} s)")
        return path

    def plot(self, name: str) -> Path:
        """Where the run's plot ``name`` (pressure, elevation, snapshots) is drawn."""
        return self.plots_dir / f"{name}.png"

