"""Task-level planning (issue 20): the planner decides what is done where and with which tool;
the moves are written afterwards, and the route optimiser orders them.

On the thesis's domains every plant position is an object with a move to
every other, so the ground ``move`` actions (and, on the cost domain, the
``move-distance`` values) grow with the square of the garden. The task-level
domain (``pddl/domain-task.pddl``) is the classical domain, executed as it is
by the KB, the dispatcher and the action interface. The planner is given its
*view*: the same domain without ``move`` and ``farmbot-at`` (``task_view``,
``task_problem``), whose size is linear in the plants. Its plan says which
actions happen, with which tool and in which order of tool changes; every
action names the position it needs (the argument of its ``farmbot-at``
precondition), so ``expand`` inserts the moves, and a plan of the full domain
follows that VAL checks against the domain file. The route optimiser
(``RouteOptimizer``, which runs after every planner) then orders the visits
on the garden's distances.

``TaskLevelPlanner(inner)`` wraps any planner so: VAL checks the task plan
against the view (the inner planner's own check) and the expanded plan
against the full domain.
"""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Dict, Iterator, List, Mapping, Optional, Sequence, Set, Tuple, Union

from farmbot_rosplan.errors import FarmbotRosplanError, PddlError
from farmbot_rosplan.pddl.model import Atom, Domain, GroundOperator, Literal, Operator, Problem, Signature
from farmbot_rosplan.pddl.plan import Plan, PlanAction, move_cost
from farmbot_rosplan.planners.base import Distance, Planner
from farmbot_rosplan.planners.results import FoundPlan, PlanResult, PlanStatus, Validation
from farmbot_rosplan.routes.visits import AT, MOVE, Grounder, replay, start_position

PathLike = Union[str, Path]
#: The domain names planned at task level (pddl/domain-task.pddl).
TASK_DOMAINS = frozenset({"task-domain-farmbot"})
#: The view's name: the domain's with this suffix.
VIEW_SUFFIX = "-view"


def is_task_level(domain: Domain) -> bool:
    """Whether ``domain`` is planned at task level (its moves written after the planner)."""
    return domain.name in TASK_DOMAINS


def _without_at(literals) -> tuple:
    return tuple(lit for lit in literals if (lit.atom if isinstance(lit, Literal) else lit).predicate != AT)


def task_view(domain: Domain) -> Domain:
    """``domain`` without ``move`` and ``farmbot-at``: what the planner is given."""
    if MOVE not in {o.name for o in domain.operators}:
        raise PddlError(f"domain {domain.name} has no {MOVE} operator: it cannot be planned at task level",
                        domain.source)
    operators = tuple(
        Operator(op.name, op.parameters, _without_at(op.precondition), _without_at(op.add_effects),
                 _without_at(op.del_effects), op.numeric_effects)
        for op in domain.operators if op.name != MOVE)
    return replace(domain, name=domain.name + VIEW_SUFFIX,
                   predicates=tuple(p for p in domain.predicates if p.name != AT), operators=operators,
                   source=None)


def task_problem(problem: Problem, view: Domain) -> Problem:
    """``problem`` for ``task_view``: its ``farmbot-at`` facts and goals left out."""
    return replace(problem, domain_name=view.name, init=frozenset(a for a in problem.init if a.predicate != AT),
                   goal=_without_at(problem.goal))


@dataclass(frozen=True)
class GroundView:
    """The view grounded: every reachable action an operator of no parameters, every fact a
    predicate of no arguments. Planners' grounders enumerate an operator's parameter pairs
    (FF, LAPKT) or expand mutex groups over all objects (Fast Downward's translator): over a
    thousand plants that is quadratic. Here each ground action is written once, so every
    planner reads a task whose size is linear in the plants. ``actions`` maps an operator's
    name back to the view's action."""

    domain: Domain
    problem: Problem
    actions: Mapping[str, PlanAction]

    def lift(self, plan: Plan) -> Plan:
        """The planner's plan as the view's actions; PddlError naming an unknown step."""
        out = []
        for i, step in enumerate(plan.actions):
            action = self.actions.get(step.name)
            if action is None or step.args:
                raise PddlError(f"plan step {i}: {step} is not an action of the grounded view")
            out.append(action)
        return Plan(tuple(out))


