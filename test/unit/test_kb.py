"""The knowledge base core: ROSPlan's semantics, refusals with reasons, atomic updates."""
import re

import pytest

from farmbot_rosplan.errors import KnowledgeError
from farmbot_rosplan.kb import (AssignOp, Comparison, Expression, Inequality, ItemKind, KnowledgeBase,
                                KnowledgeItem, UpdateKind, fact, function, instance, metric)
from farmbot_rosplan.pddl.model import (Atom, Domain, FunctionTerm, Literal, NumericEffect, Operator, Problem,
                                        Signature, TypedName)
from farmbot_rosplan.paths import PDDL_DIR

ADD, REMOVE = UpdateKind.ADD_KNOWLEDGE, UpdateKind.REMOVE_KNOWLEDGE


def tiny_domain():
    """position/plant (+ a subtype bed-position), one constant, facts and functions."""
    move = Operator(
        "move", (TypedName("x", "position"), TypedName("y", "position")),
        precondition=(Literal(Atom("at", ("x",))), Literal(Atom("=", ("x", "y")), negated=True)),
        add_effects=(Atom("at", ("y",)),), del_effects=(Atom("at", ("x",)),),
        numeric_effects=(NumericEffect("increase", FunctionTerm("total-cost", ()),
                                       FunctionTerm("distance", ("x", "y"))),))
    water = Operator("water", (TypedName("x", "position"), TypedName("p", "plant")),
                     precondition=(Literal(Atom("at", ("x",))), Literal(Atom("plant-at", ("x", "p")))),
                     add_effects=(Atom("watered", ("p",)),))
    return Domain(
        name="tiny", requirements=(":strips", ":typing"),
        types=(TypedName("position", "object"), TypedName("bed-position", "position"), TypedName("plant", "object")),
        constants=(TypedName("home", "position"),),
        predicates=(Signature("at", (TypedName("x", "position"),)),
                    Signature("plant-at", (TypedName("x", "position"), TypedName("p", "plant"))),
                    Signature("watered", (TypedName("p", "plant"),)),
                    Signature("free", ())),
        functions=(Signature("distance", (TypedName("x", "position"), TypedName("y", "position"))),
                   Signature("total-cost", ())),
        operators=(move, water))


def tiny_problem():
    return Problem(
        name="p1", domain_name="tiny",
        objects=(TypedName("pos1", "bed-position"), TypedName("pos2", "position"), TypedName("rose", "plant")),
        init=frozenset({Atom("at", ("home",)), Atom("plant-at", ("pos1", "rose"))}),
        functions=((FunctionTerm("distance", ("home", "pos1")), 7.0), (FunctionTerm("total-cost", ()), 0.0)),
        goal=(Literal(Atom("watered", ("rose",))),),
        metric=("minimize", FunctionTerm("total-cost", ())))


@pytest.fixture
def kb():
    kb = KnowledgeBase(tiny_domain())
    kb.load_problem(tiny_problem())
    return kb


def snapshot(kb):
    return (kb.instance_items(), kb.propositions(), kb.functions(), kb.goals(), kb.metric())


# -- loading and problem generation ------------------------------------------

def test_load_then_to_problem_round_trips(kb):
    assert kb.to_problem("p1") == tiny_problem()


def test_scenario2_round_trip_through_the_writer_and_reader():
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    from farmbot_rosplan.pddl.writer import format_problem
    domain = load_domain(PDDL_DIR / "domain-classical.pddl")
    problem = load_problem(PDDL_DIR / "problems" / "scenario2.pddl", domain)
    kb = KnowledgeBase(domain)
    kb.load_problem(problem)
    generated = kb.to_problem(problem.name)
    assert generated == problem
    text = format_problem(generated, domain)
    assert "(define (problem scenario2)" in text
    assert "weeder" not in text.split("(:init")[0]  # constants are not repeated as objects


