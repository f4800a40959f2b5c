"""Core values of the knowledge base: items, update kinds, query results.

These mirror ROSPlan's ``KnowledgeItem`` message without ROS: the ROS layer
(``farmbot_rosplan.ros.convert``) turns messages into these values and back.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

from farmbot_rosplan.errors import KnowledgeError, clip


def finite(value, what: str) -> float:
    """``value`` as a finite float; KnowledgeError otherwise. PDDL has no NaN or
    infinity: one in the KB makes every later problem unreadable for the planner."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise KnowledgeError(f"{what} {clip(value, 40)!r} is not a number") from None
    if not math.isfinite(number):
        raise KnowledgeError(f"{what} {number} is not a finite number (PDDL has no NaN or infinity)")
    return number


class ItemKind(enum.IntEnum):
    INSTANCE = 0
    FACT = 1
    FUNCTION = 2
    EXPRESSION = 3
    INEQUALITY = 4


class UpdateKind(enum.IntEnum):
    ADD_KNOWLEDGE = 0
    ADD_GOAL = 1
    REMOVE_KNOWLEDGE = 2
    REMOVE_GOAL = 3
    ADD_METRIC = 4
    REMOVE_METRIC = 5


class AssignOp(enum.IntEnum):
    """KnowledgeItem.assign_op: how a FUNCTION update changes the stored value."""
    ASSIGN = 0
    INCREASE = 1
    DECREASE = 2
    SCALE_UP = 3
    SCALE_DOWN = 4
    ASSIGN_CTS = 5


class Comparison(enum.IntEnum):
    """DomainInequality.comparison_type."""
    GREATER = 0
    GREATEREQ = 1
    LESS = 2
    LESSEQ = 3
    EQUALS = 4


@dataclass(frozen=True)
class ExprToken:
    """One token of a prefix numeric expression (ROSPlan's ExprBase).

    kind: "constant" | "function" | "operator"; op: "+", "-", "*", "/", "uminus".
    """
    kind: str
    constant: float = 0.0
    function: str = ""
    args: Tuple[str, ...] = ()
    op: str = ""

    def __post_init__(self):
        if self.kind not in ("constant", "function", "operator"):
            raise KnowledgeError(f"expression token kind {self.kind!r} is not constant, function or operator")
        if self.kind == "operator" and self.op not in ("+", "-", "*", "/", "uminus"):
            raise KnowledgeError(f"expression operator {self.op!r} is not one of + - * / uminus")
        if self.kind == "constant":
            object.__setattr__(self, "constant", finite(self.constant, "expression constant"))
        if self.kind == "function":
            object.__setattr__(self, "function", self.function.lower())
            object.__setattr__(self, "args", tuple(a.lower() for a in self.args))


@dataclass(frozen=True)
class Expression:
    """A numeric expression in prefix notation (ROSPlan's ExprComposite)."""
    tokens: Tuple[ExprToken, ...]

    @staticmethod
    def constant(value: float) -> "Expression":
        return Expression((ExprToken("constant", constant=float(value)),))

    @staticmethod
    def function(name: str, args=()) -> "Expression":
        return Expression((ExprToken("function", function=name, args=tuple(args)),))

    def evaluate(self, lookup) -> float:
        """Value of the expression; ``lookup(name, args)`` gives a function's value."""
        if not self.tokens:
            raise KnowledgeError("empty numeric expression")
        value, rest = _evaluate(self.tokens, lookup)
        if rest:
            raise KnowledgeError(f"numeric expression has {len(rest)} token(s) left over after evaluation")
        return value


def _evaluate(tokens, lookup):
    head, rest = tokens[0], tokens[1:]
    if head.kind == "constant":
        return head.constant, rest
    if head.kind == "function":
        return lookup(head.function, head.args), rest
    if not rest:
        raise KnowledgeError(f"operator {head.op!r} has no operand")
    lhs, rest = _evaluate(rest, lookup)
    if head.op == "uminus":
        return -lhs, rest
    if not rest:
        raise KnowledgeError(f"operator {head.op!r} has only one operand")
    rhs, rest = _evaluate(rest, lookup)
    if head.op == "+":
        return lhs + rhs, rest
    if head.op == "-":
        return lhs - rhs, rest
    if head.op == "*":
        return lhs * rhs, rest
    if rhs == 0:
        raise KnowledgeError("division by zero in numeric expression")
    return lhs / rhs, rest


