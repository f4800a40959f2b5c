"""A fast path for the problems this package writes: flat objects, facts, values, a conjunctive goal.

tarski's ANTLR parser reads about 1,000 facts a second on this machine: the
initial world of a 1,000-plant garden (4,000 facts) took 3 s, longer than
planning it (issue 20). ``read_flat_problem`` reads the plain subset that
``pddl.writer.format_problem`` and ROSPlan's problem interface write --
``(:objects a b - t ...)``, ``(:init (p a b) (= (f a) 3) ...)``, ``(:goal
(and (p a) (not (q b))))``, ``(:metric minimize (f))`` -- and returns None for
anything else (another section, a quantifier, a numeric goal, a malformed
file), so that ``reader.load_problem`` reads it with tarski and reports
errors as it always has. A problem read here is checked against the domain
like any other; one that does not fit returns None too (tarski then says why).
"""
from __future__ import annotations

import gc
import re
from typing import List, Optional, Tuple, Union

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import Atom, Domain, FunctionTerm, Literal, Problem, TypedName, _checked_term

_TOKEN = re.compile(r"[()]|[^\s()]+")
_COMMENT = re.compile(r";[^\n]*")
#: ``(= (move-distance a b) 3)``: one match, not nine tokens through the tree (a 1,000-position
#: problem of the cost domains holds a million such values, issue 21)
_VALUE = re.compile(r"\(\s*=\s*\(\s*([^\s()]+)([^()]*)\)\s*([^\s()]+)\s*\)")
Tree = Union[str, list]


def _tree(text: str) -> Optional[list]:
    stack: List[list] = [[]]
    for token in _TOKEN.findall(text):
        if token == "(":
            stack.append([])
        elif token == ")":
            if len(stack) < 2:
                return None
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token)
    if len(stack) != 1 or len(stack[0]) != 1 or not isinstance(stack[0][0], list):
        return None
    return stack[0][0]


def _names(items) -> Optional[Tuple[str, ...]]:
    if not all(isinstance(x, str) and not x.startswith("?") for x in items):
        return None
    return tuple(items)


def _atom(item: Tree) -> Optional[Atom]:
    if not isinstance(item, list) or not item or not isinstance(item[0], str) or item[0] in ("and", "not", "="):
        return None
    args = _names(item[1:])
    return None if args is None else Atom(item[0], args)


def _literal(item: Tree) -> Optional[Literal]:
    if isinstance(item, list) and len(item) == 2 and item[0] == "not":
        atom = _atom(item[1])
        return None if atom is None else Literal(atom, True)
    atom = _atom(item)
    return None if atom is None else Literal(atom)


def _objects(items: list) -> Optional[List[TypedName]]:
    out, pending = [], []
    k = 0
    while k < len(items):
        item = items[k]
        if not isinstance(item, str):
            return None
        if item == "-":
            if k + 1 >= len(items) or not isinstance(items[k + 1], str) or not pending:
                return None
            out.extend(TypedName(n, items[k + 1]) for n in pending)
            pending, k = [], k + 2
            continue
        pending.append(item)
        k += 1
    out.extend(TypedName(n, "object") for n in pending)
    return out


def _take_values(text: str) -> Tuple[str, List[Tuple[str, str, str]]]:
    """``text`` without the function values of its ``(:init ...)`` section, and those values as
    (function, arguments, number) strings. Only between ``(:init`` and ``(:goal`` (the order the
    writers use): a value anywhere else is left for the tree, where it is refused as before."""
    start = text.find("(:init")
    end = text.find("(:goal", start)
    if start < 0 or end < 0 or text.find("(:init", start + 1) >= 0 or "?" in text[start:end]:
        return text, []
    found: List[Tuple[str, str, str]] = []

    def take(match) -> str:
        found.append(match.groups())
        return " "

    return text[:start] + _VALUE.sub(take, text[start:end]) + text[end:], found


def read_flat_problem(text: str, domain: Domain, source: str = "") -> Optional[Problem]:
    """The problem in ``text`` when it is of the flat form above and fits ``domain``, else None.

    The cyclic garbage collector is paused meanwhile: a million values are a million new objects,
    none of them garbage, and its passes over them made the read half again as long (6.7 s
    against 4.3 s at 1,000 positions)."""
    paused = gc.isenabled()
    gc.disable()
    try:
        return _read(text, domain, source)
    finally:
        if paused:
            gc.enable()


def _read(text: str, domain: Domain, source: str) -> Optional[Problem]:
    text = _COMMENT.sub(" ", text).lower()
    text, raw_values = _take_values(text)
    tree = _tree(text)
    if not tree or tree[0] != "define" or len(tree) < 3:
        return None
    head = tree[1]
    if not (isinstance(head, list) and len(head) == 2 and head[0] == "problem" and isinstance(head[1], str)):
        return None
    name, domain_name = head[1], domain.name
    objects: List[TypedName] = []
    init, values, goal, metric = [], [], (), None
    try:
        for fname, args, value in raw_values:   # names checked by problem.check below ("?" by _take_values)
            values.append((_checked_term(fname, tuple(args.split())), float(value)))
        for section in tree[2:]:
            if not isinstance(section, list) or not section:
                return None
            key, body = section[0], section[1:]
            if key == ":domain" and len(body) == 1 and isinstance(body[0], str):
                domain_name = body[0]
            elif key == ":objects":
                found = _objects(body)
                if found is None:
                    return None
                objects.extend(found)
            elif key == ":init":
                for item in body:
                    if isinstance(item, list) and len(item) == 3 and item[0] == "=":
                        term, value = item[1], item[2]
                        if not (isinstance(term, list) and term and isinstance(value, str)):
                            return None
                        args = _names(term[1:])
                        if args is None or not isinstance(term[0], str):
                            return None
                        values.append((FunctionTerm(term[0], args), float(value)))
                    else:
                        atom = _atom(item)
                        if atom is None:
                            return None
                        init.append(atom)
            elif key == ":goal" and len(body) == 1:
                parts = body[0][1:] if isinstance(body[0], list) and body[0][:1] == ["and"] else [body[0]]
                literals = [_literal(p) for p in parts]
                if any(lit is None for lit in literals):
                    return None
                goal = tuple(literals)
            elif key == ":metric" and len(body) == 2 and body[0] in ("minimize", "maximize"):
                term = body[1]
                if not (isinstance(term, list) and term and isinstance(term[0], str)):
                    return None
                args = _names(term[1:])
                if args is None:
                    return None
                metric = (body[0], FunctionTerm(term[0], args))
            else:
                return None
        problem = Problem(name=name, domain_name=domain_name, objects=tuple(objects), init=frozenset(init),
                          functions=tuple(values), goal=goal, metric=metric)
        problem.check(domain, source or None)
    except (PddlError, ValueError):   # a bad name or number, or a fact that does not fit: tarski says which
        return None
    return problem
