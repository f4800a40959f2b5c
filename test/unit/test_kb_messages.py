"""Conversion between the messages and the core values (no master: messages are plain classes)."""
import pytest

pytest.importorskip("farmbot_rosplan.msg", reason="needs the catkin build (generated messages)")

from farmbot_rosplan import msg as fm  # noqa: E402
from farmbot_rosplan.dispatch import ActionFeedback, DispatchAction, FeedbackStatus  # noqa: E402
from farmbot_rosplan.errors import KnowledgeError  # noqa: E402
from farmbot_rosplan.kb import (Comparison, Expression, ExprToken, Inequality, ItemKind, KnowledgeItem,  # noqa: E402
                                fact, function, instance, metric)
from farmbot_rosplan.paths import PDDL_DIR  # noqa: E402
from farmbot_rosplan.ros import convert  # noqa: E402


@pytest.fixture(scope="module")
def cost_domain():
    from farmbot_rosplan.pddl.reader import load_domain
    return load_domain(PDDL_DIR / "domain-cost.pddl")


@pytest.mark.parametrize("item", [
    instance("pos1", "position"),
    fact("plant-at", "pos1", "rose", keys=["x", "p"]),
    fact("need-water", "pos1", "rose", negated=True, keys=["x", "p"]),
    function("move-distance", "a", "b", value=12.5, assign_op=1, keys=["x", "y"]),
    metric("minimize", "total-cost"),
    KnowledgeItem(ItemKind.INEQUALITY, inequality=Inequality(
        Comparison.LESSEQ, Expression((ExprToken("operator", op="+"), ExprToken("function", function="f", args=("a",)),
                                       ExprToken("constant", constant=2.0))), Expression.constant(3))),
])
def test_items_survive_the_message_round_trip(item):
    assert convert.item_from_msg(convert.item_to_msg(item)) == item


def test_message_fields_follow_rosplan():
    msg = convert.item_to_msg(fact("plant-at", "pos1", "rose", keys=["x", "p"]))
    assert msg.knowledge_type == fm.KnowledgeItem.FACT
    assert msg.attribute_name == "plant-at"
    assert [(kv.key, kv.value) for kv in msg.values] == [("x", "pos1"), ("p", "rose")]
    names = convert.item_to_msg(metric("minimize", "total-cost"))
    assert names.optimization == "minimize" and names.expr.tokens[0].function.name == "total-cost"


def test_an_unknown_knowledge_type_says_so():
    with pytest.raises(KnowledgeError, match="knowledge_type 7"):
        convert.item_from_msg(fm.KnowledgeItem(knowledge_type=7))


def test_every_operator_survives_domain_operator_details(cost_domain):
    constants = {c.name: c.type for c in cost_domain.constants}
    for op in cost_domain.operators:
        msg = convert.operator_to_msg(op, constants)
        back = convert.operator_from_msg(msg)
        assert back.name == op.name and back.parameters == op.parameters
        assert set(back.precondition) == set(op.precondition)
        assert set(back.add_effects) == set(op.add_effects) and set(back.del_effects) == set(op.del_effects)
        assert back.numeric_effects == op.numeric_effects


def test_move_details_have_the_rosplan_layout(cost_domain):
    msg = convert.operator_to_msg(cost_domain.operator("move"), {})
    assert [(kv.key, kv.value) for kv in msg.formula.typed_parameters] == [("x", "position"), ("y", "position")]
    assert [f.name for f in msg.at_start_simple_condition] == ["farmbot-at"]
    assert [f.name for f in msg.at_start_neg_condition] == ["="]
    assert [f.name for f in msg.at_end_add_effects] == ["farmbot-at"]
    [assign] = msg.at_end_assign_effects
    assert assign.assign_type == fm.DomainAssignment.INCREASE and assign.LHS.name == "total-cost"
    assert assign.RHS.tokens[0].function.name == "move-distance"


def test_dispatch_and_feedback_round_trip():
    action = DispatchAction(3, 1, "water_plant", (("x", "posa"), ("p", "a")), duration=1.0, dispatch_time=2.0)
    assert convert.dispatch_from_msg(convert.dispatch_to_msg(action)) == action
    fb = ActionFeedback(3, 1, FeedbackStatus.ACTION_FAILED, (("reason", "nozzle clogged"),))
    msg = convert.feedback_to_msg(fb)
    assert msg.status == fm.ActionFeedback.ACTION_FAILED == 10
    assert convert.feedback_from_msg(msg) == fb
    assert convert.feedback_from_msg(fm.ActionFeedback(status=99)) is None


def test_feedback_constants_are_rosplans():
    assert (fm.ActionFeedback.ACTION_PRECONDITION_FALSE, fm.ActionFeedback.ACTION_ENABLED,
            fm.ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE, fm.ActionFeedback.ACTION_FAILED) == (0, 1, 2, 10)
    for status in FeedbackStatus:
        assert getattr(fm.ActionFeedback, status.name) == status.value


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_a_message_with_a_non_finite_value_is_refused_at_conversion(value):
    """The KB's update services convert first and answer a KnowledgeError with its reason."""
    msg = convert.item_to_msg(function("total-cost", value=1.0))
    msg.function_value = value
    with pytest.raises(KnowledgeError, match="not a finite number"):
        convert.item_from_msg(msg)