COST_PROBLEM = """(define (problem water2) (:domain classical-domain-farmbot-plan-metric)
  (:objects home pos1 - position a - plant)
  (:init (farmbot-at home) (tool-mount-free) (carry-camera) (plant-at pos1 a) (need-water pos1 a)
         (tool-at wateringnozzlepos wateringnozzle)
         (tool-rack-at wateringnozzlerack wateringnozzle wateringnozzlepos)
         (= (move-distance home pos1) 12) (= (move-distance pos1 home) 12.5) (= (total-cost) 0))
  (:goal (and (watered pos1 a) (not (need-water pos1 a))))
  (:metric minimize (total-cost)))
"""


def test_cost_problem_round_trip_keeps_functions_goals_and_metric(tmp_path):
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    from farmbot_rosplan.pddl.writer import format_problem
    domain = load_domain(PDDL_DIR / "domain-cost.pddl")
    (tmp_path / "p.pddl").write_text(COST_PROBLEM)
    problem = load_problem(tmp_path / "p.pddl", domain)
    kb = KnowledgeBase(domain)
    kb.load_problem(problem)
    assert kb.metric().optimization == "minimize"
    assert kb.function_value("move-distance", ("pos1", "home")) == 12.5
    path = tmp_path / "generated.pddl"
    path.write_text(format_problem(kb.to_problem(problem.name), domain))
    again = load_problem(path, domain)
    assert (again.objects, again.init, again.functions, again.goal, again.metric) == \
        (problem.objects, problem.init, problem.functions, problem.goal, problem.metric)
    assert again.goal[1].negated


def test_a_problem_that_does_not_fit_is_refused_and_nothing_changes(kb):
    before = snapshot(kb)
    bad = Problem(name="bad", domain_name="tiny", objects=(TypedName("rose", "plant"),),
                  init=frozenset({Atom("at", ("rose",))}))
    with pytest.raises(KnowledgeError, match="rose.*is a plant, not a position"):
        kb.load_problem(bad)
    assert snapshot(kb) == before


def test_reset_restores_the_loaded_problem_and_clear_keeps_constants(kb):
    kb.update(ADD, instance("pos3", "position"))
    kb.update(REMOVE, fact("at", "home"))
    kb.update(ADD, fact("at", "pos3"))
    kb.reset()
    assert kb.to_problem("p1") == tiny_problem()
    kb.clear()
    assert kb.propositions() == () and kb.goals() == () and kb.metric() is None
    assert kb.instances() == ()
    assert kb.instances(include_constants=True) == ("home",)


# -- instances ----------------------------------------------------------------

def test_instances_by_type_with_and_without_subtypes_and_constants(kb):
    assert set(kb.instances("position")) == {"pos1", "pos2"}
    assert kb.instances("position", include_subtypes=False) == ("pos2",)
    assert set(kb.instances("position", include_constants=True)) == {"home", "pos1", "pos2"}
    assert set(kb.instances("")) == {"pos1", "pos2", "rose"}
    assert kb.instances("no-such-type") == ()


def test_adding_an_existing_instance_is_a_no_op_and_another_type_is_refused(kb):
    kb.update(ADD, instance("POS2", "Position"))
    assert kb.instances("position", include_subtypes=False) == ("pos2",)
    with pytest.raises(KnowledgeError, match="exists already as a position"):
        kb.update(ADD, instance("pos2", "plant"))
    with pytest.raises(KnowledgeError, match="unknown type 'flower'"):
        kb.update(ADD, instance("tulip", "flower"))
    with pytest.raises(KnowledgeError, match="constant"):
        kb.update(ADD, instance("home", "position"))
    with pytest.raises(KnowledgeError, match="not a PDDL name"):
        kb.update(ADD, instance("two words", "plant"))


def test_removing_an_instance_removes_its_facts_functions_and_goals(kb):
    kb.update(REMOVE, instance("pos1", ""))
    assert "pos1" not in kb.instances()
    assert kb.propositions("plant-at") == ()
    assert kb.functions("distance") == ()
    kb.update(REMOVE, instance("rose", "plant"))
    assert kb.goals() == ()
    with pytest.raises(KnowledgeError, match="no instance 'rose'"):
        kb.update(REMOVE, instance("rose", "plant"))
    with pytest.raises(KnowledgeError, match="constant"):
        kb.update(REMOVE, instance("home", "position"))


