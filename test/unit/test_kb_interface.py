"""The one knowledge-base contract (kb.KnowledgeInterface).

The core KnowledgeBase and the ROS client KnowledgeServiceClient must both
offer every method of the Protocol with the same parameters: a drift in
either one, or in the Protocol, fails here. And the KB's users (the
dispatcher, the action-interface base, the APP's knowledge port, problem
generation) must need nothing beyond the Protocol: they run here on a KB
that offers only its methods.
"""
import inspect

import pytest

from farmbot_rosplan.app.controller import KbKnowledge
from farmbot_rosplan.app.model import Proposition
from farmbot_rosplan.dispatch import DispatchStatus, SimpleDispatcher, SimulatedActionInterface, parse_plan
from farmbot_rosplan.kb import KnowledgeBase, KnowledgeInterface, fact
from farmbot_rosplan.kb.problem import ProblemGenerator
from farmbot_rosplan.pddl.plan import Plan

#: written out, so that a method dropped from the Protocol fails too
METHODS = ("apply_effects", "clear", "functions", "goals", "instances", "metric", "operator", "operator_names",
           "problem_text", "propositions", "query", "reset", "update", "update_array")


def protocol_methods():
    return sorted(name for name, value in vars(KnowledgeInterface).items()
                  if callable(value) and not name.startswith("_"))


def parameters(function):
    """(name, kind, default) of each parameter but self: annotations may differ in spelling."""
    params = list(inspect.signature(function).parameters.values())[1:]
    return [(p.name, p.kind, p.default) for p in params]


def test_the_protocol_has_the_methods_its_users_need():
    assert protocol_methods() == sorted(METHODS)


def check_implements(cls):
    missing = [m for m in protocol_methods() if not callable(getattr(cls, m, None))]
    assert not missing, f"{cls.__name__} lacks {missing}"
    for name in protocol_methods():
        assert parameters(getattr(cls, name)) == parameters(getattr(KnowledgeInterface, name)), \
            f"{cls.__name__}.{name} has other parameters than KnowledgeInterface.{name}"


def test_the_core_knowledge_base_implements_the_protocol(kb):
    check_implements(KnowledgeBase)
    assert isinstance(kb, KnowledgeInterface)


def test_the_ros_client_implements_the_protocol():
    pytest.importorskip("farmbot_rosplan.msg", reason="needs the catkin build (generated messages)")
    from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
    check_implements(KnowledgeServiceClient)
    assert isinstance(KnowledgeServiceClient(), KnowledgeInterface)   # no call is made: no master needed


class OnlyProtocol:
    """A KB that offers the Protocol's methods and nothing else."""

    def __init__(self, kb):
        self._kb = kb

    def __getattr__(self, name):
        if name not in METHODS:
            raise AttributeError(f"{name!r} is not in KnowledgeInterface")
        return getattr(self._kb, name)


def test_the_users_of_the_kb_need_only_the_protocol(kb, domain):
    only = OnlyProtocol(kb)
    steps = [("move", "home", "weederpos"), ("put_down_tool", "weederpos", "weeder", "weederrack")]
    actions = parse_plan(Plan.from_steps(steps), only)
    interface = SimulatedActionInterface(frozenset({"move", "put_down_tool"}))
    feedback = []

    def run(action):
        interface.handle(action, only, lambda fb: (feedback.append(fb), dispatcher.on_feedback(fb)))

    dispatcher = SimpleDispatcher(only, run, feedback.append)
    result = dispatcher.dispatch(actions)
    assert result.status == DispatchStatus.COMPLETED, result.message
    assert kb.query([fact("farmbot-at", "weederpos")]).all_true

    knowledge = KbKnowledge(only)
    goal = Proposition("farmbot-at", (("x", "home"),))
    assert knowledge.false_of([goal]) == (goal,)
    knowledge.set_goals([goal])
    assert [str(g) for g in kb.goals()] == ["(farmbot-at home)"]
    assert "(farmbot-at home)" in ProblemGenerator(domain, only).generate()
    assert only.problem_text("p") == kb.problem_text("p")
