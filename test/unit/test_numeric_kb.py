"""The KB with the numeric domain (issue 21): moisture per plant as a function value, amounts checked."""
import math

import pytest

from farmbot_rosplan.errors import InputError
from farmbot_rosplan.garden import garden_from_dict, garden_to_dict, load_garden
from farmbot_rosplan.garden.crops import load_crops
from farmbot_rosplan.garden.numeric import numeric_domain, numeric_watering_problem
from farmbot_rosplan.kb import KnowledgeBase
from farmbot_rosplan.kb.items import AssignOp, UpdateKind, function
from farmbot_rosplan.pddl.model import FunctionTerm
from farmbot_rosplan.pddl.writer import format_problem

pytest.importorskip("tarski")


@pytest.fixture(scope="module")
def numeric():
    return numeric_domain()


@pytest.fixture
def kb(numeric):
    data = garden_to_dict(load_garden("small"))
    data["positions"] = data["positions"][:3]
    data["positions"][2]["crop"] = "carrot"
    garden = garden_from_dict(data)
    kb = KnowledgeBase(numeric)
    kb.load_problem(numeric_watering_problem(garden, {"position1": 20, "position2": 55, "position3": 30},
                                             domain=numeric))
    return kb


def test_moisture_is_a_function_value_per_plant(kb):
    kb.update(UpdateKind.ADD_KNOWLEDGE, function("moisture", "plant3", value=37.5))
    assert kb.function_value("moisture", ("plant3",)) == 37.5
    items = [str(i) for i in kb.functions("moisture")]
    assert "(= (moisture plant3) 37.5)" in items and len(items) == 3
    assert "(= (moisture plant3) 37.5)" in kb.problem_text()


@pytest.mark.parametrize("value, reason", [(-1.0, "an amount cannot be negative"),
                                           (120.0, "a moisture % cannot pass 100")])
def test_negative_or_impossible_amounts_are_refused(kb, value, reason):
    with pytest.raises(InputError, match=reason):
        kb.update(UpdateKind.ADD_KNOWLEDGE, function("moisture", "plant3", value=value))
    assert kb.function_value("moisture", ("plant3",)) == 30.0  # unchanged
    with pytest.raises(InputError, match="an amount cannot be negative"):
        kb.update(UpdateKind.ADD_KNOWLEDGE, function("water-used", value=5.0, assign_op=AssignOp.DECREASE))
    for bad in (math.nan, math.inf):
        with pytest.raises(InputError, match="finite"):
            kb.update(UpdateKind.ADD_KNOWLEDGE, function("moisture", "plant3", value=bad))


def test_watering_effects_bring_the_plant_to_its_target(kb, numeric):
    carrot = load_crops().crop("carrot")
    before = kb.function_value("total-cost")
    kb.apply_effects(numeric.operator("water_plant").ground(["position3", "plant3"]))
    assert kb.function_value("moisture", ("plant3",)) == carrot.target
    assert kb.function_value("water-used") == pytest.approx(carrot.water_ml(30))
    assert kb.function_value("total-cost") == pytest.approx(before + carrot.water_ml(30))  # water-weight 1
    problem = kb.to_problem()
    assert problem.function_value(FunctionTerm("moisture", ("plant3",))) == carrot.target
    assert "(watered position3 plant3)" in format_problem(problem, numeric)
