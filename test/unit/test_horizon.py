"""(horizon), the processes domain's time to a plant's next visit (issue 21): the APP controller
writes, before each transition, the garden's seconds since that transition last began."""
import pytest

from farmbot_rosplan.app.controller import AppController, ControllerConfig, KbKnowledge
from farmbot_rosplan.app.loader import load_program
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.garden.generator import initial_world_problem
from farmbot_rosplan.garden.numeric import DEFAULT_HORIZON_S
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan import paths

from test_app_controller import FARM, World, empty


def test_each_transition_is_told_the_time_since_it_last_began():
    world = World(facts=[empty()])    # each transition: a move of 2 device-s and a watering of 1 s
    seen = []
    world.set_value = lambda name, value: seen.append((name, value)) or True
    report = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=9)).run()
    assert report.completed, report.stop_reason
    assert report.sequence == ("d0", "d1", "d2", "d3", "d4", "d1", "d2", "d3", "d4")
    # the first round takes 3 device-s a transition; in the second the goals already hold (World keeps
    # its facts): 0 s each. d0 starts at 0 (nothing measured: nothing written), d1 at 3 (3 s since the
    # run began), d2 at 6, d3 at 9, d4 at 12; then d1 at 15 (12 s after its last start), d2 at 15
    # (9 s after 6), d3 at 15 (6 s), d4 at 15 (3 s)
    assert [t.exec_device for t in report.transitions] == [3.0] * 5 + [0.0] * 4
    assert seen == [("horizon", v) for v in (3.0, 6.0, 9.0, 12.0, 12.0, 9.0, 6.0, 3.0)]


def test_a_port_without_numbers_gets_none():
    world = World(facts=[empty()])
    report = AppController(load_program(FARM), world, world, world, ControllerConfig(transitions=3)).run()
    assert report.completed, report.stop_reason      # World has no set_value: nothing is written


@pytest.mark.parametrize("kind, kept", [("processes", True), ("numeric", False)])
def test_the_kb_port_writes_horizon_only_where_the_domain_has_it(kind, kept):
    pytest.importorskip("tarski")
    domain = load_domain(paths.domain_path(kind))
    kb = KnowledgeBase(domain)
    kb.load_problem(initial_world_problem(load_garden("small"), domain))
    port = KbKnowledge(kb)
    assert port.set_value("horizon", 1234.0) is kept
    assert kb.function_value("horizon") == (1234.0 if kept else None)
    if kept:
        assert DEFAULT_HORIZON_S == 500.0


def test_the_kb_refuses_a_negative_horizon_naming_it():
    pytest.importorskip("tarski")
    from farmbot_rosplan.errors import KnowledgeError

    domain = load_domain(paths.domain_path("processes"))
    kb = KnowledgeBase(domain)
    kb.load_problem(initial_world_problem(load_garden("small"), domain))
    with pytest.raises(KnowledgeError, match=r"\(horizon\) = -5: an amount cannot be negative"):
        KbKnowledge(kb).set_value("horizon", -5.0)
    assert kb.function_value("horizon") == DEFAULT_HORIZON_S
