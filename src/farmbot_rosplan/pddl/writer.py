"""Write ``farmbot_rosplan.pddl.model`` values as PDDL text.

``load_problem(path_of(format_problem(p, d)), d) == p``: objects grouped by
type, the domain's constants never repeated, integer values written as
integers (Fast Downward wants integer costs).
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, Iterable, List, Sequence, Union

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import (
    OBJECT,
    Atom,
    Comparison,
    Domain,
    Expression,
    FunctionTerm,
    Literal,
    NumericEffect,
    Operator,
    Problem,
    Signature,
    TypedName,
    _number,
)

_INDENT = "    "


def format_number(value: float) -> str:
    """``3.0 -> "3"``, ``2.5 -> "2.5"``."""
    return _number(value)


def _typed_list(names: Iterable[TypedName], prefix: str = "") -> str:
    """``?x ?y - position ?p - plant`` (consecutive names of a type grouped)."""
    out: List[str] = []
    group: List[str] = []
    current = None
    for tn in names:
        if current is not None and tn.type != current:
            out.append(" ".join(group) + f" - {current}")
            group = []
        current = tn.type
        group.append(prefix + tn.name)
    if group:
        out.append(" ".join(group) + f" - {current}")
    return " ".join(out)


def _atom_text(atom: Atom, params: Sequence[str] = ()) -> str:
    args = ["?" + a if a in params else a for a in atom.args]
    return "(" + " ".join([atom.predicate] + args) + ")"


def _literal_text(lit: Literal, params: Sequence[str] = ()) -> str:
    text = _atom_text(lit.atom, params)
    return f"(not {text})" if lit.negated else text


def _term_text(term, params: Sequence[str] = ()) -> str:
    if isinstance(term, FunctionTerm):
        args = ["?" + a if a in params else a for a in term.args]
        return "(" + " ".join([term.name] + args) + ")"
    if isinstance(term, Expression):
        return "(" + " ".join([term.op] + [_term_text(a, params) for a in term.args]) + ")"
    return format_number(term)


def _comparison_text(comparison: Comparison, params: Sequence[str] = ()) -> str:
    return f"({comparison.op} {_term_text(comparison.lhs, params)} {_term_text(comparison.rhs, params)})"


def _conjunction(items: Sequence[str], indent: str) -> str:
    if not items:
        return "(and)"
    inner = "".join(f"\n{indent}{_INDENT}{item}" for item in items)
    return f"(and{inner})"


def format_literal(lit: Literal) -> str:
    return _literal_text(lit)


def format_atom(atom: Atom) -> str:
    return _atom_text(atom)


def _objects_by_type(objects: Sequence[TypedName]) -> Dict[str, List[str]]:
    groups: Dict[str, List[str]] = {}
    for o in objects:
        groups.setdefault(o.type, []).append(o.name)
    return groups


def format_problem(problem: Problem, domain: Domain) -> str:
    """The problem as PDDL text for ``domain`` (its constants are not repeated)."""
    constants = {c.name for c in domain.constants}
    objects = [o for o in problem.objects if o.name not in constants]
    lines = [f"(define (problem {problem.name}) (:domain {problem.domain_name})"]
    lines.append("  (:objects")
    for type_name, names in _objects_by_type(objects).items():
        lines.append(f"    {' '.join(names)} - {type_name}")
    lines.append("  )")
    lines.append("  (:init")
    for atom in sorted(problem.init, key=lambda a: (a.predicate, a.args)):
        lines.append(f"    {_atom_text(atom)}")
    for term, value in problem.functions:
        lines.append(f"    (= {_term_text(term)} {format_number(value)})")
    lines.append("  )")
    if problem.goal or problem.numeric_goal:
        lines.append("  (:goal (and")
        lines.extend(f"    {_literal_text(l)}" for l in problem.goal)
        lines.extend(f"    {_comparison_text(c)}" for c in problem.numeric_goal)
        lines.append("  ))")
    else:
        lines.append("  (:goal (and))")
    if problem.metric is not None:
        sense, term = problem.metric
        lines.append(f"  (:metric {sense} {_term_text(term)})")
    lines.append(")")
    return "\n".join(lines) + "\n"


def _signature_text(sig: Signature) -> str:
    params = _typed_list(sig.parameters, "?")
    return f"({sig.name}{' ' + params if params else ''})"


def _numeric_text(effect: NumericEffect, params: Sequence[str]) -> str:
    return f"({effect.op} {_term_text(effect.fluent, params)} {_term_text(effect.value, params)})"


def format_operator(op: Operator) -> str:
    params = op.parameter_names
    pre = [_literal_text(l, params) for l in op.precondition]
    pre += [_comparison_text(c, params) for c in op.numeric_precondition]
    eff = [_atom_text(a, params) for a in op.add_effects]
    eff += [f"(not {_atom_text(a, params)})" for a in op.del_effects]
    eff += [_numeric_text(e, params) for e in op.numeric_effects]
    return (
        f"  (:action {op.name}\n"
        f"    :parameters ({_typed_list(op.parameters, '?')})\n"
        f"    :precondition {_conjunction(pre, '    ')}\n"
        f"    :effect {_conjunction(eff, '    ')})"
    )


def format_domain(domain: Domain) -> str:
    """The domain as PDDL text (what ``load_domain`` reads back equal)."""
    lines = [f"(define (domain {domain.name})"]
    if domain.requirements:
        lines.append(f"  (:requirements {' '.join(domain.requirements)})")
    if domain.types:
        lines.append(f"  (:types {_typed_list(domain.types)})")
    if domain.constants:
        lines.append("  (:constants")
        for type_name, names in _objects_by_type(domain.constants).items():
            lines.append(f"    {' '.join(names)} - {type_name}")
        lines.append("  )")
    lines.append("  (:predicates")
    lines.extend(f"    {_signature_text(p)}" for p in domain.predicates)
    lines.append("  )")
    if domain.functions:
        lines.append("  (:functions")
        lines.extend(f"    {_signature_text(f)} - number" for f in domain.functions)
        lines.append("  )")
    lines.extend(format_operator(op) for op in domain.operators)
    lines.extend(f"  {process}" for process in domain.processes)   # PDDL+, as read
    lines.append(")")
    return "\n".join(lines) + "\n"


def write_problem(problem: Problem, domain: Domain, path: Union[str, Path]) -> Path:
    """Write ``format_problem`` to ``path``; ``PddlError`` naming it on failure."""
    path = Path(path)
    try:
        path.write_text(format_problem(problem, domain), encoding="utf-8")
    except OSError as exc:
        raise PddlError(f"cannot write: {exc.strerror}", str(path)) from None
    return path


__all__ = [
    "format_problem",
    "format_domain",
    "format_operator",
    "format_literal",
    "format_atom",
    "format_number",
    "write_problem",
    "OBJECT",
]
