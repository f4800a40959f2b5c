"""The PDDL values check themselves; the writer's format; the plan model."""
import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import (Atom, Domain, FunctionTerm, Literal, NumericEffect, Operator, Problem,
                                        Signature, TypedName)
from farmbot_rosplan.pddl.plan import Plan, PlanAction, move_cost
from farmbot_rosplan.pddl.writer import format_domain, format_number, format_problem

POS = "position"


def tiny_domain(**changes) -> Domain:
    values = dict(
        name="tiny",
        requirements=(":strips", ":typing", ":negative-preconditions", ":equality", ":action-costs"),
        types=(TypedName(POS, "object"), TypedName("tool", "object")),
        constants=(TypedName("dock", POS), TypedName("nozzle", "tool")),
        predicates=(Signature("at", (TypedName("x", POS),)), Signature("holding", (TypedName("t", "tool"),))),
        functions=(Signature("dist", (TypedName("x", POS), TypedName("y", POS))), Signature("total-cost")),
        operators=(Operator(
            "move", (TypedName("x", POS), TypedName("y", POS)),
            precondition=(Literal(Atom("=", ("x", "y")), True), Literal(Atom("at", ("x",))),
                          Literal(Atom("holding", ("nozzle",)), True)),
            add_effects=(Atom("at", ("y",)),), del_effects=(Atom("at", ("x",)),),
            numeric_effects=(NumericEffect("increase", FunctionTerm("total-cost"), FunctionTerm("dist", ("x", "y"))),),
        ),),
    )
    values.update(changes)
    return Domain(**values)


def test_ground_substitutes_parameters_not_constants():
    op = tiny_domain().operator("MOVE")
    g = op.ground(["Dock", "p1"])
    assert g.args == ("dock", "p1")
    assert g.precondition[0] == Literal(Atom("=", ("dock", "p1")), True)
    assert Literal(Atom("holding", ("nozzle",)), True) in g.precondition
    assert g.numeric_effects[0].value == FunctionTerm("dist", ("dock", "p1"))
    with pytest.raises(PddlError, match="takes 2 arguments"):
        op.ground(["dock"])


def test_domain_lookups_and_subtypes():
    d = tiny_domain(types=(TypedName(POS, "object"), TypedName("tool", "object"), TypedName("bed", POS)))
    assert d.is_subtype("bed", POS) and d.is_subtype("bed", "object") and not d.is_subtype(POS, "bed")
    assert d.predicate("at").arity == 1
    with pytest.raises(PddlError, match="no operator fly"):
        d.operator("fly")
    with pytest.raises(PddlError, match="no predicate"):
        d.predicate("nope")


@pytest.mark.parametrize("change,message", [
    (dict(name="Tiny"), "lower-case"),
    (dict(types=(TypedName(POS, "thing"),)), "unknown supertype"),
    (dict(constants=(TypedName("dock", "ship"),)), "unknown type ship"),
    (dict(operators=(Operator("jump", (), add_effects=(Atom("flying", ()),)),)), "unknown predicate flying"),
    (dict(operators=(Operator("jump", (TypedName("x", POS),), add_effects=(Atom("at", ("x", "x")),)),)),
     "takes 1 arguments"),
    (dict(operators=(Operator("jump", (), add_effects=(Atom("at", ("z",)),)),)), "neither a parameter nor a constant"),
    (dict(operators=(Operator("jump", (TypedName("t", "tool"),), add_effects=(Atom("at", ("t",)),)),)),
     "wants a position"),
    (dict(requirements=("strips",)), "must start with ':'"),
])
def test_domain_checked_when_built(change, message):
    with pytest.raises(PddlError, match=message):
        tiny_domain(**change)


def test_values_checked_when_built():
    with pytest.raises(PddlError):
        Atom("At", ("x",))
    with pytest.raises(PddlError):
        Atom("at", ("?x",))
    with pytest.raises(PddlError):
        Atom("=", ("a",))
    with pytest.raises(PddlError):
        NumericEffect("multiply", FunctionTerm("total-cost"), 1)
    with pytest.raises(PddlError):
        Operator("op", (TypedName("x"), TypedName("x")))
    with pytest.raises(PddlError, match="declared twice"):
        Problem("p", "tiny", objects=(TypedName("a", POS), TypedName("a", POS)))
    with pytest.raises(PddlError, match="given two values"):
        Problem("p", "tiny", functions=((FunctionTerm("total-cost"), 0), (FunctionTerm("total-cost"), 1)))
    with pytest.raises(PddlError, match="not a number"):
        Problem("p", "tiny", functions=((FunctionTerm("total-cost"), "0"),))


