"""Atomic output: a writer killed in the middle leaves the old file or the new one, whole."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

from particleflow.io.atomic import write_atomic

#: rewrites target forever, alternating two large contents, each in one write_atomic call
WRITER = """
import sys
from particleflow.io.atomic import write_atomic
target = sys.argv[1]
contents = [b"a" * 8_000_000, b"b" * 8_000_000]
print("ready", flush=True)
k = 0
while True:
    write_atomic(target, contents[k % 2])
    k += 1
"""


def test_a_writer_killed_mid_write_leaves_an_old_or_new_file(tmp_path):
    target = tmp_path / "table.csv"
    target.write_bytes(b"a" * 8_000_000)
    for delay in (0.05, 0.13, 0.21, 0.37, 0.5):
        writer = subprocess.Popen([sys.executable, "-c", WRITER, str(target)],
                                  stdout=subprocess.PIPE, text=True)
        assert writer.stdout.readline().strip() == "ready"
        time.sleep(delay)
        writer.send_signal(signal.SIGKILL)
        writer.wait(timeout=30)
        data = target.read_bytes()
        assert data in (b"a" * 8_000_000, b"b" * 8_000_000), len(data)


def test_an_atomic_write_gets_the_permissions_of_a_plain_write(tmp_path):
    plain, atomic = tmp_path / "plain.txt", tmp_path / "atomic.txt"
    plain.write_text("x")
    write_atomic(atomic, "x")
    assert atomic.stat().st_mode == plain.stat().st_mode