def _ground_name(parts: Sequence[str], taken: Dict[str, object], value: object) -> str:
    name = "_".join(parts)
    if name in taken and taken[name] != value:   # "a_b" + "c" against "a" + "b_c"
        k = 2
        while f"{name}_{k}" in taken:
            k += 1
        name = f"{name}_{k}"
    taken[name] = value
    return name


def _bindings(op: Operator, facts: Mapping[str, Set[Tuple[str, ...]]], objects: Mapping[str, str],
              domain: Domain, by_type: Mapping[str, Sequence[str]]) -> Iterator[Dict[str, str]]:
    """Every binding of ``op``'s parameters under which its positive preconditions are in ``facts``
    (relaxed reachability: negative ones and equality are checked when the action is built)."""
    params = op.parameter_names
    types = {p.name: p.type for p in op.parameters}
    positive = [l.atom for l in op.precondition if not l.negated and l.atom.predicate != "="]
    index: Dict[Tuple[str, Tuple[int, ...]], Dict[Tuple[str, ...], List[Tuple[str, ...]]]] = {}

    def matches(atom: Atom, binding: Dict[str, str]) -> Iterator[Tuple[str, ...]]:
        fixed = tuple(k for k, a in enumerate(atom.args) if a not in params or a in binding)
        key = tuple(binding.get(atom.args[k], atom.args[k]) for k in fixed)
        table = index.get((atom.predicate, fixed))
        if table is None:
            table = index[(atom.predicate, fixed)] = {}
            for args in facts.get(atom.predicate, ()):
                table.setdefault(tuple(args[k] for k in fixed), []).append(args)
        return iter(table.get(key, ()))

    def extend(todo: List[Atom], binding: Dict[str, str]) -> Iterator[Dict[str, str]]:
        if not todo:
            free = [p for p in params if p not in binding]
            if not free:
                yield binding
                return
            # a parameter no precondition binds: every object of its type
            for obj in by_type.get(types[free[0]], ()):
                yield from extend([], {**binding, free[0]: obj})
            return
        # the literal with the most arguments bound first: a lookup, not a scan
        atom = max(todo, key=lambda a: sum(1 for x in a.args if x not in params or x in binding))
        rest = [a for a in todo if a is not atom]
        for args in matches(atom, binding):
            new = dict(binding)
            for a, v in zip(atom.args, args):
                if a in params:
                    if new.setdefault(a, v) != v:
                        break
                    if not domain.is_subtype(objects.get(v, ""), types[a]):
                        break
                elif a != v:
                    break
            else:
                yield from extend(rest, new)

    yield from extend(positive, {})


def _relevant(grounds: Sequence[GroundOperator], goal: Sequence[Literal]) -> List[GroundOperator]:
    """The actions that can matter for ``goal``: those that make true a fact the goal or a relevant
    action needs, or false one it needs false (backward relevance, ignoring order)."""
    adders: Dict[Atom, List[int]] = {}
    deleters: Dict[Atom, List[int]] = {}
    for k, g in enumerate(grounds):
        for a in g.add_effects:
            adders.setdefault(a, []).append(k)
        for a in g.del_effects:
            deleters.setdefault(a, []).append(k)
    keep = [False] * len(grounds)
    todo = [(l.atom, l.negated) for l in goal if l.atom.predicate != "="]
    seen = set()
    while todo:
        atom, negated = todo.pop()
        if (atom, negated) in seen:
            continue
        seen.add((atom, negated))
        for k in (deleters if negated else adders).get(atom, ()):
            if not keep[k]:
                keep[k] = True
                todo.extend((l.atom, l.negated) for l in grounds[k].precondition if l.atom.predicate != "=")
    return [g for g, kept in zip(grounds, keep) if kept]


