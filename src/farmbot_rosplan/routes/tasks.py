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

The numeric domains (issue 21: pddl/domain-numeric.pddl, domain-processes.pddl)
are planned so too: their view keeps the numbers (moisture, the crops' values,
the water in ``total-cost``; PDDL+ processes as written) and is given to the
planner lifted (``ground_view`` grounds STRIPS only), which without the moves
is linear in the plants; plants are one class only when their numbers match.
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
from farmbot_rosplan.pddl.reader import load_domain
from farmbot_rosplan.planners.base import Distance, Planner
from farmbot_rosplan.planners.results import FoundPlan, PlanResult, PlanStatus, Validation
from farmbot_rosplan.routes.visits import AT, MOVE, Grounder, replay, start_position

PathLike = Union[str, Path]
TOTAL_COST = "total-cost"
#: The domain names planned at task level: pddl/domain-task.pddl, and pddl/domain-numeric.pddl,
#: whose 3,192 ground moves at 50 positions took ENHSP 8-50 s a transition (issue 21).
TASK_DOMAINS = frozenset({"task-domain-farmbot", "numeric-domain-farmbot", "processes-domain-farmbot"})
#: One plant per class is planned only when that leaves out at least a quarter of the units: with
#: almost every plant its own class (the numeric domains' readings differ from plant to plant) the
#: smaller problem saves nothing, and a planner's search on it may even be slower (ENHSP: 11 s for
#: 49 classes of 51 units, 5 s for all 51, the large garden's watering with the readings of a run).
REDUCE_AT_MOST = 0.75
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
        replace(op, precondition=_without_at(op.precondition), add_effects=_without_at(op.add_effects),
                del_effects=_without_at(op.del_effects))
        for op in domain.operators if op.name != MOVE)
    # a function only the moves read (move-distance) is left out; total-cost stays when an action adds to it
    used = {t.name for op in operators for t in _operator_terms(op)}
    return replace(domain, name=domain.name + VIEW_SUFFIX,
                   predicates=tuple(p for p in domain.predicates if p.name != AT), operators=operators,
                   functions=tuple(f for f in domain.functions if f.name in used), source=None)


def _operator_terms(op: Operator) -> Iterator:
    for numeric in op.numeric_precondition + op.numeric_effects:
        yield from numeric.terms()


def is_numeric(domain: Domain) -> bool:
    """Whether an action of ``domain`` reads or changes a number other than ``total-cost``."""
    return any(t.name != TOTAL_COST for op in domain.operators for t in _operator_terms(op))


def task_problem(problem: Problem, view: Domain) -> Problem:
    """``problem`` for ``task_view``: its ``farmbot-at`` facts and goals left out, and the values of
    functions the view does not declare (the move distances); no metric when the view has no
    ``total-cost``."""
    declared = {f.name for f in view.functions}
    metric = problem.metric if problem.metric is None or problem.metric[1].name in declared else None
    return replace(problem, domain_name=view.name, init=frozenset(a for a in problem.init if a.predicate != AT),
                   goal=_without_at(problem.goal), metric=metric,
                   functions=tuple(f for f in problem.functions if f[0].name in declared))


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


