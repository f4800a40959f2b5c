"""Gardens and tasks to PDDL problems (thesis sections V-A and VII-C2).

- ``initial_world_problem(garden, domain)``: the APP's initial world state:
  an empty bed, one seed per position in the tray (seedI grows plantI at
  positionI), the tools in the bay, the FarmBot at home; no goal.
- ``watering_problem(n, layout, domain)``: the scale-up benchmark: n plants
  that need water, goal all watered; the watering nozzle is in the bay.
- ``with_move_costs(problem, domain, garden)``: for the cost domain,
  ``(move-distance a b)`` for EVERY ordered pair of distinct position objects,
  ``(= (total-cost) 0)`` and ``(:metric minimize (total-cost))``.

- the task-level domain (pddl/domain-task.pddl): the same facts plus
  ``(plant-site plantI positionI)`` for every position (``site_facts``).

``domain`` is a ``Domain`` value or a kind of ``paths.DOMAIN_FILES`` ("classical", "cost", "task").
"""
from __future__ import annotations

from dataclasses import replace
from typing import Iterable, List, Optional, Sequence, Tuple, Union

from farmbot_rosplan import paths
from farmbot_rosplan.errors import GardenError, InputError, PddlError
from farmbot_rosplan.garden.layouts import layout as make_layout
from farmbot_rosplan.garden.model import Garden
from farmbot_rosplan.pddl.model import Atom, Domain, FunctionTerm, Literal, Problem, TypedName

DomainLike = Union[Domain, str]
TASKS = ("initial", "watering")
TOTAL_COST = FunctionTerm("total-cost", ())


def resolve_domain(domain: DomainLike) -> Domain:
    """A ``Domain`` as is; ``"classical"``/``"cost"`` read from pddl/."""
    if isinstance(domain, Domain):
        return domain
    from farmbot_rosplan.pddl.reader import load_domain

    try:
        path = paths.domain_path(domain)
    except InputError as exc:
        raise PddlError(exc.reason) from None
    return load_domain(path)


def has_costs(domain: Domain) -> bool:
    return any(f.name == "move-distance" for f in domain.functions)


def _atoms(*facts: Tuple[str, ...]) -> List[Atom]:
    return [Atom(f[0], tuple(f[1:])) for f in facts]


def _check_garden(garden: Garden, domain: Domain) -> None:
    """The garden's bay must be the domain's constants (seederpos, seeder, ...)."""
    constants = {c.name: c.type for c in domain.constants}

    def want(name: str, type_name: str, what: str) -> None:
        if constants.get(name) != type_name:
            raise GardenError(f"garden {garden.name}: {what} {name} is not a {type_name} constant of domain {domain.name}")

    for tool in garden.tools:
        want(tool.name, "tool", "tool")
        want(tool.slot.name, "position", f"slot of {tool.name}")
        want(tool.rack, "toolholder", f"rack of {tool.name}")
    want(garden.seed_tray.name, "position", "seed tray position")
    want(garden.seed_bin.name, "position", "seed bin position")
    for loc in (garden.home,) + garden.positions:
        if loc.name in constants:
            raise GardenError(f"garden {garden.name}: location {loc.name} clashes with a constant of domain {domain.name}")


def _bay_facts(garden: Garden, carried: Optional[str] = None) -> List[Atom]:
    facts = _atoms(("carry-camera",), ("seeder-free",))
    facts += _atoms(("tool-mount-free",)) if carried is None else _atoms(("carry-tool", carried))
    for tool in garden.tools:
        facts += _atoms(("tool-rack-at", tool.rack, tool.name, tool.slot.name))
        if tool.name != carried:
            facts += _atoms(("tool-at", tool.slot.name, tool.name))
    facts += _atoms(("container-at", garden.seed_tray.name, "seedtray"), ("bin-at", garden.seed_bin.name, "seedbin"))
    return facts


def _position_objects(garden: Garden, domain: Domain) -> List[TypedName]:
    constants = {c.name for c in domain.constants}
    return [TypedName(l.name, "position") for l in (garden.home,) + garden.positions if l.name not in constants]


def move_distances(garden: Garden, positions: Iterable[str]) -> Tuple[Tuple[FunctionTerm, float], ...]:
    """``(move-distance a b)`` for every ordered pair of distinct positions."""
    names = list(dict.fromkeys(positions))
    return tuple(
        (FunctionTerm("move-distance", (a, b)), float(garden.distance(a, b))) for a in names for b in names if a != b
    )


def problem_positions(problem: Problem, domain: Domain) -> Tuple[str, ...]:
    """Every position object of a problem: its objects, then the domain's constants."""
    objs = [o.name for o in problem.objects if domain.is_subtype(o.type, "position")]
    objs += [c.name for c in domain.constants if domain.is_subtype(c.type, "position")]
    return tuple(objs)