def ground_view(view: Domain, problem: Problem) -> GroundView:
    """The reachable part of ``problem`` on ``view`` as a task without parameters (``GroundView``):
    relaxed reachability from the initial state, then backward relevance from the goal; facts that
    no action changes, and facts that nothing reads, left out."""
    if any(op.numeric_effects for op in view.operators):
        raise PddlError(f"domain {view.name}: the task level grounds STRIPS actions only (numeric effects)")
    objects = {c.name: c.type for c in view.constants}
    objects.update({o.name: o.type for o in problem.objects})
    by_type: Dict[str, List[str]] = {}
    for name, type_name in objects.items():
        for t in {type_name} | {x.name for x in view.types if view.is_subtype(type_name, x.name)}:
            by_type.setdefault(t, []).append(name)
    changed = {a.predicate for op in view.operators for a in op.add_effects + op.del_effects}
    reached: Set[Atom] = set(problem.init)
    done: Dict[Tuple[str, Tuple[str, ...]], object] = {}
    while True:
        facts: Dict[str, Set[Tuple[str, ...]]] = {}
        for atom in reached:
            facts.setdefault(atom.predicate, set()).add(atom.args)
        new: Set[Atom] = set()
        for op in view.operators:
            for binding in _bindings(op, facts, objects, view, by_type):
                args = tuple(binding[p] for p in op.parameter_names)
                if (op.name, args) in done:
                    continue
                ground = op.ground(args)
                if any(l.atom.predicate == "=" and (l.atom.args[0] == l.atom.args[1]) == l.negated
                       for l in ground.precondition):
                    done[(op.name, args)] = None   # equality false: never applicable
                    continue
                if any(l.negated and l.atom.predicate not in changed and l.atom in problem.init
                       for l in ground.precondition):
                    done[(op.name, args)] = None   # a static fact it must not have
                    continue
                done[(op.name, args)] = ground
                new.update(a for a in ground.add_effects if a not in reached)
        if not new:
            break
        reached |= new
    grounds = _relevant([g for g in done.values() if g is not None], problem.goal)
    read = {l.atom for g in grounds for l in g.precondition} | {l.atom for l in problem.goal}
    names: Dict[str, object] = {}
    atom_names: Dict[Atom, str] = {}

    def fact(atom: Atom) -> str:
        if atom not in atom_names:
            atom_names[atom] = _ground_name((atom.predicate,) + atom.args, names, atom)
        return atom_names[atom]

    operators, actions = [], {}
    for ground in grounds:
        pre = tuple(Literal(Atom(fact(l.atom), ()), l.negated) for l in ground.precondition
                    if l.atom.predicate != "=" and l.atom.predicate in changed)
        # an effect nothing reads (no precondition, no goal) cannot matter: left out
        name = _ground_name((ground.name,) + ground.args, names, (ground.name, ground.args))
        operators.append(Operator(name, (), pre, tuple(Atom(fact(a), ()) for a in ground.add_effects if a in read),
                                  tuple(Atom(fact(a), ()) for a in ground.del_effects if a in read)))
        actions[name] = PlanAction(ground.name, ground.args)
    init = frozenset(Atom(fact(a), ()) for a in problem.init if a.predicate in changed and a in read)
    goal = []
    for lit in problem.goal:
        if lit.atom.predicate == "=":
            continue
        if lit.atom.predicate not in changed:   # a static goal: true or false from the start
            if (lit.atom in problem.init) == lit.negated:
                goal.append(Literal(Atom(fact(lit.atom), ()), lit.negated))   # false: left unsolvable
            continue
        goal.append(Literal(Atom(fact(lit.atom), ()), lit.negated))
    predicates = tuple(Signature(n, ()) for n in atom_names.values())
    domain = Domain(view.name + "-ground", tuple(r for r in view.requirements if r != ":typing"), (), (),
                    predicates, (), tuple(operators))
    return GroundView(domain, Problem(problem.name, domain.name, (), init, (), tuple(goal)), actions)


def needed_position(domain: Domain, action: PlanAction, grounder: Optional[Grounder] = None) -> Optional[str]:
    """Where ``action`` must be done (its ``farmbot-at`` precondition), None for bookkeeping."""
    op = (grounder or Grounder(domain))(action)
    places = {lit.atom.args[0] for lit in op.precondition if lit.atom.predicate == AT and not lit.negated}
    if len(places) > 1:
        raise PddlError(f"{action}: needs the FarmBot at {len(places)} positions at once: {' '.join(sorted(places))}")
    return next(iter(places), None)