@dataclass(frozen=True)
class Reduction:
    """A problem with one representative per class of interchangeable plants (``problem``), and
    how to give each member of a class the representative's actions (``replicate``).

    Objects linked by facts, goals or function values (position5, plant5, seed5) form a *unit*;
    two units are interchangeable when their facts, goals and numbers (a plant's moisture and its
    crop's values) are the same with every object replaced by its type (units with two objects of
    one type are never merged; a problem with numeric goals is not reduced). The planner then plans one unit
    of each class; ``replicate`` repeats each run of actions on a representative for every member
    of its class. Whether that is a plan is not assumed: the caller replays and validates it, and
    plans the whole problem when it is not."""

    problem: Problem
    members: Mapping[str, Tuple[Mapping[str, str], ...]]   # a class's key -> each member's renaming
    rep_of: Mapping[str, str]                              # an object of a representative -> its class's key
    classes: int
    units: int

    def replicate(self, plan: Plan) -> Optional[Plan]:
        """The plan for every member, or None when a step mixes two classes' representatives."""
        out: List[PlanAction] = []
        run: List[PlanAction] = []
        run_rep: Optional[str] = None

        def flush() -> None:
            if run:
                renamings = self.members[run_rep]
                for renaming in renamings:
                    out.extend(PlanAction(a.name, tuple(renaming.get(x, x) for x in a.args), a.start_time,
                                          a.duration) for a in run)
                run.clear()

        for action in plan.actions:
            reps = {self.rep_of.get(x) for x in action.args} - {None}
            if len(reps) > 1:
                return None
            rep = next(iter(reps), None)
            if rep is None or rep != run_rep:
                flush()
                run_rep = rep
            if rep is None:
                out.append(action)
            else:
                run.append(action)
        flush()
        return Plan(tuple(out))


def reduce_symmetric(problem: Problem) -> Reduction:
    """``problem`` with one unit of each class of interchangeable units (see ``Reduction``)."""
    objects = {o.name: o.type for o in problem.objects}
    parent = {name: name for name in objects}

    def find(a: str) -> str:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    if problem.numeric_goal:     # conditions over numbers: not split into units here
        return Reduction(problem, {}, {}, len(objects), len(objects))
    statements = [(a, None) for a in problem.init] + [(l.atom, l.negated) for l in problem.goal
                                                     if l.atom.predicate != "="]
    # a function's value belongs to its objects' unit: plants with other numbers (moisture, a
    # crop's target) are not interchangeable
    values = problem.functions
    for args in [a.args for a, _ in statements] + [t.args for t, _ in values]:
        own = [x for x in args if x in objects]
        for x in own[1:]:
            parent[find(x)] = find(own[0])
    units: Dict[str, List[str]] = {}
    for name in objects:
        units.setdefault(find(name), []).append(name)
    unit_facts: Dict[str, list] = {root: [] for root in units}
    shared = []
    for atom, negated in statements:
        own = [x for x in atom.args if x in objects]
        (unit_facts[find(own[0])] if own else shared).append((atom, negated))
    unit_values: Dict[str, list] = {root: [] for root in units}
    for term, value in values:
        own = [x for x in term.args if x in objects]
        if own:
            unit_values[find(own[0])].append((term, value))
    classes: Dict[object, List[str]] = {}
    for root, names in units.items():
        types = [objects[n] for n in names]
        if len(set(types)) != len(types) or not unit_facts[root]:
            key: object = ("alone", root)      # not canonical by type, or nothing to plan: kept as it is
        else:
            key = frozenset((a.predicate, tuple(objects.get(x, "=" + x) for x in a.args), neg)
                            for a, neg in unit_facts[root]) | frozenset(
                ("=" + t.name, tuple(objects.get(x, "=" + x) for x in t.args), v) for t, v in unit_values[root])
        classes.setdefault(key, []).append(root)
    keep: Set[str] = set()
    members: Dict[str, Tuple[Dict[str, str], ...]] = {}
    rep_of: Dict[str, str] = {}
    for roots in classes.values():
        rep = roots[0]
        keep.add(rep)
        by_type = {objects[n]: n for n in units[rep]}
        members[rep] = tuple({by_type[objects[n]]: n for n in units[r]} for r in roots)
        rep_of.update((n, rep) for n in units[rep])
    kept_objects = tuple(o for o in problem.objects if find(o.name) in keep)
    init = frozenset(a for a, neg in statements if neg is None
                     and all(find(x) in keep for x in a.args if x in objects))
    goal = tuple(l for l in problem.goal
                 if l.atom.predicate == "=" or all(find(x) in keep for x in l.atom.args if x in objects))
    functions = tuple((t, v) for t, v in values if all(find(x) in keep for x in t.args if x in objects))
    reduced = replace(problem, objects=kept_objects, init=init, goal=goal, functions=functions)
    return Reduction(reduced, members, rep_of, len(classes), len(units))


