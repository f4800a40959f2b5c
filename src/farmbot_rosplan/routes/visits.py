"""A plan cut into visits, and the visits that may be reordered.

A *visit* is a ``(move x y)`` and the actions done after it, before the next
move: at ``y``, or bookkeeping that needs no position. Actions before the
first move form the *prefix* (done where the FarmBot starts).

Two visits *commute* when neither one's effects touch what the other reads
or changes (their ``farmbot-at`` facts aside: the move of each visit puts
the FarmBot where its actions need it). In a run of pairwise commuting
visits every order replays to the same state, so only the moves change:
such a run is a *block*, whose order is a path problem on the distances.
The blocks are cut greedily, left to right, and take the visits' own state
into account: a tool change conflicts with every visit using the tool, so it
ends a block; checks of different plants do not, so they share one.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, FrozenSet, List, Optional, Sequence, Tuple

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import Atom, Domain, Expression, FunctionTerm, GroundOperator, Problem
from farmbot_rosplan.pddl.plan import Plan, PlanAction

#: The operator that moves the FarmBot, and the fact saying where it is (pddl/README.md).
MOVE = "move"
AT = "farmbot-at"
#: The metric's fluent: every action may increase it, in any order.
TOTAL_COST = "total-cost"


@dataclass(frozen=True)
class Footprint:
    """What a visit's actions read (preconditions) and change (effects), ``farmbot-at`` left out."""

    reads: FrozenSet[Atom] = frozenset()
    adds: FrozenSet[Atom] = frozenset()
    deletes: FrozenSet[Atom] = frozenset()

    @property
    def changes(self) -> FrozenSet[Atom]:
        return self.adds | self.deletes

    def conflicts(self, other: "Footprint") -> bool:
        """True when the two may not swap: one changes what the other reads, or they disagree on a fact."""
        return bool(self.changes & other.reads or other.changes & self.reads
                    or self.adds & other.deletes or other.adds & self.deletes)


@dataclass(frozen=True)
class Visit:
    """``(move origin position)`` (``index`` in the plan) and the ``actions`` after it."""

    position: str
    actions: Tuple[PlanAction, ...]
    footprint: Footprint
    index: int

    @property
    def empty(self) -> bool:
        return not self.actions


@dataclass(frozen=True)
class CutPlan:
    """``start``: where the FarmBot is at the beginning; ``prefix``: actions before the first move."""

    start: str
    prefix: Tuple[PlanAction, ...]
    visits: Tuple[Visit, ...]


def start_position(problem: Problem, source: str = "") -> str:
    places = sorted(a.args[0] for a in problem.init if a.predicate == AT and len(a.args) == 1)
    if len(places) != 1:
        raise PddlError(f"problem {problem.name}: the FarmBot must start at one position ({AT}), "
                        f"found {len(places)}: {' '.join(places) or 'none'}", source or None)
    return places[0]


class Grounder:
    """``grounder(action) -> GroundOperator``, each distinct action grounded once (grounding checks
    every atom, and a plan repeats its tool actions)."""

    def __init__(self, domain: Domain):
        self.domain = domain
        self._done: Dict[Tuple[str, Tuple[str, ...]], GroundOperator] = {}

    def __call__(self, action: PlanAction) -> GroundOperator:
        key = (action.name, action.args)
        op = self._done.get(key)
        if op is None:
            op = self._done[key] = self.domain.operator(action.name).ground(action.args)
        return op


def _fluent(term) -> Atom:
    """A function term as the footprint's pseudo-atom ``@name args``."""
    return Atom("@" + term.name, term.args)


def _footprint(ground: Grounder, actions: Sequence[PlanAction]) -> Footprint:
    reads, adds, deletes = set(), set(), set()
    for action in actions:
        op = ground(action)
        for lit in op.precondition:
            if lit.atom.predicate not in ("=", AT):
                reads.add(lit.atom)
        adds.update(a for a in op.add_effects if a.predicate != AT)
        deletes.update(a for a in op.del_effects if a.predicate != AT)
        # numeric conditions read their fluents (the numeric domain's (< (moisture ?p) (target ?p)))
        reads.update(_fluent(t) for c in op.numeric_precondition for t in c.terms())
        for effect in op.numeric_effects:
            if effect.fluent.name == TOTAL_COST and effect.op == "increase":
                continue  # increases of the metric commute
            if isinstance(effect.value, FunctionTerm):          # the value's fluents are read
                reads.add(_fluent(effect.value))
            elif isinstance(effect.value, Expression):
                reads.update(_fluent(t) for t in effect.value.terms())
            fluent = _fluent(effect.fluent)
            adds.add(fluent)
            if effect.op not in ("increase", "decrease"):
                # assign, scale: its fluent is changed, and read by whoever changes it too; increases and
                # decreases of one fluent commute with each other (the numeric domain's (water-used)),
                # not with a visit that reads it
                reads.add(fluent)
    return Footprint(frozenset(reads), frozenset(adds), frozenset(deletes))


