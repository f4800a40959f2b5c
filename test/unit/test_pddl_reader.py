"""Reading, writing and re-reading the package's PDDL files (tarski, no planner)."""
from pathlib import Path

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import InputError, PddlError
from farmbot_rosplan.pddl.model import Atom, FunctionTerm, Literal, NumericEffect
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.pddl.writer import format_domain, format_problem

pytest.importorskip("tarski")

PROBLEMS = sorted(paths.PDDL_DIR.glob("problems/*.pddl"))


@pytest.fixture(scope="module")
def domains():
    return {kind: load_domain(paths.domain_path(kind)) for kind in ("classical", "cost")}


def _domain_for(path: Path, domains):
    return domains["cost"] if path.stem.endswith("-cost") else domains["classical"]


def test_both_domains_parse(domains):
    classical, cost = domains["classical"], domains["cost"]
    assert classical.name == "classical-domain-farmbot"
    assert cost.name == "classical-domain-farmbot-plan-metric"
    assert classical.requirements == (":strips", ":typing", ":negative-preconditions", ":equality")
    assert cost.requirements == classical.requirements + (":action-costs",)
    thesis_actions = {
        "move", "pick_up_tool", "put_down_tool", "drop_seed", "pick_up_seed", "place_seed",
        "check_need_water", "water_plant", "skip_watering_plant", "detect_weed", "remove_weed",
        "skip_removing_weed",
    }
    assert thesis_actions <= {o.name for o in classical.operators}
    constants = {c.name: c.type for c in classical.constants}
    for name in ("seeder", "wateringnozzle", "weeder", "soilsensor"):
        assert constants[name] == "tool"
    assert constants["seedtray"] == "seedcontainer" and constants["seedbin"] == "bin"
    for pos in ("seederpos", "wateringnozzlepos", "weederpos", "soilsensorpos", "posseedtray", "posseedbin"):
        assert constants[pos] == "position"
    # weeds at plant level (Appendix B): a mark on the plant's position, remove_weed takes only it
    assert [p.name for p in classical.predicate("weed-at").parameters] == ["x"]
    assert [p.name for p in classical.operator("remove_weed").parameters] == ["x"]
    assert not {"weeds-left", "one-less"} & {p.name for p in classical.predicates}
    assert "finish_removing_weeds" not in {o.name for o in classical.operators}


def test_cost_domain_is_classical_plus_costs(domains):
    classical, cost = domains["classical"], domains["cost"]
    assert cost.types == classical.types
    assert cost.constants == classical.constants
    assert cost.predicates == classical.predicates
    assert classical.functions == ()
    assert {f.name for f in cost.functions} == {"move-distance", "total-cost"}
    for op in cost.operators:
        plain = classical.operator(op.name)
        assert (op.parameters, op.precondition, op.add_effects, op.del_effects) == (
            plain.parameters, plain.precondition, plain.add_effects, plain.del_effects)
        assert plain.numeric_effects == ()
        expected = ()
        if op.name == "move":
            expected = (NumericEffect("increase", FunctionTerm("total-cost"), FunctionTerm("move-distance", ("x", "y"))),)
        assert op.numeric_effects == expected
    assert len(cost.operators) == len(classical.operators)


def test_move_keeps_equality_and_restored_cost(domains):
    move = domains["cost"].operator("move")
    assert Literal(Atom("=", ("x", "y")), negated=True) in move.precondition
    ground = move.ground(["home", "position1"])
    assert ground.numeric_effects[0].value == FunctionTerm("move-distance", ("home", "position1"))
    assert ground.add_effects == (Atom("farmbot-at", ("position1",)),)
    # constants stay constants when grounding
    pick = domains["classical"].operator("pick_up_seed").ground(["posseedtray", "seed1", "seedtray"])
    assert Literal(Atom("carry-tool", ("seeder",))) in pick.precondition


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.name)
def test_round_trip_equal(path, domains, tmp_path):
    domain = _domain_for(path, domains)
    problem = load_problem(path, domain)
    text = format_problem(problem, domain)
    out = tmp_path / path.name
    out.write_text(text)
    again = load_problem(out, domain)
    assert again == problem
    assert format_problem(again, domain) == text
    # domain constants are never repeated as objects
    constants = {c.name for c in domain.constants}
    assert not constants & {o.name for o in problem.objects}


def test_problem_files_exist():
    names = {p.name for p in PROBLEMS}
    for i in range(1, 6):
        assert f"scenario{i}.pddl" in names
        assert f"scenario{i}-cost.pddl" in names


@pytest.mark.parametrize("kind", ["classical", "cost"])
def test_domain_round_trip(kind, domains, tmp_path):
    domain = domains[kind]
    out = tmp_path / "domain.pddl"
    out.write_text(format_domain(domain))
    assert load_domain(out) == domain