def test_removing_every_instance_of_a_type_with_an_empty_name(kb):
    kb.update(REMOVE, instance("", "position"))
    assert set(kb.instances()) == {"pos1", "rose"}  # pos1 is a bed-position: exact type, as ROSPlan


# -- facts --------------------------------------------------------------------

def test_matching_is_positional_and_case_insensitive_with_wildcards(kb):
    assert kb.query([fact("PLANT-AT", "POS1", "Rose")]).all_true
    # keys are ignored: only the position counts
    assert kb.query([fact("plant-at", "pos1", "rose", keys=["p", "x"])]).all_true
    assert kb.query([fact("plant-at", "", "rose")]).all_true
    assert not kb.query([fact("plant-at", "pos2", "")]).all_true


def test_querying_an_unknown_predicate_is_false_and_logged(kb, caplog):
    result = kb.query([fact("growing", "rose")])
    assert not result.all_true and result.false_items == (fact("growing", "rose"),)
    assert "unknown predicate 'growing'" in caplog.text


def test_adding_an_existing_fact_is_a_no_op(kb):
    before = kb.propositions()
    kb.update(ADD, fact("at", "home"))
    assert kb.propositions() == before


def test_adding_the_opposite_sign_twin_flips_is_negative(kb):
    kb.update(ADD, fact("at", "home", negated=True))
    [item] = kb.propositions("at")
    assert item.negated
    assert not kb.query([fact("at", "home")]).all_true
    assert kb.query([fact("at", "home", negated=True)]).all_true
    assert "at" not in {a.predicate for a in kb.to_problem().init}
    kb.update(ADD, fact("at", "home"))
    [item] = kb.propositions("at")
    assert not item.negated


def test_negated_queries_are_closed_world(kb):
    assert kb.query([fact("at", "pos2", negated=True)]).all_true
    assert not kb.query([fact("at", "home", negated=True)]).all_true
    assert not kb.query([fact("at", "", negated=True)]).all_true


def test_remove_with_wildcards_and_empty_name(kb):
    kb.update(ADD, fact("plant-at", "pos2", "rose"))
    kb.update(REMOVE, fact("plant-at", "", "rose"))
    assert kb.propositions("plant-at") == ()
    kb.update(REMOVE, KnowledgeItem(ItemKind.FACT, name=""))
    assert kb.propositions() == ()


def test_propositions_carry_the_predicate_parameter_names(kb):
    [item] = kb.propositions("plant-at")
    assert item.values == (("x", "pos1"), ("p", "rose"))


@pytest.mark.parametrize("item, reason", [
    (fact("growing", "rose"), "unknown predicate 'growing'"),
    (fact("at", "home", "pos1"), r"at takes 1 argument\(s\).*got 2"),
    (fact("at"), r"at takes 1 argument\(s\).*got 0"),
    (fact("at", "garage"), "unknown object 'garage'"),
    (fact("at", "rose"), "'rose' is a plant, not a position"),
    (fact("plant-at", "pos1", ""), "wildcard is allowed only when removing or querying"),
])
def test_bad_facts_are_refused_with_a_reason_and_change_nothing(kb, item, reason):
    before = snapshot(kb)
    for kind in (ADD, UpdateKind.ADD_GOAL):
        with pytest.raises(KnowledgeError, match=reason):
            kb.update(kind, item)
        assert snapshot(kb) == before


def test_a_subtype_object_fits_a_supertype_parameter(kb):
    kb.update(ADD, fact("at", "pos1"))   # pos1 is a bed-position, a position
    assert kb.query([fact("at", "pos1")]).all_true


def test_update_array_is_all_or_nothing_and_names_the_bad_update(kb):
    before = snapshot(kb)
    with pytest.raises(KnowledgeError, match=r"update 2 \(ADD_KNOWLEDGE \(at garage\)\) refused: unknown object"):
        kb.update_array([ADD, REMOVE, ADD], [instance("pos3", "position"), fact("at", "home"), fact("at", "garage")])
    assert snapshot(kb) == before
    with pytest.raises(KnowledgeError, match="2 update types for 1 knowledge items"):
        kb.update_array([ADD, ADD], [fact("free")])
    with pytest.raises(KnowledgeError, match="update_type 9"):
        kb.update_array([9], [fact("free")])
    assert snapshot(kb) == before


