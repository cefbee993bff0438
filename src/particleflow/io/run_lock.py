"""One writer per run folder: a lock held for as long as a run writes its folder.

Without it a second ``particleflow run --resume RUN`` (or a study rerun, or ``--overwrite``)
started while the first run still goes would write the same tables and checkpoints, or clear
them under it. The lock is an advisory ``flock`` on ``RUN/.particleflow.lock``: the operating
system drops it when its process ends, however it ends (a crash, SIGKILL, a lost node), so a
lock is never left behind and never needs removing by hand. The file itself stays, holding
who took it last (process, host, time) for the refusal's message. Where ``fcntl`` does not
exist (Windows) runs are not locked.
"""

from __future__ import annotations

import json
import os
import socket
import time
from contextlib import contextmanager
from pathlib import Path

from ..core.errors import CaseError

LOCK_NAME = ".particleflow.lock"

try:
    import fcntl
except ImportError:  # pragma: no cover - not on the platforms this project tests
    fcntl = None


@contextmanager
def run_lock(folder: str | Path):
    """Hold ``folder``'s run lock (the folder is made if it is missing); CaseError naming the
    process that holds it if another one does."""
    folder = Path(folder)
    if fcntl is None:
        yield
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle = open(folder / LOCK_NAME, "a+")
    except OSError as error:
        raise CaseError("--out", f"cannot make the folder {folder}: "
                                 f"{error.strerror or error}") from None
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise CaseError("--out", f"{folder} is being written by another run "
                                     f"({_holder(handle)}); wait for it to end, or stop it "
                                     "(Ctrl-C or SIGTERM writes a checkpoint) and resume "
                                     f"with: particleflow run --resume {folder}") from None
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "since": time.strftime("%Y-%m-%d %H:%M:%S")}))
        handle.flush()
        yield
    finally:
        handle.close()  # closing the file drops the lock


def _holder(handle) -> str:
    """Who took the lock, as its file says (it may be mid-write: then who is unknown)."""
    try:
        handle.seek(0)
        who = json.loads(handle.read())
        return f"process {who['pid']} on {who['host']} since {who['since']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that did not say which"
