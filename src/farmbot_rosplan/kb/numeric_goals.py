"""Numeric goals in the KB (issue 21): ROSPlan's INEQUALITY items as PDDL 2.1 comparisons and back.

A goal such as ``(>= (moisture plant3) 60)`` reaches the KB as an INEQUALITY KnowledgeItem (its
sides prefix ExprComposite tokens, ``kb.items.Expression``); the KB keeps it as a
``pddl.model.Comparison``, writes it in the problem's goal, checks it in ``goal_achieved`` and
lists it in ``state/goals`` as the item it came as. ROSPlan drops the numeric part of goals for
years (PlanSys2 #261 too); here it is kept.
"""
from __future__ import annotations

from typing import Sequence, Tuple

from farmbot_rosplan.errors import KnowledgeError, PddlError
from farmbot_rosplan.kb.items import Comparison as KbComparison
from farmbot_rosplan.kb.items import Expression, ExprToken, Inequality
from farmbot_rosplan.pddl.model import Comparison, Expression as PddlExpression, FunctionTerm

_OPS = {KbComparison.GREATER: ">", KbComparison.GREATEREQ: ">=", KbComparison.LESS: "<",
        KbComparison.LESSEQ: "<=", KbComparison.EQUALS: "="}
_OPS_BACK = {v: k for k, v in _OPS.items()}


def _operand(tokens: Sequence[ExprToken]):
    """(the pddl operand of the prefix ``tokens``, the tokens left)."""
    if not tokens:
        raise KnowledgeError("numeric expression ends before its operands")
    head, rest = tokens[0], tuple(tokens[1:])
    if head.kind == "constant":
        return head.constant, rest
    if head.kind == "function":
        return FunctionTerm(head.function, head.args), rest
    lhs, rest = _operand(rest)
    if head.op == "uminus":
        return PddlExpression("-", (lhs,)), rest
    rhs, rest = _operand(rest)
    return PddlExpression(head.op, (lhs, rhs)), rest


def _side(expr: Expression):
    if expr is None or not expr.tokens:
        raise KnowledgeError("an inequality side is empty")
    value, rest = _operand(expr.tokens)
    if rest:
        raise KnowledgeError(f"numeric expression has {len(rest)} token(s) left over")
    return value


def to_comparison(ineq: Inequality) -> Comparison:
    """The KB item's inequality as a PDDL comparison; KnowledgeError for a malformed one."""
    try:
        return Comparison(_OPS[KbComparison(ineq.comparison)], _side(ineq.lhs), _side(ineq.rhs))
    except (PddlError, ValueError, KeyError) as err:
        raise KnowledgeError(f"inequality cannot be a goal: {err}") from None


def _tokens(value) -> Tuple[ExprToken, ...]:
    if isinstance(value, FunctionTerm):
        return (ExprToken("function", function=value.name, args=value.args),)
    if isinstance(value, PddlExpression):
        if value.op == "-" and len(value.args) == 1:
            return (ExprToken("operator", op="uminus"),) + _tokens(value.args[0])
        out = tuple(ExprToken("operator", op=value.op) for _ in value.args[1:])
        for a in value.args:
            out += _tokens(a)
        return out
    return (ExprToken("constant", constant=float(value)),)


def to_inequality(comparison: Comparison) -> Inequality:
    """The inverse of ``to_comparison`` (an n-ary sum comes back as nested binary ones)."""
    return Inequality(_OPS_BACK[comparison.op], Expression(_tokens(comparison.lhs)),
                      Expression(_tokens(comparison.rhs)))


def _operand_json(value):
    if isinstance(value, FunctionTerm):
        return {"function": value.name, "args": list(value.args)}
    if isinstance(value, PddlExpression):
        return {"op": value.op, "args": [_operand_json(a) for a in value.args]}
    return float(value)


def _operand_from_json(data):
    if isinstance(data, dict) and "function" in data:
        return FunctionTerm(str(data["function"]), tuple(map(str, data["args"])))
    if isinstance(data, dict):
        return PddlExpression(str(data["op"]), tuple(_operand_from_json(a) for a in data["args"]))
    if isinstance(data, bool) or not isinstance(data, (int, float)):
        raise ValueError(f"{data!r} is not a numeric operand")
    return float(data)


def comparison_to_json(comparison: Comparison) -> list:
    """A numeric goal in the farm store's JSON: [op, lhs, rhs]."""
    return [comparison.op, _operand_json(comparison.lhs), _operand_json(comparison.rhs)]


def comparison_from_json(data) -> Comparison:
    """The inverse of ``comparison_to_json``; ValueError/KeyError/TypeError (or PddlError) when malformed."""
    op, lhs, rhs = data
    return Comparison(str(op), _operand_from_json(lhs), _operand_from_json(rhs))


__all__ = ["comparison_from_json", "comparison_to_json", "to_comparison", "to_inequality"]
