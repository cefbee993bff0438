"""The model presets: the paper's scheme by one name, the defaults for the rest."""

import pytest

from particleflow.core.errors import CaseError
from particleflow.io.case_file import build_simulation, case_from_text
from particleflow.models import DEFAULTS, PAPER, PRESETS, preset_entry, preset_name

from cases import COARSE_TANK


def test_the_paper_preset_runs_the_papers_models_exactly_as_named():
    sim = build_simulation(case_from_text(COARSE_TANK + '\n[scheme]\npreset = "paper"\n'))
    for family, entry in PAPER.items():
        model = sim.components[family]
        assert model.name == preset_name(entry), family
        for key, value in preset_entry(entry).items():
            assert key == "type" or getattr(model, key) == value, (family, key)
    assert sim.components["source"].gamma == 0.01
    assert sim.components["source"].near_surface == "correct"
    # the paper's collision: every pair along its own direction, every fluid particle
    assert sim.components["collision"].wall_normal == "pair"
    assert sim.components["collision"].wall_colliders == "all"


def test_a_case_without_a_preset_gets_the_defaults_and_a_named_model_wins():
    sim = build_simulation(case_from_text(COARSE_TANK))
    for family, entry in DEFAULTS.items():
        model = sim.components[family]
        assert model.name == preset_name(entry), family
        for key, value in preset_entry(entry).items():
            assert key == "type" or getattr(model, key) == value, (family, key)
    named = case_from_text(COARSE_TANK + '\n[scheme]\npreset = "paper"\n'
                           '[components.gradient]\ntype = "wendland-pair"\n')
    assert named.values["components"]["gradient"]["type"] == "wendland-pair"
    assert named.values["components"]["free_surface"]["type"] == preset_name(PAPER["free_surface"])


def test_an_unknown_preset_lists_the_known_ones():
    with pytest.raises(CaseError, match="known: " + ", ".join(PRESETS)):
        case_from_text(COARSE_TANK + '\n[scheme]\npreset = "papers"\n')