def expand(domain: Domain, problem: Problem, task_plan: Plan) -> Plan:
    """The task plan with a ``(move here there)`` before each action done somewhere else, and one
    at the end when the goal says where the FarmBot ends: a plan of the full domain, in the task
    plan's order (the route optimiser orders it)."""
    grounder = Grounder(domain)
    here = start_position(problem)
    actions: List[PlanAction] = []
    for action in task_plan.actions:
        if action.name == MOVE:
            raise PddlError(f"the task plan has a {action}: the view has no {MOVE}")
        there = needed_position(domain, action, grounder)
        if there is not None and there != here:
            actions.append(PlanAction(MOVE, (here, there)))
            here = there
        actions.append(action)
    ends = [lit.atom.args[0] for lit in problem.goal if lit.atom.predicate == AT and not lit.negated]
    if ends and ends[0] != here:
        actions.append(PlanAction(MOVE, (here, ends[0])))
    return Plan(tuple(actions))


class TaskLevelPlanner(Planner):
    """``inner`` planned on the view of a task-level domain, its plan expanded with the moves.

    ``solve(domain, problem, ...)`` takes the FULL domain and problem files (the KB's): it writes
    the view next to nothing the caller owns (a temporary directory), runs ``inner`` on it (VAL
    checks the task plan against the view when ``validate``), expands the best plan and checks the
    expansion by replaying it and, when ``validate``, by VAL against the full files. The result's
    plan is in the task plan's order; the route optimiser orders the visits after it.
    """

    def __init__(self, inner: Planner):
        self.inner = inner
        self.name = inner.name
        self.anytime = inner.anytime
        self.needs_costs = inner.needs_costs
        self.accepts_costs = inner.accepts_costs

    def check_installed(self) -> None:
        self.inner.check_installed()

    def solve(self, domain: PathLike, problem: PathLike, time_limit: float, *,
              validate: bool = True, distance: Optional[Distance] = None,
              models: Optional[Tuple[Domain, Problem]] = None) -> PlanResult:
        """``models``: the files' ``(Domain, Problem)`` when the caller has read them."""
        from farmbot_rosplan.pddl.reader import load_domain, load_problem
        from farmbot_rosplan.pddl.writer import format_domain, format_problem
        from farmbot_rosplan.planners import val

        started = time.perf_counter()
        try:
            if models is None:
                full = load_domain(domain)
                models = full, load_problem(problem, full)
            full, prob = models
            view = task_view(full)
            grounded = ground_view(view, task_problem(prob, view))
        except FarmbotRosplanError as err:
            return PlanResult(self.name, PlanStatus.ERROR, (), None, time.perf_counter() - started,
                              f"task level: {err}")
        with tempfile.TemporaryDirectory(prefix="farmbot-task-") as tmp:
            view_domain_path = Path(tmp) / "domain-view.pddl"
            view_problem_path = Path(tmp) / "problem-view.pddl"
            view_domain_path.write_text(format_domain(grounded.domain))
            view_problem_path.write_text(format_problem(grounded.problem, grounded.domain))
            left = max(0.1, time_limit - (time.perf_counter() - started))
            result = self.inner.solve(view_domain_path, view_problem_path, left, validate=validate)
        best = result.best
        if best is None:
            return replace(result, wall_time=time.perf_counter() - started,
                           message=_join("task level", result.message))
        try:
            plan = expand(full, prob, grounded.lift(best.plan))
            reason = replay(full, prob, plan)
            if reason:
                raise PddlError(f"the expanded plan does not replay: {reason}")
            validation: Optional[Validation] = val.validate(domain, problem, plan) if validate else None
        except FarmbotRosplanError as err:
            return PlanResult(self.name, PlanStatus.ERROR, (), result.exit_code, time.perf_counter() - started,
                              _join(result.message, f"task level: {err}"), result.log)
        if validation is not None and not validation.valid:
            return PlanResult(self.name, PlanStatus.ERROR, (), result.exit_code, time.perf_counter() - started,
                              _join(result.message, f"task level: VAL rejected the expanded plan "
                                                    f"({validation.message})"), result.log)
        moved = move_cost(plan, distance) if distance is not None else None
        elapsed = time.perf_counter() - started
        found = FoundPlan(plan, elapsed, validation, moved, moved)
        message = _join(result.message, f"task level: {len(grounded.actions)} ground actions, "
                                        f"{len(best.plan.actions)} in the plan, "
                                        f"{len(plan.actions) - len(best.plan.actions)} moves written")
        return PlanResult(self.name, PlanStatus.SOLVED, (found,), result.exit_code, elapsed, message, result.log)


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)