def cut_plan(domain: Domain, problem: Problem, plan: Plan, grounder: Optional[Grounder] = None) -> CutPlan:
    """The plan's prefix and visits; PddlError naming the step of a malformed move."""
    ground = grounder or Grounder(domain)
    start = start_position(problem)
    prefix: List[PlanAction] = []
    groups: List[Tuple[int, str, List[PlanAction]]] = []
    for i, action in enumerate(plan.actions):
        if action.name == MOVE:
            if len(action.args) != 2:
                raise PddlError(f"plan step {i}: {action}: {MOVE} takes two positions")
            groups.append((i, action.args[1], []))
        elif groups:
            groups[-1][2].append(action)
        else:
            prefix.append(action)
    # A stop whose actions never ask where the FarmBot is (bookkeeping such as skip_watering_plant) is
    # a waypoint: its actions go with the stop before it, in the same order, and the move can go.
    for k, (_, _, acts) in enumerate(groups):
        if acts and not any(lit.atom.predicate == AT for a in acts for lit in ground(a).precondition):
            (groups[k - 1][2] if k else prefix).extend(acts)
            acts.clear()
    visits = tuple(Visit(pos, tuple(acts), _footprint(ground, acts), i) for i, pos, acts in groups)
    return CutPlan(start, tuple(prefix), visits)


def goal_fixes_position(problem: Problem) -> bool:
    """A goal on ``farmbot-at``: the last visit must stay last."""
    return any(lit.atom.predicate == AT for lit in problem.goal)


def blocks(visits: Sequence[Visit], keep_last: bool = False) -> Tuple[Tuple[Visit, ...], ...]:
    """Runs of pairwise commuting visits, in plan order (greedy: a visit that conflicts with one
    of the current run starts the next run). ``keep_last``: the last visit is a run of its own."""
    # A visit conflicts with one of the run exactly when it conflicts with the union of their
    # footprints (each test is an intersection): one test per visit, not one per pair, against
    # sets that grow in place (a 1,000-visit run).
    runs: List[List[Visit]] = []
    reads: set = set()
    adds: set = set()
    deletes: set = set()
    for k, visit in enumerate(visits):
        alone = keep_last and k == len(visits) - 1
        f = visit.footprint
        fits = runs and not alone and reads.isdisjoint(f.adds) and reads.isdisjoint(f.deletes) \
            and adds.isdisjoint(f.reads) and deletes.isdisjoint(f.reads) \
            and adds.isdisjoint(f.deletes) and deletes.isdisjoint(f.adds)
        if fits:
            runs[-1].append(visit)
        else:
            runs.append([visit])
            reads, adds, deletes = set(), set(), set()
        reads |= f.reads
        adds |= f.adds
        deletes |= f.deletes
    return tuple(tuple(r) for r in runs)


def rebuild(start: str, prefix: Sequence[PlanAction], order: Sequence[Tuple[str, Sequence[PlanAction]]]) -> Plan:
    """The plan doing ``prefix`` at ``start``, then each (position, actions) in order, with the moves
    between them (none between two stops at the same position)."""
    actions: List[PlanAction] = list(prefix)
    here = start
    for position, acts in order:
        if position != here:
            actions.append(PlanAction(MOVE, (here, position)))
            here = position
        actions.extend(acts)
    return Plan(tuple(actions))


def replay(domain: Domain, problem: Problem, plan: Plan, grounder: Optional["Grounder"] = None) -> str:
    """Replay ``plan`` from the problem's initial state: '' when every precondition holds and the
    goal is reached, else the reason with the step. Closed world, STRIPS with equality; numeric
    effects are left to VAL (the move cost is computed from the distances)."""
    ground = grounder or Grounder(domain)
    state = set(problem.init)

    def holds(lit) -> bool:
        atom = lit.atom
        truth = atom.args[0] == atom.args[1] if atom.predicate == "=" else atom in state
        return truth != lit.negated

    for i, action in enumerate(plan.actions):
        op = ground(action)
        false = [str(lit) for lit in op.precondition if not holds(lit)]
        if false:
            return f"step {i} {action}: precondition false: {' '.join(false)}"
        state.difference_update(op.del_effects)
        state.update(op.add_effects)
    missing = [str(lit) for lit in problem.goal if not holds(lit)]
    if missing:
        return f"the goal is not reached: {' '.join(missing)}"
    return ""
