"""Study files: the grid expands to the product of its axes, each case differs from the base
only where the study varies it, and bad paths or values are refused before anything runs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from particleflow.core.errors import CaseError
from particleflow.io.case_file import case_from_text
from particleflow.study.plots import sweep_figure
from particleflow.study.spec import load_study, study_from_dict

from cases import TINY_DAM_BREAK

#: dotted paths of the tiny dam break that take any value in the given range
AXES = {
    "time.end": st.floats(0.05, 2.0),
    "fluid.density": st.floats(500.0, 2000.0),
    "fluid.viscosity": st.floats(1e-7, 1e-5),
    "output.every": st.floats(0.01, 0.2),
    "components.projection.stabilisation": st.floats(0.0, 0.5),
    "influence_radius.laplacian": st.floats(2.0, 4.0),
}


def _flat(table: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


@pytest.fixture(scope="module")
def base_file(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("study")
    (folder / "base.toml").write_text(TINY_DAM_BREAK)
    return folder / "study.toml"


grids = st.dictionaries(st.sampled_from(sorted(AXES)), st.just(None), min_size=1, max_size=3)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data(), chosen=grids)
def test_grid_expands_to_the_product_and_cases_differ_only_where_varied(base_file, data, chosen):
    grid = {path: data.draw(st.lists(AXES[path], min_size=1, max_size=3, unique=True))
            for path in chosen}
    study = study_from_dict({"study": {"name": "g", "base": "base.toml", "include_base": False},
                             "grid": grid}, base_file)
    assert len(study.cases) == math.prod(len(v) for v in grid.values())
    assert len({c.id for c in study.cases}) == len(study.cases)
    base = _flat(case_from_text(TINY_DAM_BREAK).values)
    for case in study.cases:
        values = _flat(case.case.values)
        changed = {p for p in base if values[p] != base[p]}
        assert changed <= set(grid), changed - set(grid)
        for path, value in case.varied.items():
            assert values[path] == value
    combinations = {tuple(c.varied[p] for p in grid) for c in study.cases}
    assert len(combinations) == len(study.cases)


def test_swaps_replace_the_whole_component_table(base_file):
    study = study_from_dict({"study": {"name": "s", "base": "base.toml"},
                             "swaps": {"components.source": ["pnd", {"type": "mixed",
                                                                     "gamma": 0.05}]}},
                            base_file)
    assert [c.id for c in study.cases] == ["base", "source=pnd", "source=mixed+gamma=0.05"]
    assert study.cases[1].case.values["components"]["source"]["type"] == "pnd"
    assert "gamma" not in study.cases[1].case.values["components"]["source"]
    assert study.cases[2].case.values["components"]["source"]["gamma"] == 0.05


def test_resolutions_scale_the_time_step_with_the_spacing(base_file):
    study = study_from_dict({"study": {"name": "r", "base": "base.toml", "include_base": False},
                             "resolutions": {"spacing": [0.0073]}}, base_file)
    (case,) = study.cases
    assert case.case.values["case"]["spacing"] == 0.0073
    assert np.isclose(case.case.values["time"]["dt"], 5.0e-4 * 0.0073 / 0.0146)


@pytest.mark.parametrize("raw, names", [
    ({"grid": {"geometry.tank.widht": [0.5]}}, ["widht", "width"]),
    ({"grid": {"components.projection.stabilisation": [0.1, -1.0]}},
     ["stabilisation=-1", "stabilisation"]),
    ({"grid": {"time.end": 0.5}}, ["grid.time.end", "list"]),
    ({"swaps": {"components.kernel": ["no-such-kernel"]}}, ["no-such-kernel", "nonsingular"]),
    ({"sweep": {}}, ["sweep", "did you mean"]),
    ({}, ["varies nothing"]),
])
def test_bad_studies_are_refused_naming_the_case_and_path(base_file, raw, names):
    raw = {"study": {"name": "bad", "base": "base.toml", "include_base": False}, **raw}
    with pytest.raises(CaseError) as refused:
        study_from_dict(raw, base_file)
    for name in names:
        assert name in str(refused.value)


def test_a_missing_base_case_is_refused(tmp_path):
    (tmp_path / "s.toml").write_text('[study]\nname = "x"\nbase = "nowhere.toml"\n')
    with pytest.raises(CaseError, match="nowhere.toml"):
        load_study(tmp_path / "s.toml")


def test_sweep_figure_draws_both_panels_and_the_fraction(base_file, tmp_path):
    study = study_from_dict({"study": {"name": "sw", "base": "base.toml"},
                             "grid": {"fluid.density": [900.0, 1000.0, 1100.0],
                                      "fluid.viscosity": [1e-6, 2e-6]}}, base_file)
    rows = {"base": {"status": "finished", "peak_corner_Pa": 2000.0}}
    for k, case in enumerate(study.cases[1:]):
        rows[case.id] = {"status": "finished", "peak_corner_Pa": 1000.0 + 100.0 * k}
    for fraction in (False, True):
        target = tmp_path / f"sweep_{fraction}.png"
        assert sweep_figure(study, rows, ["corner"], target, fraction) == target
        assert target.stat().st_size > 10_000


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parents[1] / "examples"
                                          / "studies").glob("*.toml")), ids=lambda p: p.stem)
def test_example_studies_expand_and_validate(path):
    study = load_study(path)
    assert study.cases and all(c.case is not None for c in study.cases)


def test_case_ids_are_unique_even_when_a_label_looks_like_a_repeat_suffix(base_file):
    # labels same, same, same-2 gave two cases one folder when the suffix was counted per label
    listed = [{"label": label, "time": {"end": 0.1 + 0.01 * k}}
              for k, label in enumerate(["same", "same", "same-2"])]
    study = study_from_dict({"study": {"name": "ids", "base": "base.toml",
                                       "include_base": False}, "cases": listed}, base_file)
    ids = [c.id for c in study.cases]
    assert len(set(ids)) == 3 and ids[0] == "same" and ids[2] == "same-2"


@pytest.mark.parametrize("label", ["..", "", ".hidden", "a/b", "x" * 101])
def test_a_label_that_is_not_a_folder_name_is_refused(base_file, label):
    with pytest.raises(CaseError, match="cases.0.label"):
        study_from_dict({"study": {"name": "bad", "base": "base.toml", "include_base": False},
                         "cases": [{"label": label, "time": {"end": 0.1}}]}, base_file)


@pytest.mark.parametrize("name", ["../../escaped", "..", "a/b", ""])
def test_case_and_study_names_cannot_leave_their_default_folder(base_file, name):
    with pytest.raises(CaseError, match="case.name"):
        case_from_text(TINY_DAM_BREAK.replace('name = "tiny_dam_break"', f"name = {name!r}"))
    with pytest.raises(CaseError, match="study.name"):
        study_from_dict({"study": {"name": name, "base": "base.toml"}}, base_file)


def test_a_run_from_before_a_parameter_matches_the_case_that_sets_its_absent_value():
    # the wall collision's wall_normal was added with "pair", how every earlier run collided:
    # a manifest without the key matches a case with "pair", never one with "surface", even
    # if the default were "surface" one day
    import copy

    from particleflow.registry import default_registry
    from particleflow.study.spec import values_fingerprint

    params = default_registry().get("collision", "koshizuka").params
    table = {"type": "koshizuka", **{k: p.default for k, p in params.items()}}
    today = {"time": {"dt": 1e-4}, "components": {"collision": table}}
    older = copy.deepcopy(today)
    del older["components"]["collision"]["wall_normal"]
    del older["components"]["collision"]["normal_ratio"]
    assert values_fingerprint(older) == values_fingerprint(today)
    surface = copy.deepcopy(today)
    surface["components"]["collision"]["wall_normal"] = "surface"
    assert values_fingerprint(older) != values_fingerprint(surface)
    # a parameter that says nothing of earlier runs: a manifest without it matches nothing
    lacking = copy.deepcopy(today)
    del lacking["components"]["collision"]["restitution"]
    assert values_fingerprint(lacking) != values_fingerprint(today)
    # a component not registered here is compared as recorded
    plugin = {"time": {"dt": 1e-4}, "components": {"collision": {"type": "none-such"}}}
    assert values_fingerprint(plugin) != values_fingerprint(
        {**plugin, "components": {"collision": {"type": "none-such", "wall_normal": "pair"}}})
