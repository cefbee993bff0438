"""Runs made outside a study, taken into its folder as the cases they are.

A case run by hand (``particleflow run CASE --set ...``) with the same values as one of a
study's cases has computed exactly what the study would: ``adopt`` links such a run folder
into ``DIR/cases/<case id>`` so that the study skips it (or resumes it, if it stopped) and
reports it like its own. A run matches a case by the fingerprint of its validated values (the
manifest's ``case``, output and health sections left out, as a rerun judges a folder), so a run
made with other code or other defaults matches nothing and is refused, never mislabelled.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..core.errors import CaseError
from ..io.run_folder import RunFolder
from .folders import case_folder
from .spec import Study, values_fingerprint


def adopt(study: Study, out: str | Path, runs: list[str | Path]) -> dict[str, Path]:
    """Link each run folder in ``runs`` into the study folder ``out`` as the case it ran.

    Returns case id -> the run's folder. Every run is checked before anything is linked
    (CaseError, naming the run, if one holds no readable run, matches none of the study's
    cases, or claims a case another run or an existing folder already holds); a run already
    linked there is taken again without change. The links are absolute, so the study folder
    may be read from anywhere on this file system; the runs stay where they are."""
    out = Path(out)
    by_fingerprint = {case.fingerprint: case for case in study.cases}
    chosen: dict[str, Path] = {}
    for run in runs:
        folder = Path(run).resolve()
        manifest = RunFolder(folder).manifest()
        case = by_fingerprint.get(values_fingerprint(manifest.get("case", {})))
        if case is None:
            raise CaseError("--adopt", f"{run}: its run matches none of the {len(study.cases)} "
                                       f"cases of study {study.name!r} (its case values, "
                                       "output and health aside, differ from each)")
        if case.id in chosen and chosen[case.id] != folder:
            raise CaseError("--adopt", f"{run}: case {case.id!r} is already taken from "
                                       f"{chosen[case.id]}")
        target = case_folder(out, case)
        if (target.exists() or target.is_symlink()) and target.resolve() != folder:
            raise CaseError("--adopt", f"{run}: the study folder already holds case "
                                       f"{case.id!r} at {target}")
        chosen[case.id] = folder
    for case_id, folder in chosen.items():
        target = out / "cases" / case_id
        if target.is_symlink() or target.exists():
            continue  # this very run, linked before
        target.parent.mkdir(parents=True, exist_ok=True)
        os.symlink(folder, target, target_is_directory=True)
    return chosen
