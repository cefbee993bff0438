"""Bad case files stop before any work, with a message naming the field, the value and what is
allowed, and no traceback."""

from __future__ import annotations

import subprocess
import sys

import pytest

from particleflow.core.errors import CaseError
from particleflow.io.case_file import case_from_text, parse_value, set_dotted

from cases import TINY_DAM_BREAK


def error_of(text: str, overrides=()) -> CaseError:
    with pytest.raises(CaseError) as caught:
        case_from_text(text, list(overrides))
    return caught.value


@pytest.mark.parametrize("override, path, words", [
    ("components.kernel.type=gaussian", "components.kernel.type",
     ["'gaussian'", "not a registered kernel", "nonsingular", "koshizuka"]),
    ('components.source={type="mixed", gamma=1.5}', "components.source.gamma", ["1.5", "<= 1"]),
    ('components.source={type="mixed", gama=0.1}', "components.source.gama",
     ["unknown key", "'gamma'"]),
    ("time.dt=-1e-4", "time.dt", ["-0.0001", "> 0"]),
    ("time.dt='fast'", "time.dt", ["'fast'", "a number"]),
    ("time.ned=1.0", "time.ned", ["unknown key", "did you mean 'end'"]),
    ("case.spacing=0.0", "case.spacing", ["0.0", "> 0"]),
    ("case.dimensions=3", "case.dimensions", ["3", "<= 2"]),
    ("geometry.tank.width=0.59", "geometry.tank.width", ["not a whole number of spacings"]),
    ("geometry.tank.fill_depth=1.0", "geometry.tank.fill_depth", ["deeper than the tank"]),
    ("geometry.blocks.0.size=[1.0, 0.292]", "geometry.blocks.0.origin", ["does not fit"]),
    ("fluid.gravity=[0.0]", "fluid.gravity", ["a list of 2 numbers"]),
    ("motion.type=wobble", "motion.type", ["'wobble'", "harmonic", "fixed"]),
    ("motion.amplitude=0.01", "motion.amplitude", ["unknown key"]),
    ("probes.0.axis=2", "probes.0.axis", ["<= 1"]),
    ("probes.1.position=[2.0, 0.0]", "probes.1.position[0]", ["outside the tank"]),
    ("components.flux.type=x", "components.flux", ["unknown key", "Known keys"]),
    ("output.evry=0.1", "output.evry", ["did you mean 'every'"]),
    ("time.end=1e-5", "time.end", ["shorter than one time step"]),
])
def test_each_bad_field_is_named_with_its_value_and_what_is_allowed(override, path, words):
    error = error_of(TINY_DAM_BREAK, [override])
    assert error.path == path
    for word in words:
        assert word in str(error)


def test_missing_required_field_and_missing_tank():
    assert error_of(TINY_DAM_BREAK.replace("dt = 5.0e-4", "")).path == "time.dt"
    text = TINY_DAM_BREAK.split("[geometry.tank]")[0] + "[output]\nevery = 0.1\n"
    assert error_of(text).path == "geometry.tank"


def test_garbage_text_is_a_case_error():
    assert "not valid TOML" in str(error_of("this is = = not toml"))


def test_unknown_top_level_section_suggests_the_nearest():
    error = error_of(TINY_DAM_BREAK + "\n[fluids]\ndensity = 1.0\n")
    assert error.path == "fluids" and "'fluid'" in str(error)


def test_overrides_parse_as_toml_values():
    assert parse_value("0.5") == 0.5 and parse_value("[1, 2]") == [1, 2]
    assert parse_value("pnd") == "pnd" and parse_value('"pnd"') == "pnd"
    table = {"probes": [{"radius": 1.0}]}
    set_dotted(table, "probes.0.radius", 2.0)
    set_dotted(table, "components.source.type", "pnd")
    assert table == {"probes": [{"radius": 2.0}], "components": {"source": {"type": "pnd"}}}
    with pytest.raises(CaseError):
        set_dotted(table, "probes.7.radius", 1.0)


def test_the_command_line_reports_a_bad_case_without_a_traceback(tmp_path):
    case = tmp_path / "bad.toml"
    case.write_text(TINY_DAM_BREAK.replace('type = "extent"', 'type = "extnt"'))
    done = subprocess.run([sys.executable, "-m", "particleflow.cli", "run", str(case), "--out",
                           str(tmp_path / "run")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "probes.0.type" in done.stderr and "'extnt'" in done.stderr
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("name", ["a,b", "a\nb", "P-1", "time", "step", "", "1st", "x" * 65])
def test_a_probe_name_that_would_break_the_probe_table_is_refused(name):
    from cases import TINY_DAM_BREAK

    text = TINY_DAM_BREAK.replace('name = "corner"', f"name = {name!r}".replace("'", '"')
                                  .replace("\n", "\\n"))
    error = error_of(text)
    assert error.path == "probes.1.name"


@pytest.mark.parametrize("content, message", [
    (b"\xff\xfe[case]\n", "not UTF-8"),
    (b"a=" + b"[" * 100000, "too deeply"),
    (b"[case]\nspacing = " + b"1" * 5000, "cannot be read"),
])
def test_unreadable_case_files_are_case_errors(tmp_path, content, message):
    from particleflow.io.case_file import load_case

    path = tmp_path / "case.toml"
    path.write_bytes(content)
    with pytest.raises(CaseError, match=message):
        load_case(path)


@pytest.mark.parametrize("overrides", [["time.dt=1e-300"], ["time.end=1e300", "time.dt=1e-6"]])
def test_a_run_of_more_than_a_billion_steps_is_refused(overrides):
    from cases import TINY_DAM_BREAK

    error = error_of(TINY_DAM_BREAK, overrides)
    assert error.path == "time.dt" and "steps" in error.message


def test_a_huge_value_is_shown_cut_short():
    from cases import TINY_DAM_BREAK

    error = error_of(TINY_DAM_BREAK, ["time.end=" + "[" * 5000])
    assert len(str(error)) < 300


@pytest.mark.parametrize("overrides", [
    ["motion.type=harmonic", "motion.amplitude=1e300"],
    ["motion.type=harmonic", "motion.omega=1e300"],
    ["motion.type=harmonic", "motion.amplitude=0.5", "motion.omega=100"],
])
def test_a_motion_that_would_tear_the_tank_away_is_refused(overrides):
    from cases import TINY_DAM_BREAK

    assert error_of(TINY_DAM_BREAK, overrides).path == "motion"


def test_a_case_too_big_for_the_machine_is_refused_with_both_numbers():
    from cases import TINY_DAM_BREAK
    from particleflow.io.case_file import build_simulation, case_from_text, check_memory

    huge = ["geometry.tank.width=100.0", "geometry.tank.height=100.0", "case.spacing=0.01",
            "geometry.blocks.0.size=[0.2, 0.2]"]
    case = case_from_text(TINY_DAM_BREAK, huge)
    refusal = r"100,\d{3},\d{3} particles need about .* GB; .* GB is available"
    with pytest.raises(CaseError, match=refusal):
        build_simulation(case)
    # the setting raises the cap (the check alone: this case is not built here)
    check_memory(case_from_text(TINY_DAM_BREAK, huge + ["health.memory_fraction=100"]).values, 3)
