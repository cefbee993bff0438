"""Where a study keeps its cases, and the states a case can be in: shared by the executor and
the plots, so neither imports the other."""

from __future__ import annotations

from pathlib import Path

from .spec import StudyCase

FINISHED, FAILED, PENDING, SKIPPED = "finished", "failed", "pending", "skipped"


def case_folder(out: Path, case: StudyCase) -> Path:
    return Path(out) / "cases" / case.id
