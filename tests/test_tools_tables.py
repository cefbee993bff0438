"""The study tables behind docs/studies.md (``particleflow table``): the numbers they print are
the docs' numbers, so their arithmetic and their merging rules are checked here on hand-made
study tables."""

from __future__ import annotations

from pathlib import Path

import pytest

from particleflow.cli import main

HEADER = "id,variation,status,geometry.tank.baffles.h_over_d,geometry.tank.baffles.w_over_L,peak_P1_Pa,roof_hit,error\n"


def _table(path: Path, lines: list[str], header: str = HEADER) -> str:
    path.write_text(header + "".join(line + "\n" for line in lines))
    return str(path)


def test_sweep_table_fractions_merging_and_missing_cells(tmp_path, capsys):
    first = _table(tmp_path / "a.csv", [
        "base,base,finished,,,2000.0,True,",
        "h_over_d=0.2_w_over_L=0.1,grid,finished,0.2,0.1,1000.0,False,",
        "h_over_d=0.2_w_over_L=0.2,grid,pending,0.2,0.2,,,",
        "h_over_d=0.4_w_over_L=0.1,grid,failed,0.4,0.1,,,boom"])
    second = _table(tmp_path / "b.csv", [
        "h_over_d=0.2_w_over_L=0.2,grid,finished,0.2,0.2,1500.0,True,",
        "h_over_d=0.2_w_over_L=0.1,grid,finished,0.2,0.1,9999.0,False,"])
    assert main(["table", "sweep", first, second, "peak_P1_Pa", "--fraction"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "| h_over_d \\ w_over_L | 0.1 | 0.2 |"
    # the first table's finished case wins; the second fills the first's pending one
    assert lines[2] == "| 0.2 | 0.50 | 0.75 |"
    assert lines[3] == "| 0.4 | - | - |"
    assert main(["table", "sweep", first, second, "roof_hit"]) == 0
    assert "| 0.2 | no | yes |" in capsys.readouterr().out


def test_a_table_of_an_older_version_with_a_kind_column_reads_the_same(tmp_path, capsys):
    rows = ["base,base,finished,,,2000.0,True,",
            "h_over_d=0.2_w_over_L=0.1,grid,finished,0.2,0.1,1000.0,False,"]
    new = _table(tmp_path / "new.csv", rows)
    old = _table(tmp_path / "old.csv", rows, HEADER.replace("variation", "kind"))
    printed = []
    for table in (new, old):
        assert main(["table", "sweep", table, "peak_P1_Pa", "--fraction"]) == 0
        printed.append(capsys.readouterr().out)
    assert printed[0] == printed[1] and "| 0.2 | 0.50 |" in printed[0]


def test_sweep_table_refuses_a_fraction_without_a_base(tmp_path, capsys):
    table = _table(tmp_path / "a.csv", ["h_over_d=0.2_w_over_L=0.1,grid,finished,0.2,0.1,1.0,False,"])
    assert main(["table", "sweep", table, "peak_P1_Pa", "--fraction"]) == 2
    assert "--fraction: needs a finished base case" in capsys.readouterr().err


def test_a_missing_table_is_a_one_line_error(tmp_path, capsys):
    assert main(["table", "sweep", str(tmp_path / "none.csv"), "peak_P1_Pa"]) == 2
    assert "cannot make the table" in capsys.readouterr().err


def test_fraction_table_takes_the_reference_from_another_table(tmp_path, capsys):
    fine = _table(tmp_path / "fine.csv", [
        "h_over_d=0.8_w_over_L=0.1,case,finished,0.8,0.1,1200.0,False,",
        "h_over_d=0.6_w_over_L=0.3,case,failed,0.6,0.3,,,boom"])
    resolution = _table(tmp_path / "resolution.csv", ["spacing=0.004,resolution,finished,,,3000.0,True,"])
    assert main([
        "table", "fraction", "peak_P1_Pa",
        "--row", "narrow", fine, "h_over_d=0.8_w_over_L=0.1", f"{resolution}:spacing=0.004",
        "--row", "wide", fine, "h_over_d=0.6_w_over_L=0.3", f"{resolution}:spacing=0.004",
        "--row", "self", resolution, "spacing=0.004", "spacing=0.004"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[2] == "| narrow | 1200 | 0.40 |"
    assert lines[3] == "| wide | - | - |"
    assert lines[4] == "| self | 3000 | 1.00 |"


def test_the_alternation_index_sees_a_see_saw_and_not_a_trend():
    import numpy as np

    from particleflow.analysis.run_metrics import alternation

    steps = np.arange(50.0)
    assert np.allclose(alternation(3.0 * steps + 7.0), 0.0)  # a ramp does not alternate
    see_saw = 100.0 + 5.0 * (-1.0) ** steps
    assert alternation(see_saw).shape == (48,)
    assert np.allclose(alternation(see_saw), 10.0)  # |+-5 - (-+5)| about the trend


def _tool(name: str):
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "tools" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"tool_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_sweep_time_projects_the_median_case_over_the_workers(tmp_path, capsys):
    """docs/studies.md's projection of the 4 mm sweep: the steps' milliseconds up to the end
    time, the median case, ceil(cases / workers) of them per worker; a run short of the end
    time is refused with its name."""
    tool = _tool("sweep_time")
    for name, ms in (("a", 4.5e5), ("b", 9e5), ("c", 1.8e6)):
        run = tmp_path / name
        run.mkdir()
        rows = [f"{k},{k * 0.5!r},{ms},5,1e-7,10,0" for k in range(1, 6)]  # t = 0.5 ... 2.5
        (run / "steps.csv").write_text("step,time,ms_per_step,ppe_iterations,ppe_residual,"
                                       "surface,escaped\n" + "\n".join(rows) + "\n")
    runs = [str(tmp_path / name) for name in "abc"]
    assert tool.main(runs + ["--until", "2.0", "--cases", "5", "--workers", "1", "2"]) == 0
    out = capsys.readouterr().out
    assert "median case: 3600 s" in out  # b: four steps of 900 s to t = 2.0 s
    hours = {int(line.split()[0]): float(line.split()[1]) for line in out.splitlines()[-2:]}
    assert hours == {1: 5.0, 2: 3.0}
    with pytest.raises(SystemExit):
        tool.main(runs + ["--until", "3.0", "--cases", "5"])
    assert "reach t = 2.500 s, not 3.0 s" in capsys.readouterr().err