def test_update_array_applies_in_order(kb):
    kb.update_array([ADD, ADD, REMOVE], [instance("pos3", "position"), fact("at", "pos3"), fact("at", "home")])
    assert [i.args for i in kb.propositions("at")] == [("pos3",)]


# -- functions ----------------------------------------------------------------

def test_function_assign_ops(kb):
    kb.update(ADD, function("total-cost", value=5))
    kb.update(ADD, function("total-cost", value=3, assign_op=AssignOp.INCREASE))
    assert kb.function_value("total-cost") == 8
    kb.update(ADD, function("total-cost", value=2, assign_op=AssignOp.DECREASE))
    assert kb.function_value("total-cost") == 6
    kb.update(ADD, function("total-cost", value=2, assign_op=AssignOp.SCALE_UP))
    kb.update(ADD, function("total-cost", value=4, assign_op=AssignOp.SCALE_DOWN))
    assert kb.function_value("total-cost") == 3


def test_increasing_an_undefined_function_is_refused(kb):
    with pytest.raises(KnowledgeError, match="has no value to increase"):
        kb.update(ADD, function("distance", "pos1", "pos2", value=1, assign_op=AssignOp.INCREASE))
    assert kb.function_value("distance", ("pos1", "pos2")) is None


def test_function_queries_and_inequalities(kb):
    assert kb.query([function("distance", "home", "pos1")]).all_true
    assert kb.query([function("distance", "", "pos1")]).all_true
    assert not kb.query([function("distance", "pos1", "home")]).all_true
    seven = Inequality(Comparison.GREATEREQ, Expression.function("distance", ("home", "pos1")),
                       Expression.constant(7))
    assert kb.query([KnowledgeItem(ItemKind.INEQUALITY, inequality=seven)]).all_true
    less = Inequality(Comparison.LESS, Expression.function("distance", ("home", "pos1")), Expression.constant(7))
    assert not kb.query([KnowledgeItem(ItemKind.INEQUALITY, inequality=less)]).all_true


# -- goals and metric ------------------------------------------------------------

def test_goals_add_remove_and_goal_achieved(kb):
    assert not kb.goal_achieved()
    kb.update(UpdateKind.ADD_GOAL, fact("watered", "rose"))      # existing: no-op
    assert len(kb.goals()) == 1
    kb.update(ADD, fact("watered", "rose"))
    assert kb.goal_achieved()
    kb.update(UpdateKind.REMOVE_GOAL, fact("watered", ""))
    assert kb.goals() == ()
    with pytest.raises(KnowledgeError, match="only FACT goals"):
        kb.update(UpdateKind.ADD_GOAL, function("total-cost", value=1))


def test_metric_add_and_remove(kb):
    kb.update(UpdateKind.REMOVE_METRIC, KnowledgeItem(ItemKind.EXPRESSION))
    assert kb.metric() is None and kb.to_problem().metric is None
    kb.update(UpdateKind.ADD_METRIC, metric("minimize", "total-cost"))
    assert kb.to_problem().metric == ("minimize", FunctionTerm("total-cost", ()))
    with pytest.raises(KnowledgeError, match="not minimize or maximize"):
        kb.update(UpdateKind.ADD_METRIC, metric("lowest", "total-cost"))
    with pytest.raises(KnowledgeError, match="unknown function"):
        kb.update(UpdateKind.ADD_METRIC, metric("minimize", "fuel"))


# -- effects ---------------------------------------------------------------------

def test_apply_effects_deletes_adds_and_increases_total_cost(kb):
    move = kb.operator("move").ground(["home", "pos1"])
    kb.apply_effects(move)
    assert [i.args for i in kb.propositions("at")] == [("pos1",)]
    assert kb.function_value("total-cost") == 7.0


