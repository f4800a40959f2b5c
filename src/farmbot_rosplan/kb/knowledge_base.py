"""The knowledge base: ROSPlan's semantics over a PDDL domain, without ROS.

ROSPlan's rules kept: items match by position and case-insensitively, an
empty value is a wildcard, adding an existing fact is a no-op, adding the
opposite-sign twin of a stored fact flips its sign, removing an instance
removes every fact and function naming it, ``assign_op`` applies =, +=, -=,
*=, /=. What ROSPlan lacks and this adds: every update is checked against the
domain (unknown predicate or function, wrong arity, unknown object, object of
the wrong type) and refused with a reason, leaving the KB unchanged;
``update_array`` is all-or-nothing; ``reset`` restores the loaded problem;
``apply_effects`` applies an action's delete, add and numeric effects.

Queries use the closed-world reading PDDL planners use: a negated FACT query
is true when no positive fact matches it (an explicitly negative fact, or
none at all).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, Optional, Sequence, Tuple

from farmbot_rosplan.errors import KnowledgeError, PddlError, clip
from farmbot_rosplan.kb.items import AssignOp, Expression, ItemKind, KnowledgeItem, QueryResult, UpdateKind
from farmbot_rosplan.kb.numeric_goals import comparison_to_json, to_comparison, to_inequality
from farmbot_rosplan.pddl.model import Expression as PddlExpression
from farmbot_rosplan.pddl.model import (OBJECT, PDDL_NAME_RULE, Atom, Domain, FunctionTerm, Literal, Operator,
                                        Problem, Signature, TypedName, evaluate, is_pddl_name)

log = logging.getLogger(__name__)

_ADD_LIKE = (UpdateKind.ADD_KNOWLEDGE, UpdateKind.ADD_GOAL)


@dataclass
class _State:
    """The mutable part of the KB; copied so that updates are all-or-nothing."""
    instances: Dict[str, str] = field(default_factory=dict)            # name -> type
    facts: Dict[str, Dict[Tuple[str, ...], bool]] = field(default_factory=dict)   # pred -> args -> negated
    functions: Dict[str, Dict[Tuple[str, ...], float]] = field(default_factory=dict)
    goals: Dict[Tuple[str, Tuple[str, ...]], bool] = field(default_factory=dict)  # (pred, args) -> negated
    metric: Optional[Tuple[str, FunctionTerm]] = None
    #: numeric goals (issue 21: INEQUALITY items, kept as pddl.model.Comparison), a conjunction with goals
    numeric_goals: Tuple = ()

    def copy(self) -> "_State":
        return _State(dict(self.instances),
                      {p: dict(a) for p, a in self.facts.items()},
                      {f: dict(a) for f, a in self.functions.items()},
                      dict(self.goals), self.metric, self.numeric_goals)


#: The numeric domains' amounts (pddl/domain-numeric.pddl, domain-processes.pddl): never negative;
#: the percentages among them (soil moisture) at most 100. Checked on every write.
AMOUNT_FUNCTIONS = frozenset({"moisture", "target", "maximum", "ml-per-percent", "water-used", "water-weight",
                              "threshold", "loss-per-second", "horizon", "waited"})
PERCENT_FUNCTIONS = frozenset({"moisture", "target", "maximum", "threshold"})


def _check_amount(name: str, args: Sequence[str], value: float) -> None:
    if name in AMOUNT_FUNCTIONS and value < 0:
        raise KnowledgeError(f"({' '.join([name, *args])}) = {value:g}: an amount cannot be negative")
    if name in PERCENT_FUNCTIONS and value > 100:
        raise KnowledgeError(f"({' '.join([name, *args])}) = {value:g}: a moisture % cannot pass 100")


def _matches(pattern: Sequence[str], args: Sequence[str]) -> bool:
    return len(pattern) == len(args) and all(p == "" or p == a for p, a in zip(pattern, args))


class KnowledgeBase:
    """The state of the world and the goals, over one PDDL domain.

    Not thread-safe by itself: the ROS node serialises calls with a lock.
    """

    def __init__(self, domain: Domain):
        self.domain = domain        # every name check goes through it (names are lower-case there)
        self._state = _State()
        self._initial: Optional[Problem] = None

    # ------------------------------------------------------------------ domain

    @property
    def domain_name(self) -> str:
        return self.domain.name

    def types(self) -> Tuple[Tuple[str, str], ...]:
        """(type, supertype) pairs; supertype "" for types directly under object."""
        return tuple((t.name, "" if t.type == OBJECT else t.type) for t in self.domain.types if t.name != OBJECT)

    def operator(self, name: str) -> Operator:
        try:
            return self.domain.operator(name)
        except PddlError:
            raise KnowledgeError(f"unknown operator {name!r}; the domain {self.domain.name!r} has: "
                                 f"{', '.join(sorted(o.name for o in self.domain.operators))}") from None

    def operator_names(self) -> Tuple[str, ...]:
        return tuple(o.name for o in self.domain.operators)

    def predicate(self, name: str) -> Signature:
        try:
            return self.domain.predicate(name)
        except PddlError:
            raise KnowledgeError(f"unknown predicate {name!r}; the domain {self.domain.name!r} has: "
                                 f"{', '.join(sorted(p.name for p in self.domain.predicates))}") from None

    def is_subtype(self, type_name: str, super_name: str) -> bool:
        return self.domain.is_subtype(type_name.lower(), super_name.lower())

    def object_type(self, name: str) -> Optional[str]:
        """The type of an instance or constant, None if there is no such object."""
        name = name.lower()
        return self._state.instances.get(name) or self.domain.constant_type(name)

    def _signature(self, what: str, name: str) -> Optional[Signature]:
        """The domain's predicate or function ``name``, None when it has none."""
        try:
            return self.domain.predicate(name) if what == "predicate" else self.domain.function(name)
        except PddlError:
            return None

    def _type_names(self) -> Tuple[str, ...]:
        return tuple(sorted({OBJECT, *(t.name for t in self.domain.types)}))

    # ------------------------------------------------------------------ loading

    def load_problem(self, problem: Problem) -> None:
        """Replace the state by ``problem``'s objects, init, functions, goals and metric.

        The problem is kept for ``reset``. Raises KnowledgeError (KB unchanged)
        when the problem does not fit the domain.
        """
        state = self._state_of(problem)
        self._state = state
        self._initial = problem
        log.info("loaded problem %s: %d objects, %d facts, %d functions, %d goals",
                 problem.name, len(state.instances), sum(len(a) for a in state.facts.values()),
                 sum(len(a) for a in state.functions.values()), len(state.goals))

    def state_json(self, functions: bool = True) -> dict:
        """The state as plain JSON values, in store.codec's problem form (for the farm store,
        after every update: no Problem is built, which takes 40 ms on the 50-position garden).
        ``functions=False`` leaves the function values out (see ``function_tables``)."""
        st = self._state
        out = {"name": "stored", "domain": self.domain.name,
                "objects": [[n, t] for n, t in st.instances.items()],
                "init": [[p, *args] for p, table in st.facts.items() for args, neg in table.items() if not neg],
                "goal": [[p, list(args), neg] for (p, args), neg in st.goals.items()],
                **({"numeric_goal": [comparison_to_json(c) for c in st.numeric_goals]} if st.numeric_goals else {}),
                "metric": [st.metric[0], st.metric[1].name, list(st.metric[1].args)] if st.metric else None}
        if functions:
            out["functions"] = [[f, list(args), v] for f, table in st.functions.items() for args, v in table.items()]
        return out

    def function_tables(self) -> Dict[str, Dict[Tuple[str, ...], float]]:
        """A copy of each function's values (args -> value): cheap to copy and to compare."""
        return {f: dict(table) for f, table in self._state.functions.items()}

    def fact_tables(self) -> Dict[str, Dict[Tuple[str, ...], bool]]:
        """A copy of each predicate's facts (args -> negated), as ``function_tables``: the farm
        store rewrites only the predicates an update changed (issue 20: 4,000 facts at 1,000 plants)."""
        return {p: dict(table) for p, table in self._state.facts.items()}

    def instance_table(self) -> Dict[str, str]:
        """A copy of the objects (name -> type)."""
        return dict(self._state.instances)

    def goal_table(self) -> Dict[Tuple[str, Tuple[str, ...]], bool]:
        """A copy of the goals ((predicate, args) -> negated)."""
        return dict(self._state.goals)

    def metric_term(self) -> Optional[Tuple[str, FunctionTerm]]:
        """The metric as (minimize or maximize, its function term); None without one."""
        return self._state.metric

    def restore(self, problem: Problem) -> None:
        """Replace the state by a stored one (``problem``), keeping the loaded problem for
        ``reset``. KnowledgeError (KB unchanged) when it does not fit the domain."""
        self._state = self._state_of(problem)

    def _state_of(self, problem: Problem) -> _State:
        saved = self._state
        self._state = _State()
        try:
            for obj in problem.objects:
                self._add_instance(KnowledgeItem(ItemKind.INSTANCE, name=obj.name, type=obj.type))
            for atom in sorted(problem.init, key=lambda a: (a.predicate, a.args)):
                self._add_fact(self._fact_item(atom.predicate, atom.args))
            for term, value in problem.functions:
                self._add_function(self._function_item(term.name, term.args, value))
            for lit in problem.goal:
                self._add_goal(self._fact_item(lit.atom.predicate, lit.atom.args, lit.negated))
            for comparison in problem.numeric_goal:
                self._add_goal(KnowledgeItem(ItemKind.INEQUALITY, inequality=to_inequality(comparison)))
            if problem.metric is not None:
                direction, term = problem.metric
                self._check_atom("function", term.name, term.args, allow_wildcards=False)
                self._state.metric = (direction.lower(), FunctionTerm(term.name.lower(), tuple(a.lower() for a in term.args)))
            return self._state
        except KnowledgeError as err:
            raise KnowledgeError(f"problem {problem.name!r} does not fit domain {self.domain.name!r}: {err.reason}",
                                 source=problem_source(problem)) from None
        finally:
            self._state = saved

    def reset(self) -> None:
        """Back to the loaded problem (or empty when none was loaded)."""
        if self._initial is None:
            self.clear()
        else:
            self._state = self._state_of(self._initial)

    def clear(self) -> None:
        """Remove instances, facts, functions, goals and the metric (constants stay)."""
        self._state = _State()

    # ------------------------------------------------------------------ fetching

    def instances(self, type_name: str = "", include_constants: bool = False,
                  include_subtypes: bool = True) -> Tuple[str, ...]:
        type_name = (type_name or "").lower()
        objects = list(self._state.instances.items())
        if include_constants:
            objects = [(c.name, c.type) for c in self.domain.constants] + objects

        def wanted(t):
            if not type_name:
                return True
            return self.is_subtype(t, type_name) if include_subtypes else t == type_name
        return tuple(name for name, t in objects if wanted(t))

    def instance_items(self) -> Tuple[KnowledgeItem, ...]:
        return tuple(KnowledgeItem(ItemKind.INSTANCE, name=n, type=t) for n, t in self._state.instances.items())

    def propositions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        name = (name or "").lower()
        out = []
        for pred, table in self._state.facts.items():
            if name and pred != name:
                continue
            for args, negated in table.items():
                out.append(self._fact_item(pred, args, negated))
        return tuple(out)

    def functions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        name = (name or "").lower()
        out = []
        for fn, table in self._state.functions.items():
            if name and fn != name:
                continue
            for args, value in table.items():
                out.append(self._function_item(fn, args, value))
        return tuple(out)

    def function_value(self, name: str, args: Sequence[str] = ()) -> Optional[float]:
        return self._state.functions.get(name.lower(), {}).get(tuple(a.lower() for a in args))

    def goals(self) -> Tuple[KnowledgeItem, ...]:
        return tuple(self._fact_item(p, a, neg) for (p, a), neg in self._state.goals.items()) + \
            tuple(KnowledgeItem(ItemKind.INEQUALITY, inequality=to_inequality(c)) for c in self._state.numeric_goals)

    def metric(self) -> Optional[KnowledgeItem]:
        if self._state.metric is None:
            return None
        direction, term = self._state.metric
        return KnowledgeItem(ItemKind.EXPRESSION, optimization=direction,
                             expression=Expression.function(term.name, term.args))

    def goal_achieved(self) -> bool:
        if not self.holds(Literal(Atom(p, a), neg) for (p, a), neg in self._state.goals.items()):
            return False
        return all(self._query_one(item) for item in self.goals() if item.kind == ItemKind.INEQUALITY)

    # ------------------------------------------------------------------ queries

    def query(self, items: Iterable[KnowledgeItem]) -> QueryResult:
        results, false_items = [], []
        for item in items:
            ok = self._query_one(item)
            results.append(ok)
            if not ok:
                false_items.append(item)
        return QueryResult(all(results), tuple(results), tuple(false_items))

    def _query_one(self, item: KnowledgeItem) -> bool:
        if item.kind == ItemKind.INSTANCE:
            if item.name:
                t = self.object_type(item.name)
                return t is not None and (not item.type or self.is_subtype(t, item.type))
            return bool(self.instances(item.type, include_constants=True))
        if item.kind == ItemKind.FACT:
            if not item.name:
                return any(not neg for table in self._state.facts.values() for neg in table.values())
            if self._signature("predicate", item.name) is None:
                # ROSPlan answers false; say why in the log, since the response has no room for it
                log.warning("query of unknown predicate %r: false", clip(item.name, 80))
            table = self._state.facts.get(item.name, {})
            positive = self._any_match(table, item.args, want=lambda neg: not neg)
            return (not positive) if item.negated else positive
        if item.kind == ItemKind.FUNCTION:
            table = self._state.functions.get(item.name, {})
            return self._any_match(table, item.args, want=lambda v: True)
        if item.kind == ItemKind.INEQUALITY:
            if item.inequality is None:
                return False
            try:
                return item.inequality.holds(self._lookup)
            except KnowledgeError as err:
                log.warning("inequality not evaluated: %s", err)
                return False
        return False

    @staticmethod
    def _any_match(table, pattern, want) -> bool:
        pattern = tuple(pattern)
        if "" not in pattern:
            return pattern in table and want(table[pattern])
        return any(want(v) for args, v in table.items() if _matches(pattern, args))

    def _lookup(self, name: str, args: Sequence[str]) -> float:
        value = self.function_value(name, args)
        if value is None:
            raise KnowledgeError(f"function ({' '.join([name, *args])}) has no value")
        return value

    def holds(self, literals: Iterable[Literal]) -> bool:
        """True when every literal holds (closed world; equality compares objects)."""
        for lit in literals:
            atom = lit.atom
            if atom.predicate == "=":
                truth = atom.args[0].lower() == atom.args[1].lower()
            else:
                table = self._state.facts.get(atom.predicate.lower(), {})
                truth = table.get(tuple(a.lower() for a in atom.args)) is False
            if truth == lit.negated:
                return False
        return True

    # ------------------------------------------------------------------ updates

    def update(self, kind: UpdateKind, item: KnowledgeItem) -> None:
        self.update_array((kind,), (item,))

    def update_array(self, kinds: Sequence[int], items: Sequence[KnowledgeItem]) -> None:
        """Apply the updates in order, all or nothing.

        Raises KnowledgeError naming the refused update and why; the KB is then
        unchanged.
        """
        kinds, items = list(kinds), list(items)
        if len(kinds) != len(items):
            raise KnowledgeError(f"{len(kinds)} update types for {len(items)} knowledge items")
        saved = self._state
        # each single update checks everything before it writes; several need a copy to roll back
        if len(items) > 1:
            self._state = saved.copy()
        try:
            for index, (kind, item) in enumerate(zip(kinds, items)):
                try:
                    self._apply(UpdateKind(kind), item)
                except ValueError:
                    raise KnowledgeError(f"update_type {kind!r} is not one of "
                                         f"{', '.join(f'{k.name}={k.value}' for k in UpdateKind)}") from None
                except KnowledgeError as err:
                    where = f"update {index} ({_kind_name(kind)} {item})" if len(items) > 1 else \
                        f"{_kind_name(kind)} {item}"
                    raise KnowledgeError(f"{where} refused: {err.reason}") from None
        except KnowledgeError:
            self._state = saved
            raise

    def _apply(self, kind: UpdateKind, item: KnowledgeItem) -> None:
        if kind == UpdateKind.ADD_KNOWLEDGE:
            {ItemKind.INSTANCE: self._add_instance, ItemKind.FACT: self._add_fact,
             ItemKind.FUNCTION: self._add_function}.get(item.kind, self._cannot("add as knowledge"))(item)
        elif kind == UpdateKind.REMOVE_KNOWLEDGE:
            {ItemKind.INSTANCE: self._remove_instance, ItemKind.FACT: self._remove_fact,
             ItemKind.FUNCTION: self._remove_function}.get(item.kind, self._cannot("remove as knowledge"))(item)
        elif kind == UpdateKind.ADD_GOAL:
            self._add_goal(item)
        elif kind == UpdateKind.REMOVE_GOAL:
            self._remove_goal(item)
        elif kind == UpdateKind.ADD_METRIC:
            self._add_metric(item)
        elif kind == UpdateKind.REMOVE_METRIC:
            self._state.metric = None

    @staticmethod
    def _cannot(what):
        def refuse(item):
            raise KnowledgeError(f"a {item.kind.name} item cannot be used to {what}")
        return refuse

    # checks ---------------------------------------------------------------

    def _check_atom(self, what: str, name: str, args: Sequence[str], allow_wildcards: bool):
        sig = self._signature(what, name)
        if sig is None:
            known = ", ".join(sorted(s.name for s in (self.domain.predicates if what == "predicate"
                                                      else self.domain.functions))) or "none"
            raise KnowledgeError(f"unknown {what} {name!r}; the domain {self.domain.name!r} has: {known}")
        params = sig.parameters
        if len(args) != len(params):
            shown = " ".join(f"?{p.name} - {p.type}" for p in params)
            raise KnowledgeError(f"{what} {name} takes {len(params)} argument(s) ({name} {shown}), got {len(args)}")
        for index, (arg, param) in enumerate(zip(args, params)):
            if arg == "":
                if not allow_wildcards:
                    raise KnowledgeError(f"argument {index + 1} (?{param.name}) of {name} is empty; "
                                         f"a wildcard is allowed only when removing or querying")
                continue
            t = self.object_type(arg)
            if t is None:
                raise KnowledgeError(f"unknown object {arg!r} (argument {index + 1}, ?{param.name} - {param.type}, "
                                     f"of {name}); add it as an instance first")
            if not self.is_subtype(t, param.type):
                raise KnowledgeError(f"object {arg!r} is a {t}, not a {param.type.lower()} "
                                     f"(argument {index + 1}, ?{param.name}, of {name})")

    def _fact_item(self, pred: str, args: Sequence[str], negated: bool = False) -> KnowledgeItem:
        sig = self._signature("predicate", pred)
        keys = [p.name for p in sig.parameters] if sig and len(sig.parameters) == len(args) else [""] * len(args)
        return KnowledgeItem(ItemKind.FACT, name=pred, values=tuple(zip(keys, args)), negated=negated)

    def _function_item(self, fn: str, args: Sequence[str], value: float) -> KnowledgeItem:
        sig = self._signature("function", fn)
        keys = [p.name for p in sig.parameters] if sig and len(sig.parameters) == len(args) else [""] * len(args)
        return KnowledgeItem(ItemKind.FUNCTION, name=fn, values=tuple(zip(keys, args)), function_value=value)

    # instances ------------------------------------------------------------

    def _add_instance(self, item: KnowledgeItem) -> None:
        if not item.name:
            raise KnowledgeError("an instance needs a name (instance_name is empty)")
        if not is_pddl_name(item.name):
            raise KnowledgeError(f"{item.name!r} is not a PDDL name ({PDDL_NAME_RULE})")
        if not self.domain.has_type(item.type):
            raise KnowledgeError(f"unknown type {item.type!r} for instance {item.name!r}; the domain has: "
                                 f"{', '.join(self._type_names())}")
        constant_type = self.domain.constant_type(item.name)
        if constant_type is not None:
            raise KnowledgeError(f"{item.name!r} is a constant of the domain (a {constant_type})")
        known = self._state.instances.get(item.name)
        if known is not None and known != item.type:
            raise KnowledgeError(f"instance {item.name!r} exists already as a {known}, not a {item.type}")
        if known is None:
            self._state.instances[item.name] = item.type

    def _remove_instance(self, item: KnowledgeItem) -> None:
        if item.name:
            if self.domain.constant_type(item.name) is not None:
                raise KnowledgeError(f"{item.name!r} is a constant of the domain and cannot be removed")
            known = self._state.instances.get(item.name)
            if known is None:
                raise KnowledgeError(f"there is no instance {item.name!r}")
            if item.type and known != item.type:
                raise KnowledgeError(f"instance {item.name!r} is a {known}, not a {item.type}")
            names = {item.name}
        else:
            if item.type and not self.domain.has_type(item.type):
                raise KnowledgeError(f"unknown type {item.type!r}")
            names = {n for n, t in self._state.instances.items() if not item.type or t == item.type}
        st = self._state
        for name in names:
            del st.instances[name]
        for table in list(st.facts.values()) + list(st.functions.values()):
            for args in [a for a in table if names.intersection(a)]:
                del table[args]
        for key in [k for k in st.goals if names.intersection(k[1])]:
            del st.goals[key]
        if st.metric is not None and names.intersection(st.metric[1].args):
            st.metric = None

    # facts ----------------------------------------------------------------

    def _add_fact(self, item: KnowledgeItem) -> None:
        self._check_atom("predicate", item.name, item.args, allow_wildcards=False)
        table = self._state.facts.setdefault(item.name, {})
        stored = table.get(item.args)
        if stored is None or stored != item.negated:
            # a new fact, or the opposite-sign twin whose sign flips
            table[item.args] = item.negated

    def _remove_fact(self, item: KnowledgeItem) -> None:
        if not item.name:
            # ROSPlan: an empty attribute name matches every fact
            self._state.facts.clear()
            return
        self._check_atom("predicate", item.name, item.args, allow_wildcards=True)
        table = self._state.facts.get(item.name, {})
        if "" not in item.args:     # fully bound: one lookup, not a scan
            if table.get(item.args) == item.negated:
                del table[item.args]
            return
        for args in [a for a, neg in table.items() if neg == item.negated and _matches(item.args, a)]:
            del table[args]

    # functions ------------------------------------------------------------

    def _add_function(self, item: KnowledgeItem) -> None:
        self._check_atom("function", item.name, item.args, allow_wildcards=False)
        table = self._state.functions.setdefault(item.name, {})
        old = table.get(item.args)
        try:
            op = AssignOp(item.assign_op)
        except ValueError:
            raise KnowledgeError(f"assign_op {item.assign_op} is not one of "
                                 f"{', '.join(f'{k.name}={k.value}' for k in AssignOp)}") from None
        value = _assign(op, old, item.function_value, str(item))
        _check_amount(item.name, item.args, value)
        table[item.args] = value

    def _remove_function(self, item: KnowledgeItem) -> None:
        self._check_atom("function", item.name, item.args, allow_wildcards=True)
        table = self._state.functions.get(item.name, {})
        if "" not in item.args:
            table.pop(item.args, None)
            return
        for args in [a for a in table if _matches(item.args, a)]:
            del table[args]

    # goals and metric -----------------------------------------------------

    def _add_goal(self, item: KnowledgeItem) -> None:
        if item.kind == ItemKind.INEQUALITY:     # a numeric goal (issue 21), over the domain's functions
            if item.inequality is None:
                raise KnowledgeError("an INEQUALITY goal needs its inequality")
            comparison = to_comparison(item.inequality)
            for term in comparison.terms():
                self._check_atom("function", term.name, term.args, allow_wildcards=False)
            if comparison not in self._state.numeric_goals:
                self._state.numeric_goals = self._state.numeric_goals + (comparison,)
            return
        if item.kind != ItemKind.FACT:
            raise KnowledgeError(f"only FACT goals and numeric (INEQUALITY) goals are supported (a conjunction), "
                                 f"not {item.kind.name}")
        self._check_atom("predicate", item.name, item.args, allow_wildcards=False)
        self._state.goals[(item.name, item.args)] = item.negated

    def _remove_goal(self, item: KnowledgeItem) -> None:
        if item.kind == ItemKind.INEQUALITY:     # that one, or every numeric goal when none is given
            gone = to_comparison(item.inequality) if item.inequality is not None else None
            self._state.numeric_goals = tuple(c for c in self._state.numeric_goals if gone is not None and c != gone)
            return
        if item.kind != ItemKind.FACT:
            raise KnowledgeError(f"only FACT goals and numeric (INEQUALITY) goals are supported, not {item.kind.name}")
        if not item.name:
            self._state.goals.clear()
            self._state.numeric_goals = ()
            return
        self._check_atom("predicate", item.name, item.args, allow_wildcards=True)
        for key in [k for k, neg in self._state.goals.items()
                    if k[0] == item.name and neg == item.negated and _matches(item.args, k[1])]:
            del self._state.goals[key]

    def _add_metric(self, item: KnowledgeItem) -> None:
        if item.kind != ItemKind.EXPRESSION:
            raise KnowledgeError(f"a metric is an EXPRESSION item, not {item.kind.name}")
        if item.optimization not in ("minimize", "maximize"):
            raise KnowledgeError(f"metric optimization {item.optimization!r} is not minimize or maximize")
        tokens = item.expression.tokens if item.expression else ()
        if len(tokens) != 1 or tokens[0].kind != "function":
            raise KnowledgeError("only a metric over one function, such as (total-cost), is supported")
        token = tokens[0]
        self._check_atom("function", token.function, token.args, allow_wildcards=False)
        self._state.metric = (item.optimization, FunctionTerm(token.function, token.args))

    # ------------------------------------------------------------------ effects

    def apply_effects(self, ground_op) -> None:
        """Apply a ground operator's effects: delete, then add, then numeric.

        All or nothing: a KnowledgeError (for instance a numeric effect over a
        function with no value) leaves the KB unchanged.
        """
        label = f"({' '.join([ground_op.name, *ground_op.args])})"
        try:
            # everything is checked and computed first, then written: no copy of the state
            adds = []
            for atom in ground_op.add_effects:
                item = self._fact_item(atom.predicate, tuple(a.lower() for a in atom.args))
                self._check_atom("predicate", item.name, item.args, allow_wildcards=False)
                adds.append(item)
            new_values: Dict[Tuple[str, Tuple[str, ...]], float] = {}
            for effect in ground_op.numeric_effects:
                key, value = self._numeric_value(effect, new_values)
                new_values[key] = value
        except KnowledgeError as err:
            raise KnowledgeError(f"effects of {label} not applied: {err.reason}") from None
        st = self._state
        for atom in ground_op.del_effects:
            st.facts.get(atom.predicate.lower(), {}).pop(tuple(a.lower() for a in atom.args), None)
        for item in adds:
            st.facts.setdefault(item.name, {})[item.args] = False
        for (name, args), value in new_values.items():
            st.functions.setdefault(name, {})[args] = value

    _NUMERIC_OPS = {"increase": AssignOp.INCREASE, "decrease": AssignOp.DECREASE, "assign": AssignOp.ASSIGN,
                    "scale-up": AssignOp.SCALE_UP, "scale-down": AssignOp.SCALE_DOWN}

    def _numeric_value(self, effect, pending):
        fluent = effect.fluent
        key = (fluent.name.lower(), tuple(a.lower() for a in fluent.args))
        self._check_atom("function", key[0], key[1], allow_wildcards=False)

        def current(k):
            return pending[k] if k in pending else self.function_value(*k)
        if isinstance(effect.value, (int, float)):
            value = float(effect.value)
        elif isinstance(effect.value, PddlExpression):
            # PDDL 2.1: an effect's expression is evaluated in the state before the action
            value = self._evaluate(effect.value)
        else:
            vkey = (effect.value.name.lower(), tuple(a.lower() for a in effect.value.args))
            value = current(vkey)
            if value is None:
                raise KnowledgeError(f"function ({' '.join([vkey[0], *vkey[1]])}) has no value")
        try:
            op = self._NUMERIC_OPS[effect.op]
        except KeyError:
            raise KnowledgeError(f"numeric effect {effect.op!r} is not one of {', '.join(self._NUMERIC_OPS)}") from None
        new = _assign(op, current(key), value, f"({' '.join([key[0], *key[1]])})")
        _check_amount(key[0], key[1], new)
        return key, new

    def _evaluate(self, expr) -> float:
        """A numeric expression (pddl.model.Expression) over the current function values."""
        try:
            return evaluate(expr, lambda t: self._lookup(t.name.lower(), tuple(x.lower() for x in t.args)))
        except PddlError as err:          # division by zero: the KB's own error, as before
            raise KnowledgeError(str(err)) from None

    # ------------------------------------------------------------------ problem

    def to_problem(self, name: str = "task") -> Problem:
        """The current state as a PDDL problem (objects without the domain's
        constants, positive facts, functions, goals, metric)."""
        st = self._state
        objects = tuple(TypedName(n, t) for n, t in st.instances.items())
        init = frozenset(Atom(p, args) for p, table in st.facts.items() for args, neg in table.items() if not neg)
        functions = tuple((FunctionTerm(f, args), value) for f, table in st.functions.items()
                          for args, value in table.items())
        goal = tuple(Literal(Atom(p, args), neg) for (p, args), neg in st.goals.items())
        return Problem(name=name, domain_name=self.domain.name, objects=objects, init=init,
                       functions=functions, goal=goal, metric=st.metric, numeric_goal=st.numeric_goals)

    def problem_text(self, name: str = "task") -> str:
        """The current state as PDDL text (what the problem interface writes)."""
        from farmbot_rosplan.pddl.writer import format_problem
        return format_problem(self.to_problem(name), self.domain)

    def counts(self) -> Dict[str, int]:
        st = self._state
        return {"instances": len(st.instances), "facts": sum(len(t) for t in st.facts.values()),
                "functions": sum(len(t) for t in st.functions.values()), "goals": len(st.goals)}


def _assign(op: AssignOp, old: Optional[float], value: float, label: str) -> float:
    new = _assign_value(op, old, value, label)
    if not math.isfinite(new):    # an overflow (1e308 + 1e308): PDDL has no infinity
        verb = op.name.lower().replace('_', '-')
        raise KnowledgeError(f"{label}: {verb} by {value:g} gives {new}, not a finite number")
    return new


def _assign_value(op: AssignOp, old: Optional[float], value: float, label: str) -> float:
    if op in (AssignOp.ASSIGN, AssignOp.ASSIGN_CTS):
        return value
    if old is None:
        raise KnowledgeError(f"{label} has no value to {op.name.lower().replace('_', '-')}; assign it first")
    if op == AssignOp.INCREASE:
        return old + value
    if op == AssignOp.DECREASE:
        return old - value
    if op == AssignOp.SCALE_UP:
        return old * value
    if value == 0:
        raise KnowledgeError(f"{label}: scale-down by 0")
    return old / value


def _kind_name(kind) -> str:
    try:
        return UpdateKind(kind).name
    except ValueError:
        return str(kind)


def problem_source(problem) -> Optional[str]:
    return getattr(problem, "source", None)