def test_missing_file_is_named(domains, tmp_path):
    missing = tmp_path / "nope.pddl"
    with pytest.raises(PddlError) as err:
        load_domain(missing)
    assert str(missing) in str(err.value) and "no such file" in str(err.value)
    with pytest.raises(PddlError) as err:
        load_problem(missing, domains["classical"])
    assert isinstance(err.value, InputError) and err.value.source == str(missing)


def _broken(tmp_path, source: Path, old: str, new: str) -> Path:
    text = source.read_text()
    assert old in text
    out = tmp_path / source.name
    out.write_text(text.replace(old, new, 1))
    return out


def test_syntax_error_says_file_and_line(domains, tmp_path):
    src = paths.PDDL_DIR / "problems" / "scenario1.pddl"
    bad = _broken(tmp_path, src, "(carry-camera)", "(carry-camera")
    line = next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "(carry-camera" in l)
    with pytest.raises(PddlError) as err:
        load_problem(bad, domains["classical"])
    assert err.value.source == str(bad)
    assert err.value.line in (line, line + 1)
    assert str(err.value).startswith(f"{bad}:{err.value.line}: ")


def test_unknown_predicate_and_wrong_type(domains, tmp_path):
    src = paths.PDDL_DIR / "problems" / "scenario2.pddl"
    bad = _broken(tmp_path, src, "(carry-camera)", "(carry-kamera)")
    with pytest.raises(PddlError, match="carry-kamera") as err:
        load_problem(bad, domains["classical"])
    assert err.value.line == next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "kamera" in l)
    bad = _broken(tmp_path, src, "(plant-at posa a)", "(plant-at a posa)")
    with pytest.raises(PddlError) as err:
        load_problem(bad, domains["classical"])
    assert err.value.line is not None


def test_domain_error_says_line(tmp_path):
    bad = _broken(tmp_path, paths.domain_path("classical"), "(farmbot-at ?y)))", "(farmbot-at ?z)))")
    with pytest.raises(PddlError, match=r"\?z") as err:
        load_domain(bad)
    assert err.value.line == next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "?z" in l)


def test_bad_function_value_says_line(domains, tmp_path):
    src = paths.PDDL_DIR / "problems" / "scenario2-cost.pddl"
    text = src.read_text()
    first = next(l for l in text.splitlines() if l.strip().startswith("(= (move-distance home "))
    bad = tmp_path / "bad.pddl"
    bad.write_text(text.replace(first, first.replace("(move-distance ", "(move-distance nowhere "), 1))
    with pytest.raises(PddlError, match="move-distance takes 2 arguments") as err:
        load_problem(bad, domains["cost"])
    assert err.value.line == next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "nowhere" in l)
    bad.write_text(text.replace(first, first.replace("(move-distance home", "(move-distance nowhere"), 1))
    with pytest.raises(PddlError, match="unknown object nowhere"):
        load_problem(bad, domains["cost"])


def test_cost_values_read_as_numbers(domains):
    problem = load_problem(paths.PDDL_DIR / "problems" / "scenario2-cost.pddl", domains["cost"])
    assert problem.metric == ("minimize", FunctionTerm("total-cost"))
    assert problem.function_value(FunctionTerm("total-cost")) == 0
    positions = [o.name for o in problem.objects if o.type == "position"]
    positions += [c.name for c in domains["cost"].constants if c.type == "position"]
    for a in positions:
        for b in positions:
            value = problem.function_value(FunctionTerm("move-distance", (a, b)))
            if a == b:
                assert value is None
            else:
                assert value is not None and value == problem.function_value(FunctionTerm("move-distance", (b, a)))


def test_repeated_constants_dropped_and_names_lower_cased(domains, tmp_path):
    """Thesis-style files: constants repeated as objects, mixed case (seederPos, posSeedTray, A)."""
    src = paths.PDDL_DIR / "problems" / "scenario1.pddl"
    text = src.read_text().replace("home posa posb", "home seederPos posA posb", 1)
    text = text.replace("(container-at posseedtray", "(container-at posSeedTray").replace("(plant-at posa a)",
                                                                                          "(plant-at posA A)")
    thesis = tmp_path / "thesis.pddl"
    thesis.write_text(text)
    assert load_problem(thesis, domains["classical"]) == load_problem(src, domains["classical"])
    clash = tmp_path / "clash.pddl"
    clash.write_text(src.read_text().replace("    a b c d - plant", "    a b c d - plant\n    seeder - position"))
    with pytest.raises(PddlError, match="repeats the domain constant seeder - tool") as err:
        load_problem(clash, domains["classical"])
    assert err.value.line is not None and err.value.source == str(clash)