def needed_position(domain: Domain, action: PlanAction, grounder: Optional[Grounder] = None) -> Optional[str]:
    """Where ``action`` must be done (its ``farmbot-at`` precondition), None for bookkeeping."""
    op = (grounder or Grounder(domain))(action)
    places = {lit.atom.args[0] for lit in op.precondition if lit.atom.predicate == AT and not lit.negated}
    if len(places) > 1:
        raise PddlError(f"{action}: needs the FarmBot at {len(places)} positions at once: {' '.join(sorted(places))}")
    return next(iter(places), None)


def expand(domain: Domain, problem: Problem, task_plan: Plan, grounder: Optional[Grounder] = None) -> Plan:
    """The task plan with a ``(move here there)`` before each action done somewhere else, and one
    at the end when the goal says where the FarmBot ends: a plan of the full domain, in the task
    plan's order (the route optimiser orders it)."""
    grounder = grounder or Grounder(domain)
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

    ``solve(domain, problem, ...)`` takes the FULL domain and problem files (the KB's). It plans
    first one plant of each class of interchangeable plants (``reduce_symmetric``; ``symmetry``),
    repeats the plan for each member and writes the moves; when that is not a plan of the full
    problem (it does not replay), it plans the whole view. Either way the planner reads a grounded
    view (``ground_view``) in a temporary directory, VAL checks its plan against that view when
    ``validate`` (the inner planner's own check), and the expanded plan is replayed and checked by
    VAL against the full files. The plan is in the task plan's order; the route optimiser
    orders the visits after it.
    """

    def __init__(self, inner: Planner, symmetry: bool = True):
        self.inner = inner
        self.symmetry = symmetry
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
        from farmbot_rosplan.pddl.reader import load_problem
        from farmbot_rosplan.planners import val

        started = time.perf_counter()

        def failed(status: PlanStatus, message: str, result: Optional[PlanResult] = None) -> PlanResult:
            return PlanResult(self.name, status, (), result.exit_code if result else None,
                              time.perf_counter() - started, message, result.log if result else "")

        try:
            if models is None:
                full = load_domain(domain)
                models = full, load_problem(problem, full)
            full, prob = models
            grounder = Grounder(full)
            view = task_view(full)
            whole = task_problem(prob, view)
        except (FarmbotRosplanError, OSError) as err:
            return failed(PlanStatus.ERROR, f"task level: {err}")
        notes: List[str] = []
        plan: Optional[Plan] = None
        result: Optional[PlanResult] = None
        validation: Optional[Validation] = None
        reduction = reduce_symmetric(whole) if self.symmetry else None
        if reduction is not None and reduction.classes <= REDUCE_AT_MOST * reduction.units:
            result, lifted, grounded = self._plan_view(view, reduction.problem, time_limit, started, validate)
            if lifted is not None:
                copied = reduction.replicate(lifted)
                reason = "a step mixes two classes" if copied is None else ""
                if copied is not None:
                    plan = expand(full, prob, copied, grounder)
                    reason = replay(full, prob, plan, grounder)
                    if not reason and validate and is_numeric(view):   # the numbers replay only in VAL
                        try:
                            validation = val.validate(domain, problem, plan)
                        except FarmbotRosplanError as err:
                            return failed(PlanStatus.ERROR, _join(result.message, f"task level: VAL: {err}"), result)
                        reason = "" if validation.valid else f"VAL: {validation.message}"
                if reason:
                    plan, validation = None, None
                    notes.append(f"the plan of one plant per class is no plan of all ({reason}): "
                                 f"planned all {reduction.units} units")
                else:
                    notes.append(f"{reduction.classes} classes of {reduction.units} units planned, "
                                 f"{len(lifted.actions)} task actions for them, {len(copied.actions)} for all")
            else:
                notes.append(f"one plant per class: {result.message or result.status.value}")
        if plan is None:
            result, lifted, grounded = self._plan_view(view, whole, time_limit, started, validate)
            if lifted is None:
                return replace(result, wall_time=time.perf_counter() - started,
                               message=_join(result.message, "task level", *notes))
            plan = expand(full, prob, lifted, grounder)
            reason = replay(full, prob, plan, grounder)
            if reason:
                return failed(PlanStatus.ERROR, _join(result.message, f"task level: the expanded plan does "
                                                                      f"not replay: {reason}"), result)
            notes.append((f"{len(grounded.actions)} ground actions" if grounded is not None else "the view lifted")
                         + f", {len(lifted.actions)} in the plan")
        try:
            if validation is None and validate:
                validation = val.validate(domain, problem, plan)
        except FarmbotRosplanError as err:
            return failed(PlanStatus.ERROR, _join(result.message, f"task level: VAL: {err}"), result)
        if validation is not None and not validation.valid:
            return failed(PlanStatus.ERROR, _join(result.message, f"task level: VAL rejected the expanded "
                                                                  f"plan ({validation.message})"), result)
        moved = move_cost(plan, distance) if distance is not None else None
        # FoundPlan's cost: VAL's value where the problem has a metric (the numeric domains: moves and water)
        cost = validation.value if validation is not None and validation.value is not None and prob.metric else moved
        elapsed = time.perf_counter() - started
        moves = sum(1 for a in plan.actions if a.name == MOVE)
        message = _join(result.message, "task level: " + "; ".join(notes) + f"; {moves} moves written")
        return PlanResult(self.name, PlanStatus.SOLVED, (FoundPlan(plan, elapsed, validation, cost, moved),),
                          result.exit_code, elapsed, message, result.log)

    def _plan_view(self, view: Domain, problem: Problem, time_limit: float, started: float,
                   validate: bool) -> Tuple[PlanResult, Optional[Plan], Optional[GroundView]]:
        """The inner planner on the grounded view of ``problem``: its result and its best plan in
        the view's actions (None when there is none)."""
        from farmbot_rosplan.pddl.writer import format_domain, format_problem

        grounded: Optional[GroundView] = None
        if is_numeric(view):
            # numbers per object (moisture): the planner grounds the view itself, which without the
            # moves is linear in the plants (ENHSP: 1.1 s instead of 8-50 s at 50 positions)
            files = (view, problem)
        else:
            try:
                grounded = ground_view(view, problem)
            except FarmbotRosplanError as err:
                return PlanResult(self.name, PlanStatus.ERROR, (), None, 0.0, f"task level: {err}"), None, None
            files = (grounded.domain, grounded.problem)
        with tempfile.TemporaryDirectory(prefix="farmbot-task-") as tmp:
            domain_path = Path(tmp) / "domain-view.pddl"
            problem_path = Path(tmp) / "problem-view.pddl"
            domain_path.write_text(format_domain(files[0]))
            problem_path.write_text(format_problem(files[1], files[0]))
            left = max(0.1, time_limit - (time.perf_counter() - started))
            result = self.inner.solve(domain_path, problem_path, left, validate=validate)
        if result.best is None:
            return result, None, grounded
        if grounded is None:
            return result, result.best.plan, None
        try:
            return result, grounded.lift(result.best.plan), grounded
        except FarmbotRosplanError as err:
            return replace(result, message=_join(result.message, f"task level: {err}")), None, grounded


def at_task_level(planner: Planner, domain: PathLike) -> Planner:
    """``planner`` wrapped in ``TaskLevelPlanner`` when the domain file is planned at task level
    (``TASK_DOMAINS``), else itself: the planner interface and the ``plan`` command both ask here."""
    if Path(domain).is_file() and is_task_level(load_domain(domain)):
        return TaskLevelPlanner(planner)
    return planner


def _join(*parts: str) -> str:
    return "; ".join(p for p in parts if p)