def with_move_costs(problem: Problem, domain: Domain, garden: Garden) -> Problem:
    """``problem`` for the cost domain: all move-distances, total-cost 0, the metric."""
    positions = problem_positions(problem, domain)
    for name in positions:
        garden.location(name)  # GardenError naming a position the garden does not place
    functions = tuple(f for f in problem.functions if f[0].name not in ("move-distance", "total-cost"))
    return Problem(
        name=problem.name,
        domain_name=domain.name,
        objects=problem.objects,
        init=problem.init,
        functions=functions + ((TOTAL_COST, 0.0),) + move_distances(garden, positions),
        goal=problem.goal,
        metric=("minimize", TOTAL_COST),
    )


#: The task-level domain's static fact (pddl/domain-task.pddl): plant ?p is sown at position ?x.
PLANT_SITE = "plant-site"


def has_sites(domain: Domain) -> bool:
    return any(p.name == PLANT_SITE for p in domain.predicates)


def site_facts(garden: Garden) -> List[Atom]:
    """``(plant-site plantI positionI)`` for every position: one fact per plant, so that a
    task-level ``place_seed`` grounds once per plant, not once per (position, plant) pair."""
    return [Atom(PLANT_SITE, (garden.plant_name(p), p)) for p in garden.position_names]


def _finish(problem: Problem, domain: Domain, garden: Garden) -> Problem:
    if has_sites(domain):
        problem = replace(problem, init=problem.init | frozenset(site_facts(garden)))
    if has_costs(domain):
        problem = with_move_costs(problem, domain, garden)
    if any(f.name == "moisture" for f in domain.functions):
        # the numeric domain (issue 21): each plant's crop values and the water counters
        from farmbot_rosplan.garden.numeric import with_crops

        problem = with_crops(problem, garden, domain=domain)
    problem.check(domain)
    return problem


def initial_world_problem(garden: Garden, domain: DomainLike, name: str = "initial-world-state") -> Problem:
    """The APP's initial world state s0 (thesis VII-C2), with an empty goal."""
    domain = resolve_domain(domain)
    _check_garden(garden, domain)
    positions = garden.position_names
    objects = _position_objects(garden, domain)
    objects += [TypedName(garden.plant_name(p), "plant") for p in positions]
    objects += [TypedName(garden.seed_name(p), "seed") for p in positions]
    init = _atoms(("farmbot-at", garden.home.name)) + _bay_facts(garden)
    for p in positions:
        seed, plant = garden.seed_name(p), garden.plant_name(p)
        init += _atoms(("container-has", "seedtray", seed), ("match-seed-type-n-plant-type", seed, plant),
                       ("no-plant-at", p))
    problem = Problem(name=name, domain_name=domain.name, objects=tuple(objects), init=frozenset(init))
    return _finish(problem, domain, garden)


def watering_garden_problem(garden: Garden, domain: DomainLike, name: Optional[str] = None) -> Problem:
    """Every position of ``garden`` has a plant that needs water; goal: all watered."""
    domain = resolve_domain(domain)
    _check_garden(garden, domain)
    positions = garden.position_names
    objects = _position_objects(garden, domain)
    objects += [TypedName(garden.plant_name(p), "plant") for p in positions]
    init = _atoms(("farmbot-at", garden.home.name)) + _bay_facts(garden)
    goal = []
    for p in positions:
        plant = garden.plant_name(p)
        init += _atoms(("plant-at", p, plant), ("need-water", p, plant))
        goal.append(Literal(Atom("watered", (p, plant))))
    problem = Problem(
        name=name or f"watering-{garden.name}",
        domain_name=domain.name,
        objects=tuple(objects),
        init=frozenset(init),
        goal=tuple(goal),
    )
    return _finish(problem, domain, garden)


def watering_problem(n: int, layout: str = "block", domain: DomainLike = "cost") -> Problem:
    """The scale-up benchmark problem of size n (thesis section V-A)."""
    garden = make_layout(layout, n)
    return watering_garden_problem(garden, domain, name=f"watering-{layout}-{n}")


def scenario_problem(number: int, kind: str = "classical", garden: Optional[Garden] = None) -> Problem:
    """Thesis scenario ``number`` (pddl/problems/scenarioN.pddl); for ``kind``
    "cost" with the move-distances of the "scenarios" garden."""
    from farmbot_rosplan.garden.loader import load_garden
    from farmbot_rosplan.pddl.reader import load_problem

    classical = resolve_domain("classical")
    problem = load_problem(paths.PDDL_DIR / "problems" / f"scenario{number}.pddl", classical)
    if kind == "classical":
        return problem
    domain = resolve_domain(kind)
    return with_move_costs(problem, domain, garden or load_garden("scenarios"))


def problem_for(task: str, garden: Garden, domain: DomainLike) -> Problem:
    """``task`` "initial" or "watering" on ``garden``."""
    if task == "initial":
        return initial_world_problem(garden, domain)
    if task == "watering":
        return watering_garden_problem(garden, domain)
    raise GardenError(f"unknown task {task!r}; expected one of {', '.join(TASKS)}")


__all__: Sequence[str] = (
    "initial_world_problem",
    "watering_problem",
    "watering_garden_problem",
    "with_move_costs",
    "move_distances",
    "scenario_problem",
    "problem_for",
    "resolve_domain",
    "TASKS",
)
