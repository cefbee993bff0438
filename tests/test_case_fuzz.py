"""Fuzzing the case-file loader: random mutations of valid case files give a clear CaseError
or a valid case, never a traceback."""

from __future__ import annotations

import copy
import math
import re
import tomllib

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from particleflow.core.errors import CaseError
from particleflow.io.case_file import TOP_LEVEL, Case, case_from_text, validate

from cases import EXAMPLES, TINY_DAM_BREAK

BASES = [tomllib.loads(TINY_DAM_BREAK),
         tomllib.loads((EXAMPLES / "sloshing_coarse.toml").read_text()),
         tomllib.loads((EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml").read_text())]

scalars = st.one_of(
    st.none().map(lambda _: "text"), st.booleans(), st.integers(-10**12, 10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.sampled_from([0, 0.0, -1.0, 1e300, -1e-300, math.nan, math.inf, "", "nonsingular"]))
values = st.one_of(scalars, st.lists(scalars, max_size=4),
                   st.dictionaries(st.text(max_size=6), scalars, max_size=3))


def _places(node, path=()):
    """Every (container, key) in a parsed TOML document."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield node, key
            yield from _places(value, path + (key,))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield node, index
            yield from _places(value, path + (index,))


@st.composite
def mutated(draw):
    raw = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 4))):
        places = list(_places(raw))
        container, key = draw(st.sampled_from(places))
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "replace":
            container[key] = draw(values)
        elif action == "delete":
            del container[key]
        elif isinstance(container, dict):
            container[draw(st.text(min_size=1, max_size=8))] = draw(values)
        else:
            container.append(draw(values))
    return raw


def _accepts_or_refuses_clearly(load, keys=()) -> None:
    """A Case, or a CaseError whose message says what is wrong and whose path names the field:
    a dotted path starting at a section of the case file (or at one of ``keys``, the top-level
    names the input itself used), or no path for an error of the whole file."""
    try:
        case = load()
    except CaseError as error:
        assert error.message.strip()
        assert str(error) == (f"{error.path}: {error.message}" if error.path else error.message)
        head = re.split(r"[.\[]", error.path, maxsplit=1)[0]
        given = [str(k) for k in keys if str(k)]
        assert (error.path == "" or head in TOP_LEVEL
                or any(error.path.startswith(k) or head == re.split(r"[.\[]", k, maxsplit=1)[0]
                       for k in given)), \
            error.path
        return
    assert isinstance(case, Case)


def _top_keys(text: str):
    try:
        return tomllib.loads(text).keys()
    except tomllib.TOMLDecodeError:
        return ()


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(raw=mutated())
@example(
    raw={'case': {'name': 'tiny_dam_break', 'spacing': 0.0146},
     'time': {'dt': 0.0005, 'end': 0.5},
     'geometry': {'tank': {'width': 2.6246319768989812e+306, 'height': 0.438},
      'blocks': [{'origin': [0.0, 0.0], 'size': [0.146, 0.292]}]},
     'probes': [{'type': 'extent', 'name': 'front', 'axis': 0},
      {'type': 'pressure', 'name': 'corner', 'position': [0.0, 0.0146]}],
     'output': {'every': 0.05, 'progress_every': 0.0}},
).via('discovered failure')
@example(
    raw={'case': {'name': 'tiny_dam_break', 'spacing': 0.0146},
     'time': {'dt': 0.0005, 'end': 0.5},
     'geometry': {'tank': {'width': 0.584, 'height': 0.438},
      'blocks': [{'origin': [0.0, 0.0], 'size': [0.146, 0.292]}]},
     'probes': [{'type': 'extent', 'name': 'front', 'axis': 0},
      {'type': [], 'name': 'corner', 'position': [0.0, 0.0146]}],
     'output': {'every': 0.05, 'progress_every': 0.0}},
).via('discovered failure')
def test_mutated_case_tables_give_a_case_or_a_case_error(raw):
    _accepts_or_refuses_clearly(lambda: validate(raw), raw.keys())


@settings(max_examples=150, deadline=None)
@given(cut=st.integers(0, len(TINY_DAM_BREAK)), garbage=st.text(max_size=20))
def test_garbage_in_the_text_gives_a_case_or_a_case_error(cut, garbage):
    text = TINY_DAM_BREAK[:cut] + garbage + TINY_DAM_BREAK[cut:]
    _accepts_or_refuses_clearly(lambda: case_from_text(text), _top_keys(text))


@settings(max_examples=100, deadline=None)
@given(path=st.text(max_size=20), value=st.text(max_size=12))
def test_any_override_gives_a_case_or_a_case_error(path, value):
    _accepts_or_refuses_clearly(lambda: case_from_text(TINY_DAM_BREAK, [f"{path}={value}"]),
                                [f"{path}={value}".split("=", 1)[0].strip(), f"{path}={value}"])