@dataclass(frozen=True)
class Inequality:
    comparison: Comparison
    lhs: Expression
    rhs: Expression

    def holds(self, lookup) -> bool:
        a, b = self.lhs.evaluate(lookup), self.rhs.evaluate(lookup)
        return {
            Comparison.GREATER: a > b,
            Comparison.GREATEREQ: a >= b,
            Comparison.LESS: a < b,
            Comparison.LESSEQ: a <= b,
            Comparison.EQUALS: a == b,
        }[Comparison(self.comparison)]


@dataclass(frozen=True)
class KnowledgeItem:
    """One piece of knowledge, as in ROSPlan's KnowledgeItem message.

    ``name`` is the instance name (INSTANCE) or the attribute name (FACT,
    FUNCTION); ``type`` the instance type; ``values`` the (parameter name,
    object) pairs, matched by position, ``""`` a wildcard. EXPRESSION items
    (the metric) carry ``optimization`` and ``expression``; INEQUALITY items
    ``inequality``. Names are kept lower-case.
    """
    kind: ItemKind
    name: str = ""
    type: str = ""
    values: Tuple[Tuple[str, str], ...] = ()
    negated: bool = False
    function_value: float = 0.0
    assign_op: int = 0
    optimization: str = ""
    expression: Optional[Expression] = None
    inequality: Optional[Inequality] = None

    def __post_init__(self):
        try:
            kind = ItemKind(self.kind)
        except ValueError:
            raise KnowledgeError(f"knowledge_type {self.kind!r} is not one of "
                                 f"{', '.join(f'{k.name}={k.value}' for k in ItemKind)}") from None
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "name", (self.name or "").lower())
        object.__setattr__(self, "type", (self.type or "").lower())
        values = []
        for pair in self.values:
            if isinstance(pair, str) or len(pair) != 2:
                raise KnowledgeError(f"value {pair!r} of {self.name!r} is not a (key, value) pair")
            values.append(((pair[0] or "").lower(), (pair[1] or "").lower()))
        object.__setattr__(self, "values", tuple(values))
        object.__setattr__(self, "optimization", (self.optimization or "").lower())
        object.__setattr__(self, "function_value",
                           finite(self.function_value, f"function_value of {clip(self.name or '*', 60)!r}"))

    @property
    def args(self) -> Tuple[str, ...]:
        return tuple(v for _, v in self.values)

    def __str__(self) -> str:
        if self.kind == ItemKind.INSTANCE:
            return f"{self.name or '*'} - {self.type or '*'}"
        if self.kind in (ItemKind.FACT, ItemKind.FUNCTION):
            body = " ".join([self.name or "*"] + [v or "*" for v in self.args])
            text = f"({body})"
            if self.kind == ItemKind.FUNCTION:
                text = f"(= {text} {self.function_value:g})"
            return f"(not {text})" if self.negated else text
        if self.kind == ItemKind.EXPRESSION:
            return f"(:metric {self.optimization} ...)"
        return "(inequality)"


def fact(name: str, *args: str, negated: bool = False, keys=None) -> KnowledgeItem:
    """A FACT item; ``keys`` default to ``""`` (matching is by position)."""
    keys = keys or [""] * len(args)
    return KnowledgeItem(ItemKind.FACT, name=name, values=tuple(zip(keys, args)), negated=negated)


def function(name: str, *args: str, value: float = 0.0, assign_op: int = AssignOp.ASSIGN, keys=None) -> KnowledgeItem:
    keys = keys or [""] * len(args)
    return KnowledgeItem(ItemKind.FUNCTION, name=name, values=tuple(zip(keys, args)),
                         function_value=value, assign_op=int(assign_op))


def instance(name: str, type_name: str) -> KnowledgeItem:
    return KnowledgeItem(ItemKind.INSTANCE, name=name, type=type_name)


def metric(optimization: str, function_name: str, *args: str) -> KnowledgeItem:
    return KnowledgeItem(ItemKind.EXPRESSION, optimization=optimization,
                         expression=Expression.function(function_name, args))


@dataclass(frozen=True)
class QueryResult:
    all_true: bool
    results: Tuple[bool, ...]
    false_items: Tuple[KnowledgeItem, ...] = field(default=())