def test_commented_out_values_are_not_read(domains, tmp_path):
    src = paths.PDDL_DIR / "problems" / "scenario2-cost.pddl"
    text = src.read_text().replace("(= (total-cost) 0)", "(= (total-cost) 0)\n    ; (= (move-distance home nowhere) 5)")
    path = tmp_path / "commented.pddl"
    path.write_text(text)
    assert load_problem(path, domains["cost"]) == load_problem(src, domains["cost"])


def _thesis_order(text: str) -> str:
    """``text`` with its :constants moved after :predicates, as the thesis's Appendix A and B have them."""
    start = text.index("  (:constants")
    end = text.index("  )\n", start) + len("  )\n")
    constants, rest = text[start:end], text[:start] + text[end:]
    after = rest.index("  (:predicates")
    after = rest.index("  )\n", after) + len("  )\n")
    return rest[:after] + constants + rest[after:]


@pytest.mark.parametrize("kind", ["classical", "cost"])
def test_constants_after_predicates_read_as_fast_downward_and_val_do(kind, domains, tmp_path):
    """Fast Downward and VAL take the declarations in any order; so does the reader."""
    text = _thesis_order(paths.domain_path(kind).read_text())
    assert text.index("(:constants") > text.index("(:predicates")
    thesis = tmp_path / "thesis.pddl"
    thesis.write_text(text)
    domain = load_domain(thesis)
    assert domain == domains[kind]
    # problems read with it as with the committed domain
    problem = next(p for p in PROBLEMS if p.stem.endswith("-cost") == (kind == "cost"))
    assert load_problem(problem, domain) == load_problem(problem, domains[kind])


def test_declarations_in_any_order_keep_their_lines(tmp_path):
    text = _thesis_order(paths.domain_path("cost").read_text())
    # :functions first of all, and an error in the moved :constants and in an action after them
    start = text.index("  (:functions")
    end = text.index("  )\n", start) + len("  )\n")
    text = text[:start] + text[end:]
    types = text.index("  (:types")
    text = text[:types] + paths.domain_path("cost").read_text()[start:end] + text[types:]
    bad = tmp_path / "moved.pddl"
    bad.write_text(text.replace("seedtray - seedcontainer", "seedtray - seedkontainer", 1))
    with pytest.raises(PddlError, match="seedkontainer") as err:
        load_domain(bad)
    lines = bad.read_text().splitlines()
    assert err.value.line == next(i for i, l in enumerate(lines, 1) if "seedkontainer" in l)
    bad.write_text(text.replace("(farmbot-at ?y)\n      (increase", "(farmbot-at ?z)\n      (increase", 1))
    with pytest.raises(PddlError, match=r"\?z") as err:
        load_domain(bad)
    assert err.value.line == next(i for i, l in enumerate(bad.read_text().splitlines(), 1) if "?z" in l)
    bad.write_text(text.replace("(carry-camera)\n", "(carry-camera\n", 1))
    with pytest.raises(PddlError, match=r"the bracket that opens \(:predicates at line \d+ is not closed "
                                        r"before \(:constants") as err:
        load_domain(bad)
    lines = bad.read_text().splitlines()
    assert err.value.line == next(i for i, l in enumerate(lines, 1) if "(:constants" in l)
    assert f"at line {next(i for i, l in enumerate(lines, 1) if '(:predicates' in l)} " in str(err.value)


def test_a_declaration_given_twice_is_refused_naming_both_lines(tmp_path):
    text = paths.domain_path("classical").read_text()
    twice = text.replace("  (:predicates", "  (:constants\n    spare - tool\n  )\n  (:predicates", 1)
    bad = tmp_path / "twice.pddl"
    bad.write_text(twice)
    with pytest.raises(PddlError, match=r"two :constants declarations \(lines \d+ and \d+\)") as err:
        load_domain(bad)
    lines = twice.splitlines()
    assert err.value.line == [i for i, l in enumerate(lines, 1) if l.strip() == "(:constants"][1]


@pytest.mark.parametrize("kind", ["classical", "cost"])
def test_writer_emits_the_order_every_planner_takes(kind, domains, tmp_path):
    """The BNF's order: ENHSP wants :predicates before :functions, tarski all five in order."""
    thesis = tmp_path / "thesis.pddl"
    thesis.write_text(_thesis_order(paths.domain_path(kind).read_text()))
    text = format_domain(load_domain(thesis))
    keys = [k for k in ("(:requirements", "(:types", "(:constants", "(:predicates", "(:functions", "(:action")
            if k in text]
    assert [text.index(k) for k in keys] == sorted(text.index(k) for k in keys)
    assert (kind == "cost") == ("(:functions" in text)
    again = tmp_path / "again.pddl"
    again.write_text(text)
    assert load_domain(again) == domains[kind]