def test_problem_normalised_and_checked():
    d = tiny_domain()
    p = Problem("p", "tiny", objects=(TypedName("a", POS), TypedName("t2", "tool"), TypedName("b", POS)),
                init=[Atom("at", ("a",))],
                functions=((FunctionTerm("dist", ("b", "a")), 2), (FunctionTerm("dist", ("a", "b")), 2.0)),
                goal=[Literal(Atom("at", ("b",)))], metric=("minimize", FunctionTerm("total-cost")))
    assert [o.name for o in p.objects] == ["a", "b", "t2"]  # grouped by type
    assert [t.args for t, _ in p.functions] == [("a", "b"), ("b", "a")]  # sorted
    p.check(d)
    bad = Problem("p", "tiny", objects=(TypedName("a", POS),), init=[Atom("holding", ("a",))])
    with pytest.raises(PddlError, match="a is a position, \\?t wants a tool"):
        bad.check(d)
    with pytest.raises(PddlError, match="repeats a constant"):
        Problem("p", "tiny", objects=(TypedName("dock", POS),)).check(d)
    with pytest.raises(PddlError, match="unknown object c"):
        Problem("p", "tiny", goal=[Literal(Atom("at", ("c",)))]).check(d)


def test_writer_format():
    d = tiny_domain()
    p = Problem("p", "tiny", objects=(TypedName("a", POS), TypedName("b", POS)), init=[Atom("at", ("a",))],
                functions=((FunctionTerm("dist", ("a", "b")), 3.0), (FunctionTerm("dist", ("b", "a")), 2.5),
                           (FunctionTerm("total-cost"), 0)),
                goal=[Literal(Atom("at", ("b",))), Literal(Atom("at", ("a",)), True)],
                metric=("minimize", FunctionTerm("total-cost")))
    text = format_problem(p, d)
    assert "    a b - position\n" in text and "dock" not in text
    assert "(= (dist a b) 3)" in text and "(= (dist b a) 2.5)" in text and "(= (total-cost) 0)" in text
    assert "  (:goal (and\n    (at b)\n    (not (at a))\n  ))\n" in text
    assert "(:metric minimize (total-cost))" in text
    assert format_number(7.0) == "7" and format_number(0.25) == "0.25"
    empty = format_problem(Problem("q", "tiny"), d)
    assert "(:goal (and))" in empty and ":metric" not in empty
    dom = format_domain(d)
    assert "(:action move\n    :parameters (?x ?y - position)" in dom
    assert "(not (= ?x ?y))" in dom and "(increase (total-cost) (dist ?x ?y))" in dom
    assert "(not (holding nozzle))" in dom


def test_domain_read_from_text_when_it_has_no_file(tmp_path):
    """load_problem works for a Domain built in memory (written and re-read through tarski)."""
    pytest.importorskip("tarski")
    from farmbot_rosplan.pddl.reader import load_problem

    d = tiny_domain()
    p = Problem("p", "tiny", objects=(TypedName("a", POS),), init=[Atom("at", ("a",))],
                functions=((FunctionTerm("dist", ("a", "dock")), 4), (FunctionTerm("dist", ("dock", "a")), 4),
                           (FunctionTerm("total-cost"), 0)),
                goal=[Literal(Atom("at", ("dock",)))], metric=("minimize", FunctionTerm("total-cost")))
    path = tmp_path / "p.pddl"
    path.write_text(format_problem(p, d))
    assert load_problem(path, d) == p


def test_plan_text_and_move_cost():
    plan = Plan.from_steps([("MOVE", "home", "Position1"), ("water_plant", "position1", "plant1"),
                            ("move", "position1", "home")])
    assert plan.to_text() == "(move home position1)\n(water_plant position1 plant1)\n(move position1 home)\n"
    assert len(plan) == 3 and plan.actions[0] == PlanAction("move", ("home", "position1"))
    table = {("home", "position1"): 5, ("position1", "home"): 7}
    assert move_cost(plan, lambda a, b: table[(a, b)]) == 12
    with pytest.raises(PddlError):
        Plan((("move", "a", "b"),))
    with pytest.raises(PddlError):
        PlanAction("move", ("a b",))
    with pytest.raises(PddlError, match="two positions"):
        move_cost(Plan.from_steps([("move", "a")]), lambda a, b: 1)


def test_real_domain_values_hashable():
    pytest.importorskip("tarski")
    from farmbot_rosplan.pddl.reader import load_domain

    d = load_domain(paths.domain_path("cost"))
    assert hash(d) == hash(load_domain(paths.domain_path("cost")))
    assert {d.operator("move").ground(["home", "posa"])}


def test_route_of_a_plan_is_the_first_origin_then_each_destination():
    from farmbot_rosplan.pddl.plan import Plan, route_of

    plan = Plan.from_steps([("move", "home", "weederpos"), ("pick_up_tool", "weederpos", "weeder"),
                            ("move", "weederpos", "position1"), ("remove_weed", "position1")])
    assert route_of(plan) == ("home", "weederpos", "position1")
    assert route_of(Plan.from_steps([("remove_weed", "position1")])) == ()
