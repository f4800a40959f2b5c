"""Frozen values for PDDL domains, problems and ground operators.

Names are kept lower-case (PDDL is case-insensitive). Parameters are written
without the leading '?'. Every value checks itself when built and raises
``PddlError`` naming what is wrong.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field
from typing import Dict, Iterable, Mapping, Optional, Sequence, Tuple, Union

from farmbot_rosplan.errors import PddlError

NUMERIC_OPS = ("increase", "decrease", "assign", "scale-up", "scale-down")
OBJECT = "object"

#: A PDDL name as every planner here reads it: a letter, then letters, digits, '-' or '_'
#: (lower-case: names are kept lower-case). The tokens of BNF PDDL 3.1 without '.' or '@',
#: which the translators of FF and Fast Downward do not all accept.
PDDL_NAME = re.compile(r"[a-z][a-z0-9_\-]*")
PDDL_NAME_RULE = "a letter, then letters, digits, - or _"


def is_pddl_name(text: object) -> bool:
    return isinstance(text, str) and PDDL_NAME.fullmatch(text) is not None


#: What a name may not hold (``\s`` is str.isspace's set): one regex search, not a loop over
#: characters -- a 1,000-plant problem builds a million names (issue 20).
_NOT_IN_NAME = re.compile(r"[\s()?;]")


@functools.lru_cache(maxsize=65536)
def _good_name(value: str) -> bool:
    """Whether ``value`` passes ``_name`` (a plan's names repeat: position5 in a dozen atoms)."""
    return bool(value) and not _NOT_IN_NAME.search(value) and value == value.lower()


def _name(value: object, what: str) -> str:
    if isinstance(value, str) and _good_name(value):
        return value
    if not isinstance(value, str) or not value or _NOT_IN_NAME.search(value):
        raise PddlError(f"bad {what} {value!r}: a non-empty PDDL name without spaces, brackets, '?' or ';'")
    if value != value.lower():
        raise PddlError(f"{what} {value!r} must be lower-case")
    return value


def _names(values: Iterable[object], what: str) -> Tuple[str, ...]:
    values = tuple(values)
    for v in values:
        _name(v, what)
    return values


@dataclass(frozen=True)
class TypedName:
    """``?x - position`` as ``TypedName("x", "position")``; also (type, supertype)."""

    name: str
    type: str = OBJECT

    def __post_init__(self):
        _name(self.name, "name")
        _name(self.type, "type")


@dataclass(frozen=True)
class Signature:
    """A predicate or function declaration: ``(plant-at ?x - position ?p - plant)``."""

    name: str
    parameters: Tuple[TypedName, ...] = ()

    def __post_init__(self):
        _name(self.name, "symbol")
        object.__setattr__(self, "parameters", tuple(self.parameters))
        if len({p.name for p in self.parameters}) != len(self.parameters):
            raise PddlError(f"{self.name}: parameter names repeat")

    @property
    def arity(self) -> int:
        return len(self.parameters)


@dataclass(frozen=True)
class Atom:
    """``(plant-at position1 plant1)``; inside operators args are parameter names."""

    predicate: str
    args: Tuple[str, ...] = ()

    def __post_init__(self):
        if self.predicate != "=":
            _name(self.predicate, "predicate")
        object.__setattr__(self, "args", _names(self.args, f"argument of {self.predicate}"))
        if self.predicate == "=" and len(self.args) != 2:
            raise PddlError(f"equality needs two arguments, got {self.args}")

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate,) + self.args) + ")"


@functools.lru_cache(maxsize=8192)
def _ground(op: "Operator", args: Tuple[str, ...]) -> "GroundOperator":
    return op._ground(args)


def _checked_term(name: str, args: Tuple[str, ...]) -> "FunctionTerm":
    """A FunctionTerm of names checked elsewhere (``Problem.check``: a declared function of
    declared objects), built without checking them here: a problem of a million move distances."""
    term = object.__new__(FunctionTerm)
    object.__setattr__(term, "name", name)
    object.__setattr__(term, "args", args)
    return term


def _checked_atom(predicate: str, args: Tuple[str, ...]) -> Atom:
    """An Atom of parts already checked, built without checking them again."""
    atom = object.__new__(Atom)
    object.__setattr__(atom, "predicate", predicate)
    object.__setattr__(atom, "args", args)
    return atom


