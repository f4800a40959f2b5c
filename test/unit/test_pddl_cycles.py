"""The APP's cycles over the classical domain, planned by FF and checked by VAL.

From the generated initial world state: d0 plant everything, then d1 check
moisture -> d2 water -> d1 -> d2, and d3 detect weeds -> d4 remove them -> d3
-> d4, with sensed facts added between plans the way the action interfaces
add them (pddl/README.md). Each plan is applied to a state here, so the test
shows that every transition is re-achievable from the state the last one left
and that the weeding goal needs a remove_weed at every plant where weeds were
seen (Appendix B's form: the weeds themselves are the action interface's).
"""
from dataclasses import replace

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.garden import Garden
from farmbot_rosplan.garden.generator import initial_world_problem
from farmbot_rosplan.garden.loader import load_garden
from farmbot_rosplan.pddl.model import Atom, Literal, Problem, TypedName
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.pddl.writer import format_problem

from pddl_tools import ff, validate

pytest.importorskip("tarski")
pytestmark = pytest.mark.planners


@pytest.fixture(scope="module")
def domain():
    return load_domain(paths.domain_path("classical"))


def small_garden(n: int) -> Garden:
    full = load_garden("small")
    return replace(full, name=f"small{n}", positions=full.positions[:n])


class World:
    """A state that plans are applied to, with the problem's objects."""

    def __init__(self, domain, problem: Problem, tmp_path):
        self.domain, self.tmp = domain, tmp_path
        self.objects = list(problem.objects)
        self.state = set(problem.init)
        self.rounds = 0

    def holds(self, lit: Literal) -> bool:
        if lit.atom.predicate == "=":
            a, b = lit.atom.args
            return (a == b) != lit.negated
        return (lit.atom in self.state) != lit.negated

    def apply(self, steps):
        for step in steps:
            ground = self.domain.operator(step[0]).ground(step[1:])
            failed = [str(l) for l in ground.precondition if not self.holds(l)]
            assert not failed, f"{ground}: preconditions do not hold: {failed}"
            self.state -= set(ground.del_effects)
            self.state |= set(ground.add_effects)

    def plan(self, goal):
        self.rounds += 1
        problem = Problem(name=f"round{self.rounds}", domain_name=self.domain.name, objects=tuple(self.objects),
                          init=frozenset(self.state), goal=tuple(Literal(a) for a in goal))
        assert not all(a in self.state for a in goal), f"round {self.rounds}: goal already true before planning"
        path = self.tmp / f"round{self.rounds}.pddl"
        path.write_text(format_problem(problem, self.domain))
        steps = ff(paths.domain_path("classical"), path, self.tmp)
        validate(paths.domain_path("classical"), path, steps, self.tmp)
        self.apply(steps)
        assert all(a in self.state for a in goal)
        return steps

    def add_object(self, name, type_name):
        self.objects.append(TypedName(name, type_name))


def names(steps, action):
    return [s for s in steps if s[0] == action]


def test_app_cycles_reachable_again(domain, tmp_path):
    garden = small_garden(4)
    world = World(domain, initial_world_problem(garden, domain), tmp_path)
    positions = garden.position_names
    plants = {p: garden.plant_name(p) for p in positions}

    # d0: empty bed -> every position planted
    steps = world.plan([Atom("plant-at", (p, plants[p])) for p in positions])
    assert len(names(steps, "place_seed")) == 4

    for cycle in range(2):
        # d1: check moisture; the soil sensor says position1/3 need water, 2/4 not
        steps = world.plan([Atom("checked-moisture", (p, plants[p])) for p in positions])
        assert len(names(steps, "check_need_water")) == 4
        for i, p in enumerate(positions):
            wet = (i + cycle) % 2 == 1
            world.state.add(Atom("not-need-water" if wet else "need-water", (p, plants[p])))
        # d2: water -> only the dry ones are watered, the others skipped
        steps = world.plan([Atom("watered", (p, plants[p])) for p in positions])
        assert len(names(steps, "water_plant")) == 2 and len(names(steps, "skip_watering_plant")) == 2
        assert not any(a.predicate in ("need-water", "not-need-water", "checked-moisture") for a in world.state)

    objects_before = set(world.objects)
    for cycle in range(2):
        # d3: detect weeds at every plant position
        steps = world.plan([Atom("checked-weed-exist", (p,)) for p in positions])
        assert len(names(steps, "detect_weed")) == 4
        # sensing: weeds around position2 and position3 (cycle 0), shifted in the next cycle
        found = {p: (i + cycle) % 3 for i, p in enumerate(positions)}
        for p, k in found.items():
            world.state.add(Atom("weed-at" if k else "no-weed-at", (p,)))
        # d4: every plant position weed-removed -> one remove_weed where weeds were seen
        steps = world.plan([Atom("weed-removed", (p,)) for p in positions])
        assert sorted(s[1] for s in names(steps, "remove_weed")) == sorted(p for p, k in found.items() if k)
        assert sorted(s[1] for s in names(steps, "skip_removing_weed")) == sorted(
            p for p, k in found.items() if not k)
        assert not any(a.predicate in ("weed-at", "no-weed-at", "checked-weed-exist") for a in world.state)
        assert set(world.objects) == objects_before          # weeds add no objects

    # and the watering cycle still works after weeding
    world.plan([Atom("checked-moisture", (p, plants[p])) for p in positions])


def test_weeding_goal_unreachable_without_removing(domain, tmp_path):
    """A plant position with weeds becomes weed-removed only by remove_weed
    there with the weeder: skip_removing_weed needs (no-weed-at)."""
    garden = small_garden(1)
    problem = initial_world_problem(garden, domain)
    p = garden.position_names[0]
    plant = garden.plant_name(p)
    world = World(domain, problem, tmp_path)
    world.state -= {Atom("no-plant-at", (p,))}
    world.state |= {Atom("plant-at", (p, plant)), Atom("weed-at", (p,)), Atom("checked-weed-exist", (p,))}
    skip = domain.operator("skip_removing_weed").ground([p])
    world.apply([("move", "home", p)])
    assert not all(world.holds(l) for l in skip.precondition)
    steps = world.plan([Atom("weed-removed", (p,))])
    assert ("pick_up_tool", "weederpos", "weeder") in steps and ("remove_weed", p) in steps
    assert not any(s[0] == "skip_removing_weed" for s in steps)
