"""The Python API: the code of docs/api.md runs as written, and the functions do what it says."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

import particleflow as pf

API_PAGE = Path(__file__).resolve().parents[1] / "docs" / "api.md"


def test_the_api_page_runs_as_written(capsys):
    blocks = re.findall(r"```python\n(.*?)```", API_PAGE.read_text(), re.S)
    assert len(blocks) == 2
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(API_PAGE), "exec"), namespace)  # noqa: S102 (our own page)
    printed = capsys.readouterr().out
    assert "front at 0.2 s" in printed and "finished" in printed
    assert namespace["default"][-1] > 1.5  # the front has left its start (x/a = 1)


def test_a_case_from_a_dict_keeps_its_text_and_overrides():
    case = pf.case_from_dict({"case": {"name": "a", "spacing": 0.02},
                              "time": {"dt": 1e-3, "end": 0.01},
                              "geometry": {"tank": {"width": 0.2, "height": 0.2,
                                                    "fill_depth": 0.1}}},
                             {"time.end": 0.02})
    assert case.values["time"]["end"] == 0.02 and case.overrides == {"time.end": 0.02}
    again = pf.with_overrides(case, {"components.kernel.type": "koshizuka"})
    assert again.values["time"]["end"] == 0.02
    assert again.values["components"]["kernel"]["type"] == "koshizuka"
    sim = pf.advance(pf.build_simulation(again), until=0.005)
    assert sim.state.step == 5 and np.isfinite(sim.state.pressure).all()


def test_advance_applies_the_case_health_options():
    import pytest

    from particleflow.core.errors import SimulationError

    case = pf.case_from_dict({"case": {"name": "a", "spacing": 0.02},
                              "time": {"dt": 1e-3, "end": 0.01},
                              "geometry": {"tank": {"width": 0.2, "height": 0.2,
                                                    "fill_depth": 0.1}},
                              "health": {"ppe_residual": 1e-30}})
    pf.advance(pf.build_simulation(case), until=0.002)  # the defaults: no stop
    with pytest.raises(SimulationError, match="did not converge"):
        pf.advance(pf.build_simulation(case), until=0.002, case=case)