@dataclass(frozen=True)
class Literal:
    atom: Atom
    negated: bool = False

    def __post_init__(self):
        if not isinstance(self.atom, Atom):
            raise PddlError(f"a literal needs an Atom, got {self.atom!r}")
        object.__setattr__(self, "negated", bool(self.negated))

    def __str__(self) -> str:
        return f"(not {self.atom})" if self.negated else str(self.atom)


@dataclass(frozen=True)
class FunctionTerm:
    """``(move-distance home position1)``; ``(total-cost)`` has no args."""

    name: str
    args: Tuple[str, ...] = ()

    def __post_init__(self):
        _name(self.name, "function")
        object.__setattr__(self, "args", _names(self.args, f"argument of {self.name}"))

    def __str__(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


ARITHMETIC_OPS = ("+", "-", "*", "/")
COMPARISON_OPS = ("<", "<=", "=", ">=", ">")


def _operand(value: object, what: str):
    """A numeric operand: a FunctionTerm, an Expression or a number (ints become floats)."""
    if isinstance(value, (FunctionTerm, Expression)):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
        raise PddlError(f"{what}: {value!r} is not a function term, an expression or a number")
    return float(value)


def _operand_text(value) -> str:
    return str(value) if isinstance(value, (FunctionTerm, Expression)) else _number(value)


def _operand_terms(value):
    if isinstance(value, FunctionTerm):
        yield value
    elif isinstance(value, Expression):
        yield from value.terms()


def _operand_map(value, term):
    """``value`` with ``term`` applied to each FunctionTerm in it."""
    if isinstance(value, FunctionTerm):
        return term(value)
    if isinstance(value, Expression):
        return Expression(value.op, tuple(_operand_map(a, term) for a in value.args))
    return value


@dataclass(frozen=True)
class Expression:
    """PDDL 2.1 arithmetic: ``(* (- (target ?p) (moisture ?p)) (ml-per-percent ?p))``;
    ``(- x)`` is the only one-argument form."""

    op: str
    args: Tuple[object, ...]

    def __post_init__(self):
        if self.op not in ARITHMETIC_OPS:
            raise PddlError(f"unknown arithmetic {self.op!r}; expected one of {' '.join(ARITHMETIC_OPS)}")
        args = tuple(_operand(a, f"({self.op} ...)") for a in self.args)
        if not (len(args) == 2 or (len(args) == 1 and self.op == "-") or (len(args) > 2 and self.op in "+*")):
            raise PddlError(f"({self.op} ...) takes two arguments, got {len(args)}")
        object.__setattr__(self, "args", args)

    def terms(self):
        """Every FunctionTerm in it, in order."""
        for a in self.args:
            yield from _operand_terms(a)

    def __str__(self) -> str:
        return "(" + " ".join([self.op] + [_operand_text(a) for a in self.args]) + ")"


def evaluate(value, lookup) -> float:
    """A numeric operand's value: a number, a FunctionTerm (``lookup(term) -> float``, which raises
    for a term without a value) or an Expression, evaluated left to right; PddlError on division by 0."""
    if isinstance(value, FunctionTerm):
        return float(lookup(value))
    if not isinstance(value, Expression):
        return float(value)
    args = [evaluate(a, lookup) for a in value.args]
    if value.op == "-" and len(args) == 1:
        return -args[0]
    result = args[0]
    for b in args[1:]:
        if value.op == "+":
            result += b
        elif value.op == "-":
            result -= b
        elif value.op == "*":
            result *= b
        elif b == 0:
            raise PddlError(f"division by zero in {value}")
        else:
            result /= b
    return result


@dataclass(frozen=True)
class Comparison:
    """A numeric condition: ``(<= (+ (moisture ?p) 10) (maximum ?p))``."""

    op: str
    lhs: object
    rhs: object

    def __post_init__(self):
        if self.op not in COMPARISON_OPS:
            raise PddlError(f"unknown comparison {self.op!r}; expected one of {' '.join(COMPARISON_OPS)}")
        object.__setattr__(self, "lhs", _operand(self.lhs, f"({self.op} ...)"))
        object.__setattr__(self, "rhs", _operand(self.rhs, f"({self.op} ...)"))

    def terms(self):
        yield from _operand_terms(self.lhs)
        yield from _operand_terms(self.rhs)

    def map_terms(self, term) -> "Comparison":
        return Comparison(self.op, _operand_map(self.lhs, term), _operand_map(self.rhs, term))

    def __str__(self) -> str:
        return f"({self.op} {_operand_text(self.lhs)} {_operand_text(self.rhs)})"


@dataclass(frozen=True)
class NumericEffect:
    """``(increase (total-cost) (move-distance ?x ?y))``; the value may be an Expression."""

    op: str
    fluent: FunctionTerm
    value: Union[FunctionTerm, float, Expression]

    def __post_init__(self):
        if self.op not in NUMERIC_OPS:
            raise PddlError(f"unknown numeric effect {self.op!r}; expected one of {', '.join(NUMERIC_OPS)}")
        if not isinstance(self.fluent, FunctionTerm):
            raise PddlError(f"{self.op}: the fluent must be a FunctionTerm, got {self.fluent!r}")
        if isinstance(self.value, bool) or not isinstance(self.value, (FunctionTerm, Expression, int, float)):
            raise PddlError(f"{self.op}: the value must be a FunctionTerm, an expression or a number, "
                            f"got {self.value!r}")
        if isinstance(self.value, int):
            object.__setattr__(self, "value", float(self.value))

    def terms(self):
        """Every FunctionTerm it reads or changes: the fluent, then those of the value."""
        yield self.fluent
        yield from _operand_terms(self.value)

    def __str__(self) -> str:
        return f"({self.op} {self.fluent} {_operand_text(self.value)})"


def _number(value: float) -> str:
    """Integers as integers: FD wants integer costs."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def _substitute(args: Sequence[str], binding: Mapping[str, str]) -> Tuple[str, ...]:
    return tuple(map(binding.get, args, args))   # binding.get(a, a) for each a, without a Python loop


@dataclass(frozen=True)
class GroundOperator:
    """An operator with its parameters replaced by objects, as dispatched."""

    name: str
    args: Tuple[str, ...]
    precondition: Tuple[Literal, ...] = ()
    add_effects: Tuple[Atom, ...] = ()
    del_effects: Tuple[Atom, ...] = ()
    numeric_effects: Tuple[NumericEffect, ...] = ()
    numeric_precondition: Tuple[Comparison, ...] = ()

    def __post_init__(self):
        _name(self.name, "operator")
        for attr in ("args", "precondition", "add_effects", "del_effects", "numeric_effects", "numeric_precondition"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        _names(self.args, f"argument of {self.name}")

    def __str__(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"


@dataclass(frozen=True)
class Operator:
    name: str
    parameters: Tuple[TypedName, ...] = ()
    precondition: Tuple[Literal, ...] = ()  # conjunction; equality as Atom("=", (a, b))
    add_effects: Tuple[Atom, ...] = ()
    del_effects: Tuple[Atom, ...] = ()
    numeric_effects: Tuple[NumericEffect, ...] = ()
    #: numeric conditions (PDDL 2.1), a conjunction with ``precondition``
    numeric_precondition: Tuple[Comparison, ...] = ()

    def __post_init__(self):
        _name(self.name, "operator")
        for attr in ("parameters", "precondition", "add_effects", "del_effects", "numeric_effects",
                     "numeric_precondition"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        for c in self.numeric_precondition:
            if not isinstance(c, Comparison):
                raise PddlError(f"operator {self.name}: a numeric condition must be a Comparison, got {c!r}")
        if len({p.name for p in self.parameters}) != len(self.parameters):
            raise PddlError(f"operator {self.name}: parameter names repeat")

    @property
    def parameter_names(self) -> Tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def ground(self, args: Sequence[str]) -> GroundOperator:
        """Substitute ``args`` for the parameters, in order; constants stay. The same operator and
        arguments give the same (immutable) value, kept for the next asker: the planner interface,
        the optimiser and the dispatcher ground each action of a 4,000-action plan (issue 20)."""
        return _ground(self, tuple(a.lower() for a in args))

    def _ground(self, args: Tuple[str, ...]) -> GroundOperator:
        if len(args) != len(self.parameters):
            raise PddlError(
                f"operator {self.name} takes {len(self.parameters)} arguments "
                f"({' '.join('?' + p.name for p in self.parameters)}), got {len(args)}: {' '.join(args)}"
            )
        binding = dict(zip(self.parameter_names, args))

        def atom(a: Atom) -> Atom:
            # the operator's atom was checked, and the objects put in are checked by GroundOperator
            # below (a bad one raises there): no check per atom (a 1,000-plant plan built 100,000)
            return _checked_atom(a.predicate, _substitute(a.args, binding))

        def function(t: FunctionTerm) -> FunctionTerm:
            return FunctionTerm(t.name, _substitute(t.args, binding))

        def term(t):
            return _operand_map(t, function)

        return GroundOperator(
            name=self.name,
            args=args,
            precondition=tuple(Literal(atom(l.atom), l.negated) for l in self.precondition),
            add_effects=tuple(atom(a) for a in self.add_effects),
            del_effects=tuple(atom(a) for a in self.del_effects),
            numeric_effects=tuple(NumericEffect(e.op, term(e.fluent), term(e.value)) for e in self.numeric_effects),
            numeric_precondition=tuple(c.map_terms(function) for c in self.numeric_precondition),
        )

    def ground_named(self, parameters: Sequence[Tuple[str, str]]) -> GroundOperator:
        """Ground with (parameter name, object) pairs, as ROSPlan dispatches them (a leading '?'
        and case do not matter), or by position when the names are absent."""
        parameters = tuple(parameters)
        given = {k.lower().lstrip("?"): v for k, v in parameters}
        keys = self.parameter_names
        if all(k in given for k in keys):
            return self.ground([given[k] for k in keys])
        if len(parameters) == len(keys):
            return self.ground([v for _, v in parameters])
        missing = [k for k in keys if k not in given]
        raise PddlError(f"no value for parameter(s) {', '.join(missing)} of {self.name}")


@dataclass(frozen=True)
class Domain:
    name: str
    requirements: Tuple[str, ...] = ()
    types: Tuple[TypedName, ...] = ()  # (type, supertype); supertype "object" at the top
    constants: Tuple[TypedName, ...] = ()
    predicates: Tuple[Signature, ...] = ()
    functions: Tuple[Signature, ...] = ()
    operators: Tuple[Operator, ...] = ()
    source: Optional[str] = field(default=None, compare=False)
    #: PDDL+ ``(:process ...)`` sections as written (issue 21: drying), kept for the planner and VAL;
    #: this package does not interpret them (the KB and the dispatcher execute the actions only)
    processes: Tuple[str, ...] = ()

    def __post_init__(self):
        for attr in ("requirements", "types", "constants", "predicates", "functions", "operators", "processes"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        _name(self.name, "domain name")
        where = self.source or f"domain {self.name}"
        for req in self.requirements:
            if not (isinstance(req, str) and req.startswith(":")):
                raise PddlError(f"requirement {req!r} must start with ':'", where)
        parents: Dict[str, str] = {OBJECT: ""}
        for t in self.types:
            if t.name in parents:
                raise PddlError(f"type {t.name} declared twice", where)
            parents[t.name] = t.type
        for t in self.types:
            if t.type not in parents:
                raise PddlError(f"type {t.name}: unknown supertype {t.type}", where)
        object.__setattr__(self, "_parents", parents)
        self._unique((c.name for c in self.constants), "constant", where)
        for c in self.constants:
            self._check_type(c.type, f"constant {c.name}", where)
        self._unique((p.name for p in self.predicates), "predicate", where)
        self._unique((f.name for f in self.functions), "function", where)
        self._unique((o.name for o in self.operators), "operator", where)
        for sig in self.predicates + self.functions:
            for p in sig.parameters:
                self._check_type(p.type, f"{sig.name} ?{p.name}", where)
        object.__setattr__(self, "_predicates", {p.name: p for p in self.predicates})
        object.__setattr__(self, "_functions", {f.name: f for f in self.functions})
        object.__setattr__(self, "_operators", {o.name: o for o in self.operators})
        object.__setattr__(self, "_constants", {c.name: c.type for c in self.constants})
        for op in self.operators:
            self._check_operator(op, where)

    @staticmethod
    def _unique(names: Iterable[str], what: str, where: str) -> None:
        seen = set()
        for n in names:
            if n in seen:
                raise PddlError(f"{what} {n} declared twice", where)
            seen.add(n)

    def _check_type(self, type_name: str, what: str, where: str) -> None:
        if type_name not in self._parents:
            raise PddlError(f"{what}: unknown type {type_name}", where)

    def _check_operator(self, op: Operator, where: str) -> None:
        params = {p.name: p.type for p in op.parameters}
        for p in op.parameters:
            self._check_type(p.type, f"operator {op.name} ?{p.name}", where)

        def arg_type(arg: str) -> str:
            if arg in params:
                return params[arg]
            if arg in self._constants:
                return self._constants[arg]
            raise PddlError(f"operator {op.name}: {arg} is neither a parameter nor a constant", where)

        def check(sig: Optional[Signature], symbol: str, args: Tuple[str, ...], kind: str) -> None:
            if sig is None:
                raise PddlError(f"operator {op.name}: unknown {kind} {symbol}", where)
            if len(args) != sig.arity:
                raise PddlError(f"operator {op.name}: {symbol} takes {sig.arity} arguments, got {len(args)}", where)
            for arg, p in zip(args, sig.parameters):
                t = arg_type(arg)
                if not (self.is_subtype(t, p.type) or self.is_subtype(p.type, t)):
                    raise PddlError(f"operator {op.name}: {symbol} wants a {p.type} for ?{p.name}, got {arg} ({t})", where)

        for lit in op.precondition:
            if lit.atom.predicate == "=":
                for a in lit.atom.args:
                    arg_type(a)
            else:
                check(self._predicates.get(lit.atom.predicate), lit.atom.predicate, lit.atom.args, "predicate")
        for a in op.add_effects + op.del_effects:
            check(self._predicates.get(a.predicate), a.predicate, a.args, "predicate")
        for e in op.numeric_effects:
            for t in (e.fluent, *_operand_terms(e.value)):
                check(self._functions.get(t.name), t.name, t.args, "function")
        for c in op.numeric_precondition:
            for t in c.terms():
                check(self._functions.get(t.name), t.name, t.args, "function")

    def operator(self, name: str) -> Operator:
        try:
            return self._operators[name.lower()]
        except KeyError:
            raise PddlError(f"domain {self.name} has no operator {name}", self.source) from None

    def predicate(self, name: str) -> Signature:
        try:
            return self._predicates[name.lower()]
        except KeyError:
            raise PddlError(f"domain {self.name} has no predicate {name}", self.source) from None

    def function(self, name: str) -> Signature:
        try:
            return self._functions[name.lower()]
        except KeyError:
            raise PddlError(f"domain {self.name} has no function {name}", self.source) from None

    def has_type(self, name: str) -> bool:
        return name in self._parents

    def is_subtype(self, t: str, super_type: str) -> bool:
        """True when ``t`` is ``super_type`` or below it (everything is below "object")."""
        seen = set()
        while t and t not in seen:
            if t == super_type:
                return True
            seen.add(t)
            t = self._parents.get(t, "")
        return super_type == OBJECT

    def constant_type(self, name: str) -> Optional[str]:
        return self._constants.get(name)


def _group_by_type(objects: Sequence[TypedName]) -> Tuple[TypedName, ...]:
    """Objects grouped by type, types in order of first appearance (stable)."""
    order: Dict[str, list] = {}
    for o in objects:
        order.setdefault(o.type, []).append(o)
    return tuple(o for group in order.values() for o in group)


@dataclass(frozen=True)
class Problem:
    """A PDDL problem. ``objects`` never repeat the domain's constants.

    Built values are normalised so that a written and re-read problem is equal:
    objects grouped by type (first-appearance order), function values sorted.
    """

    name: str
    domain_name: str
    objects: Tuple[TypedName, ...] = ()
    init: frozenset = frozenset()
    functions: Tuple[Tuple[FunctionTerm, float], ...] = ()
    goal: Tuple[Literal, ...] = ()
    metric: Optional[Tuple[str, FunctionTerm]] = None  # ("minimize", FunctionTerm("total-cost", ()))
    #: numeric goal conditions (PDDL 2.1), a conjunction with ``goal``
    numeric_goal: Tuple[Comparison, ...] = ()

    def __post_init__(self):
        _name(self.name, "problem name")
        _name(self.domain_name, "domain name")
        objects = _group_by_type(tuple(self.objects))
        names = [o.name for o in objects]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise PddlError(f"problem {self.name}: objects declared twice: {' '.join(dup)}")
        object.__setattr__(self, "objects", objects)
        init = frozenset(self.init)
        for a in init:
            if not isinstance(a, Atom) or a.predicate == "=":
                raise PddlError(f"problem {self.name}: bad init fact {a!r}")
        object.__setattr__(self, "init", init)
        values: Dict[FunctionTerm, float] = {}
        for term, value in self.functions:
            if not isinstance(term, FunctionTerm):
                raise PddlError(f"problem {self.name}: bad function term {term!r}")
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise PddlError(f"problem {self.name}: {term} = {value!r} is not a number")
            if term in values and values[term] != float(value):
                raise PddlError(f"problem {self.name}: {term} given two values")
            values[term] = float(value)
        object.__setattr__(
            self, "functions", tuple(sorted(values.items(), key=lambda kv: (kv[0].name, kv[0].args)))
        )
        goal = tuple(self.goal)
        for lit in goal:
            if not isinstance(lit, Literal):
                raise PddlError(f"problem {self.name}: bad goal {lit!r}")
        object.__setattr__(self, "goal", goal)
        numeric_goal = tuple(self.numeric_goal)
        for c in numeric_goal:
            if not isinstance(c, Comparison):
                raise PddlError(f"problem {self.name}: bad numeric goal {c!r}")
        object.__setattr__(self, "numeric_goal", numeric_goal)
        if self.metric is not None:
            sense, term = self.metric
            if sense not in ("minimize", "maximize") or not isinstance(term, FunctionTerm):
                raise PddlError(f"problem {self.name}: bad metric {self.metric!r}")
            object.__setattr__(self, "metric", (sense, term))

    def object_type(self, name: str) -> Optional[str]:
        for o in self.objects:
            if o.name == name:
                return o.type
        return None

    def function_value(self, term: FunctionTerm) -> Optional[float]:
        for t, v in self.functions:
            if t == term:
                return v
        return None

    def check(self, domain: Domain, source: Optional[str] = None) -> None:
        """Raise ``PddlError`` when a fact, value or goal does not fit ``domain``."""
        where = source or f"problem {self.name}"
        types: Dict[str, str] = {c.name: c.type for c in domain.constants}
        for o in self.objects:
            if not domain.has_type(o.type):
                raise PddlError(f"object {o.name}: unknown type {o.type}", where)
            if o.name in types:
                raise PddlError(f"object {o.name} repeats a constant of domain {domain.name}", where)
            types[o.name] = o.type

        subtype: Dict[Tuple[str, str], bool] = {}    # (object's type, parameter's type): fits

        def check_args(sig: Signature, args: Tuple[str, ...], kind: str, item: object) -> None:
            # the message's "init (move-distance a b)" is formatted only for an error: a
            # 1,000-position problem checks a million values
            if len(args) != sig.arity:
                raise PddlError(f"{kind} {item}: {sig.name} takes {sig.arity} arguments, got {len(args)}", where)
            for arg, p in zip(args, sig.parameters):
                if arg not in types:
                    raise PddlError(f"{kind} {item}: unknown object {arg}", where)
                pair = (types[arg], p.type)
                fits = subtype.get(pair)
                if fits is None:
                    fits = subtype[pair] = domain.is_subtype(*pair)
                if not fits:
                    raise PddlError(f"{kind} {item}: {arg} is a {types[arg]}, ?{p.name} wants a {p.type}", where)

        for a in sorted(self.init, key=lambda a: (a.predicate, a.args)):
            check_args(domain.predicate(a.predicate), a.args, "init", a)
        for term, _ in self.functions:
            check_args(domain.function(term.name), term.args, "init", term)
        for lit in self.goal:
            if lit.atom.predicate == "=":
                continue
            check_args(domain.predicate(lit.atom.predicate), lit.atom.args, "goal", lit)
        for c in self.numeric_goal:
            for t in c.terms():
                check_args(domain.function(t.name), t.args, "goal", c)
        if self.metric is not None:
            domain.function(self.metric[1].name)
