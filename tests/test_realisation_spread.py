"""tools/realisation_spread.py, whose tables docs/studies.md quotes: each group's peaks as
median [least-largest] and the fractions against the reference group, on hand-made runs."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np

TOOL = Path(__file__).resolve().parents[1] / "tools" / "realisation_spread.py"


def _tool():
    spec = importlib.util.spec_from_file_location("realisation_spread", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(folder: Path, strike: float) -> str:
    folder.mkdir()
    time = np.arange(3501) * 1e-3                 # 3.5 s at 1 ms
    pressure = np.full(time.size, 1000.0)
    pressure[2500:2510] = strike                  # 10 ms in the third period (2.33-3.50 s)
    rows = ["step,time,P"] + [f"{k},{t:.17g},{p:.17g}" for k, (t, p) in
                              enumerate(zip(time, pressure))]
    (folder / "probes.csv").write_text("\n".join(rows) + "\n")
    case = {"probes": [{"name": "P", "type": "pressure"}]}
    (folder / "manifest.json").write_text(json.dumps({"case": case}))
    return str(folder)


def test_groups_print_medians_ranges_and_fractions(tmp_path, capsys):
    reference = [_run(tmp_path / f"a{k}", s) for k, s in enumerate((2000.0, 3000.0, 4000.0))]
    other = [_run(tmp_path / f"b{k}", s) for k, s in enumerate((6000.0, 9000.0))]
    assert _tool().main(["--group", "ref", *reference, "--group", "plate", *other]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("kPa, t = 2.33 s to the run") and lines[2] == "| group | runs | probe | 10 ms | 50 ms | raw | mean | raw, period 3 |"
    # ten samples at the strike fill one 10 ms mean; the raw mean gains 10 (s - 1000) / 1171
    ref = next(line for line in lines if line.startswith("| ref | 3 | P |"))
    assert ref.split(" | ")[3] == "3.00 [2.00-4.00]" and ref.split(" | ")[5] == "3.00 [2.00-4.00]"
    plate = next(line for line in lines if line.startswith("| plate | P |"))
    # medians 7.5 / 3 kPa; least over the reference's largest 6 / 4, largest over its least 9 / 2
    assert plate.split(" | ")[2] == "2.50 [1.50-4.50]"