def test_apply_effects_with_an_undefined_distance_changes_nothing(kb):
    before = snapshot(kb)
    with pytest.raises(KnowledgeError, match=r"effects of \(move home pos2\) not applied.*distance home pos2"):
        kb.apply_effects(kb.operator("move").ground(["home", "pos2"]))
    assert snapshot(kb) == before


def test_delete_then_add_keeps_a_fact_both_deleted_and_added(kb):
    # (move home home) deletes and adds (at home): delete first, then add, as ROSPlan
    kb.update(ADD, function("distance", "home", "home", value=0))
    kb.apply_effects(kb.operator("move").ground(["home", "home"]))
    assert kb.query([fact("at", "home")]).all_true


def test_holds_evaluates_equality_and_negation(kb):
    assert kb.holds(kb.operator("move").ground(["home", "pos1"]).precondition)
    assert not kb.holds(kb.operator("move").ground(["home", "home"]).precondition)
    assert not kb.holds(kb.operator("move").ground(["pos1", "pos2"]).precondition)


def test_unknown_operator_is_refused_with_the_known_ones(kb):
    with pytest.raises(KnowledgeError, match="unknown operator 'fly'.*move, water"):
        kb.operator("fly")


# --- issue 12, item 3: no NaN or infinity in the KB ------------------------------------------
@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf"), "nan", "1e999"])
def test_non_finite_function_values_are_refused_and_change_nothing(kb, value):
    before = kb.to_problem()
    with pytest.raises(KnowledgeError, match="not a finite number"):
        kb.update(ADD, KnowledgeItem(ItemKind.FUNCTION, name="total-cost", function_value=value))
    with pytest.raises(KnowledgeError, match="not a finite number"):
        kb.update_array([ADD, ADD], [function("total-cost", value=1),
                                     KnowledgeItem(ItemKind.FUNCTION, name="distance",
                                                   values=(("", "pos1"), ("", "pos2")), function_value=value)])
    assert kb.to_problem() == before


def test_a_function_value_that_is_not_a_number_is_refused():
    with pytest.raises(KnowledgeError, match="is not a number"):
        KnowledgeItem(ItemKind.FUNCTION, name="total-cost", function_value="twelve")
    with pytest.raises(KnowledgeError, match="expression constant nan is not a finite number"):
        Expression.constant(float("nan"))


def test_an_overflowing_increase_is_refused(kb):
    kb.update(ADD, function("total-cost", value=1e308))
    with pytest.raises(KnowledgeError, match="not a finite number"):
        kb.update(ADD, function("total-cost", value=1e308, assign_op=AssignOp.INCREASE))
    assert kb.function_value("total-cost") == 1e308


# --- issue 12, item 12: a huge name is not echoed in full ----------------------------------------
def test_a_1mb_name_gives_a_short_error_and_short_logs(kb, caplog):
    big = "p" * 1_000_000
    for item in (fact(big, "pos1"), fact("at", big), instance(big + "!", "position"), instance("x", big),
                 KnowledgeItem(ItemKind.FUNCTION, name=big, function_value=1.0)):
        with pytest.raises(KnowledgeError) as err:
            kb.update(ADD, item)
        assert len(str(err.value)) < 5000, len(str(err.value))
        assert re.search(r"\(100000\d characters\)", str(err.value)), str(err.value)[:400]
    with pytest.raises(KnowledgeError) as err:
        kb.update_array([ADD], [fact(" ".join(["q" * 100] * 10_000), "pos1")])
    assert len(str(err.value)) < 25_000
    caplog.clear()
    kb.query([fact(big, "pos1")])
    assert sum(len(r.getMessage()) for r in caplog.records) < 2000


def test_errors_shorten_long_tokens_but_keep_short_ones():
    from farmbot_rosplan.errors import InputError
    err = InputError("unknown object 'short' and '" + "z" * 5000 + "'", "req")
    assert "'short'" in str(err) and "(5002 characters)" in str(err) and len(str(err)) < 500
    assert InputError(err.reason).reason == err.reason          # shortening twice changes nothing
