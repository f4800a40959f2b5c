"""Issue 21: the KB keeps numeric goals (ROSPlan and PlanSys2 #261 drop them). An INEQUALITY goal
``(>= (moisture plant3) 60)`` is listed by state/goals, written into the problem the planner gets,
checked by goal_achieved, removed, kept by the farm store's JSON, and refused when it names what the
domain does not have. A negative or non-finite amount is refused by the KB."""
import math

import pytest

from farmbot_rosplan.errors import KnowledgeError
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.garden.numeric import numeric_domain, numeric_watering_problem
from farmbot_rosplan.kb.items import Comparison, Expression, ExprToken, Inequality, ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.kb.items import function
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase
from farmbot_rosplan.pddl.reader import load_problem
from farmbot_rosplan.store.codec import problem_from_json, problem_to_json


@pytest.fixture
def kb():
    garden = load_garden("small")
    domain = numeric_domain()
    base = KnowledgeBase(domain)
    base.load_problem(numeric_watering_problem(garden, {p: 40.0 for p in garden.position_names}, domain=domain))
    return base


def moist_at_least(plant, value):
    return KnowledgeItem(ItemKind.INEQUALITY, inequality=Inequality(
        Comparison.GREATEREQ, Expression.function("moisture", (plant,)), Expression.constant(value)))


def test_a_numeric_goal_is_kept_written_checked_and_removed(kb, tmp_path):
    for item in kb.goals():                           # only the numeric goal, to see goal_achieved follow it
        kb.update(UpdateKind.REMOVE_GOAL, item)
    kb.update(UpdateKind.ADD_GOAL, moist_at_least("plant3", 60))
    kb.update(UpdateKind.ADD_GOAL, moist_at_least("plant3", 60))     # twice: one goal
    goals = kb.goals()
    assert [g.kind for g in goals] == [ItemKind.INEQUALITY]
    assert goals[0].inequality == moist_at_least("plant3", 60).inequality
    text = kb.problem_text()
    assert "(>= (moisture plant3) 60)" in text
    (tmp_path / "p.pddl").write_text(text)
    assert load_problem(tmp_path / "p.pddl", kb.domain).numeric_goal == kb.to_problem().numeric_goal
    assert not kb.goal_achieved()
    kb.update(UpdateKind.ADD_KNOWLEDGE, function("moisture", "plant3", value=61.5))
    assert kb.goal_achieved()
    kb.update(UpdateKind.REMOVE_GOAL, moist_at_least("plant3", 60))
    assert kb.goals() == () and "moisture plant3) 60" not in kb.problem_text()


def test_an_arithmetic_goal_survives_the_store(kb):
    deficit = Expression((ExprToken("operator", op="*"), ExprToken("operator", op="-"),
                          ExprToken("function", function="target", args=("plant1",)),
                          ExprToken("function", function="moisture", args=("plant1",)),
                          ExprToken("function", function="ml-per-percent", args=("plant1",))))
    kb.update(UpdateKind.ADD_GOAL, KnowledgeItem(ItemKind.INEQUALITY, inequality=Inequality(
        Comparison.LESSEQ, deficit, Expression.constant(50))))
    stored = problem_from_json(problem_to_json(kb.to_problem()))
    assert stored == kb.to_problem()
    again = KnowledgeBase(kb.domain)
    again.restore(stored)
    assert again.goals() == kb.goals()
    assert "(<= (* (- (target plant1) (moisture plant1)) (ml-per-percent plant1)) 50)" in again.problem_text()
    # the KB's own JSON for the store, and an older store without numeric goals
    assert "numeric_goal" in kb.state_json()
    assert "numeric_goal" not in problem_to_json(numeric_watering_problem(load_garden("small"),
                                                                          {p: 40.0 for p in load_garden("small").position_names}))


def test_a_numeric_goal_over_what_the_domain_lacks_is_refused(kb):
    with pytest.raises(KnowledgeError, match="sunshine"):
        kb.update(UpdateKind.ADD_GOAL, KnowledgeItem(ItemKind.INEQUALITY, inequality=Inequality(
            Comparison.GREATER, Expression.function("sunshine", ("plant1",)), Expression.constant(1))))
    with pytest.raises(KnowledgeError, match="needs its inequality"):
        kb.update(UpdateKind.ADD_GOAL, KnowledgeItem(ItemKind.INEQUALITY))
    assert all(g.kind == ItemKind.FACT for g in kb.goals())


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_a_negative_or_non_finite_amount_is_refused(kb, value):
    with pytest.raises(KnowledgeError):
        kb.update(UpdateKind.ADD_KNOWLEDGE, function("moisture", "plant1", value=value))
    assert kb.function_value("moisture", ("plant1",)) == 40.0
