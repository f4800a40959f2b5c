"""Issue 21: the numeric domain's operators through ROSPlan's messages (ros/convert.py) and back,
without a master: numeric effects whose value is an arithmetic expression (water_plant's deficit)
and numeric conditions (ROSPlan #84 leaves them out of its operator details)."""
from dataclasses import replace

import pytest

pytest.importorskip("farmbot_rosplan.msg", reason="needs the catkin build (generated messages)")
from farmbot_rosplan import msg as fm  # noqa: E402
from farmbot_rosplan.errors import KnowledgeError  # noqa: E402
from farmbot_rosplan.garden.numeric import numeric_domain  # noqa: E402
from farmbot_rosplan.pddl.model import Expression, FunctionTerm  # noqa: E402
from farmbot_rosplan.ros import convert  # noqa: E402


@pytest.fixture(scope="module")
def domain():
    return numeric_domain()


def test_every_numeric_operator_goes_through_its_message_and_back_unchanged(domain):
    constants = {c.name: c.type for c in domain.constants}
    for op in domain.operators:
        back = convert.operator_from_msg(convert.operator_to_msg(op, constants))
        # the message keeps positive and negative conditions apart: the conjunction's order changes
        assert set(back.precondition) == set(op.precondition), op.name
        assert replace(back, precondition=op.precondition) == op, op.name


def test_water_plant_carries_its_deficit_and_its_conditions_as_rosplan_writes_them(domain):
    op = domain.operator("water_plant")
    msg = convert.operator_to_msg(op, {c.name: c.type for c in domain.constants})
    used = next(a for a in msg.at_end_assign_effects if a.LHS.name == "water-used")
    assert used.assign_type == fm.DomainAssignment.INCREASE
    # prefix: * - (target ?p) (moisture ?p) (ml-per-percent ?p), each function keyed by its parameter
    kinds = [(t.expr_type, t.op if t.expr_type == fm.ExprBase.OPERATOR else t.function.name) for t in used.RHS.tokens]
    assert kinds == [(fm.ExprBase.OPERATOR, fm.ExprBase.MUL), (fm.ExprBase.OPERATOR, fm.ExprBase.SUB),
                     (fm.ExprBase.FUNCTION, "target"), (fm.ExprBase.FUNCTION, "moisture"),
                     (fm.ExprBase.FUNCTION, "ml-per-percent")]
    assert [(p.key, p.value) for p in used.RHS.tokens[2].function.typed_parameters] == [("p", "plant")]
    comparisons = [(c.comparison_type, c.LHS.tokens[0].function.name, c.RHS.tokens[0].function.name)
                   for c in msg.at_start_comparison]
    assert comparisons == [(fm.DomainInequality.LESS, "moisture", "target"),
                           (fm.DomainInequality.LESSEQ, "target", "maximum")]


def test_nary_sums_unary_minus_and_constants_round_trip():
    value = Expression("+", (FunctionTerm("a", ("x",)), Expression("-", (2.5,)), FunctionTerm("b")))
    back = convert.domain_expr_from_msg(convert.domain_expr_to_msg(value, {"x": "plant"}), "test")
    assert back == Expression("+", (Expression("+", (FunctionTerm("a", ("x",)), Expression("-", (2.5,)))),
                                    FunctionTerm("b")))
    assert convert.domain_expr_from_msg(convert.domain_expr_to_msg(7.0, {}), "test") == 7.0


def test_a_malformed_expression_is_refused_naming_where():
    short = fm.ExprComposite([fm.ExprBase(expr_type=fm.ExprBase.OPERATOR, op=fm.ExprBase.ADD),
                              fm.ExprBase(expr_type=fm.ExprBase.CONSTANT, constant=1.0)])
    with pytest.raises(KnowledgeError, match="op water_plant: the numeric expression ends before its operands"):
        convert.domain_expr_from_msg(short, "op water_plant")
    extra = fm.ExprComposite([fm.ExprBase(expr_type=fm.ExprBase.CONSTANT, constant=1.0)] * 2)
    with pytest.raises(KnowledgeError, match="1 token"):
        convert.domain_expr_from_msg(extra, "here")
