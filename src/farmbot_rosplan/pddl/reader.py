"""Read PDDL domains and problems into ``farmbot_rosplan.pddl.model`` values.

Parsing is tarski 0.9.1's (the parser LAPKT uses too). A small subclass of its
visitor records what tarski's language does not keep: the order of
requirements and declarations, predicate parameter names (the KB and the APP
address facts by them), and the ``(increase (total-cost) ...)`` effect that
tarski moves into ``action.cost`` (restored here as a ``NumericEffect``).
Errors become ``PddlError("file:line: reason")``.

A domain's declarations (:requirements, :types, :constants, :predicates,
:functions) are read in any order, as Fast Downward and VAL read them (the
thesis's domains put :constants after :predicates); tarski's grammar takes only
the BNF's order, so they are put in it first, keeping each line's number.
"""
from __future__ import annotations

import functools
import logging
import os
import re
import threading
from pathlib import Path
from typing import List, Optional, Tuple, Union

from farmbot_rosplan.errors import PddlError
from farmbot_rosplan.pddl.model import (
    ARITHMETIC_OPS,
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
)

PathLike = Union[str, "os.PathLike[str]"]

_BUILTIN_SORTS = {"object", "Real", "Integer", "Natural", "number"}
_ASSIGN_OPS = {"increase", "decrease", "assign", "scale-up", "scale-down"}


def _tarski():
    """Import tarski lazily: only this module needs it."""
    try:
        from tarski.io._fstrips import reader as treader  # noqa: F401
        from tarski.io.fstrips import FstripsReader
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise PddlError(f"tarski is not installed ({exc}); run tools/setup.sh") from exc
    return FstripsReader, treader


def _make_reader():
    FstripsReader, treader = _tarski()

    class _Recorder(treader.FStripsParser):
        """tarski's visitor, also recording declarations in file order."""

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.req_order: List[str] = []
            self.type_decls: List[Tuple[str, str]] = []
            self.constant_decls: List[Tuple[str, str]] = []
            self.object_decls: List[Tuple[str, str]] = []
            self.predicate_decls: List[Signature] = []
            self.function_decls: List[Signature] = []
            self.actions: List[dict] = []
            self.init_atoms: List[Atom] = []
            self.init_values: List[Tuple[FunctionTerm, float]] = []
            self.fast_values: List[Tuple[FunctionTerm, float, int]] = []
            self.domain_ref: Optional[str] = None
            self._numeric: Optional[list] = None
            self.error_line: Optional[int] = None
            # the file's line of a line of the text parsed (see _in_grammar_order)
            self.line_of = _same_line

        # Remember the innermost grammar rule that failed, for "file:line"; when the
        # error quotes a name (tarski's 'Undefined element "x"'), the line of that name.
        def visit(self, tree):
            try:
                return super().visit(tree)
            except Exception as exc:
                if self.error_line is None and getattr(tree, "start", None) is not None:
                    self.error_line = self.line_of(_token_line(tree, exc) or tree.start.line)
                raise

        def visitRequireDef(self, ctx):
            for req in ctx.REQUIRE_KEY():
                name = req.getText().lower()
                if name not in self.req_order:
                    self.req_order.append(name)
            result = super().visitRequireDef(ctx)
            # tarski 0.9.1 declares the sort "number" for :action-costs only, not for :numeric-fluents
            if {":numeric-fluents", ":fluents"} & set(self.req_order) and not self.language.has_sort("number"):
                from tarski.io._fstrips.common import create_number_type

                create_number_type(self.language)
            return result

        def visitDeclaration_of_types(self, ctx):
            decls = self.visit(ctx.possibly_typed_type_list())
            self.type_decls.extend((t.lower(), b.lower()) for t, b in decls)
            return super().visitDeclaration_of_types(ctx)

        def visitConstant_declaration(self, ctx):
            self.constant_decls.extend(self.visit(ctx.possibly_typed_name_list()))
            return super().visitObject_declaration(ctx)

        def visitObject_declaration(self, ctx):
            constants = {n.lower(): t.lower() for n, t in self.constant_decls}
            for name, type_name in self.visit(ctx.possibly_typed_name_list()):
                name, type_name = name.lower(), type_name.lower()
                if name in constants:
                    # Problem files often repeat the domain's constants: drop them (same type only).
                    if constants[name] != type_name:
                        raise PddlError(f"object {name} - {type_name} repeats the domain constant "
                                        f"{name} - {constants[name]}", line=ctx.start.line)
                    continue
                self.object_decls.append((name, type_name))
                self.language.constant(name, type_name)

        def _params(self, ctx) -> Tuple[TypedName, ...]:
            return tuple(TypedName(_var(v), v.sort.name) for v in self.visit(ctx))

        def visitSingle_predicate_definition(self, ctx):
            name = ctx.predicate().getText().lower()
            self.predicate_decls.append(Signature(name, self._params(ctx.possibly_typed_variable_list())))
            return super().visitSingle_predicate_definition(ctx)

        def visitTyped_function_definition(self, ctx, return_type=None):
            name = ctx.logical_symbol_name().getText().lower()
            self.function_decls.append(Signature(name, self._params(ctx.possibly_typed_variable_list())))
            return super().visitTyped_function_definition(ctx, return_type)

        def visitActionDef(self, ctx):
            name = ctx.actionName().getText().lower()
            self.actions.append({"name": name, "params": self._params(ctx.possibly_typed_variable_list()),
                                 "line": self.line_of(ctx.start.line)})
            self._numeric = []
            try:
                result = super().visitActionDef(ctx)
            finally:
                self.actions[-1]["numeric"], self._numeric = self._numeric, None
            return result

        def visitAssignEffect(self, ctx):
            if self._numeric is not None:
                op = ctx.assignOp().getText().lower()
                self._numeric.append((op, self.visit(ctx.functionTerm()), self.visit(ctx.term())))
            return super().visitAssignEffect(ctx)

        def visitAssignConstant(self, ctx):
            if self._numeric is not None:
                self._numeric.append(("assign", self.visit(ctx.functionTerm()), self.visit(ctx.term())))
            return super().visitAssignConstant(ctx)

        def visitProblemDomain(self, ctx):
            self.domain_ref = ctx.NAME().getText().lower()
            return super().visitProblemDomain(ctx)

        def visitInitPositiveLiteral(self, ctx):
            predicate, subterms = self.visit(ctx.flat_atom())
            self.init.add(predicate, *subterms)
            self.init_atoms.append(Atom(predicate.name, tuple(_const(t) for t in subterms)))

        def visitInitFunctionAssignment(self, ctx):
            fun, subterms = self.visit(ctx.flat_term())
            text = self.visit(ctx.constant_name())
            try:
                value = float(text)
            except (TypeError, ValueError):
                raise PddlError(f"value of ({fun.name} ...) must be a number, got {text}") from None
            if len(fun.domain) != len(subterms):
                raise PddlError(f"{fun.name} takes {len(fun.domain)} arguments, got {len(subterms)}")
            # Checked by tarski's language (types), not stored in its Model:
            # tarski's Model.set costs ~10x the parse on 2,500 distances.
            for sort, const in zip(fun.domain, subterms):
                sort.to_constant(const)
            self.init_values.append((FunctionTerm(fun.name, tuple(_const(t) for t in subterms)), value))

    return FstripsReader, _Recorder, treader


_QUOTED = re.compile(r'"([^"\s]+)"')


def _token_line(tree, exc: Exception) -> Optional[int]:
    """The line of the first token in ``tree`` that ``exc``'s message quotes, if any."""
    match = _QUOTED.search(str(exc))
    if not match:
        return None
    word = match.group(1).lower()
    stack = [tree]
    while stack:
        node = stack.pop()
        symbol = getattr(node, "symbol", None)
        if symbol is not None:
            if (symbol.text or "").lower() == word:
                return symbol.line
            continue
        stack.extend(reversed(list(node.getChildren()) if hasattr(node, "getChildren") else []))
    return None


def _var(v) -> str:
    return str(v.symbol).lstrip("?").lower()


def _const(c) -> str:
    return str(getattr(c, "name", c)).lower()


def _term_name(t, params) -> str:
    from tarski.syntax import Constant, Variable

    if isinstance(t, Variable):
        return _var(t)
    if isinstance(t, Constant):
        return _const(t)
    raise PddlError(f"unsupported term {t}")


def _function_term(t, params) -> Union[FunctionTerm, float, Expression]:
    """A numeric term: a function term, a number, or arithmetic over them (PDDL 2.1)."""
    from tarski.syntax import CompoundTerm, Constant
    from tarski.syntax.builtins import BuiltinFunctionSymbol

    if isinstance(t, CompoundTerm):
        symbol = t.symbol.name
        if isinstance(symbol, BuiltinFunctionSymbol):
            if symbol.value not in ARITHMETIC_OPS:
                raise PddlError(f"unsupported numeric function {symbol.value} in {t}")
            return Expression(symbol.value, tuple(_function_term(s, params) for s in t.subterms))
        return FunctionTerm(symbol.lower(), tuple(_term_name(s, params) for s in t.subterms))
    if isinstance(t, Constant):
        try:
            return float(t.name)
        except (TypeError, ValueError):
            pass
    if isinstance(t, (int, float)) and not isinstance(t, bool):   # tarski's value of (assign (f) 0)
        return float(t)
    raise PddlError(f"unsupported numeric expression {t}")


_COMPARISONS = {"<": "<", "<=": "<=", ">": ">", ">=": ">=", "=": "="}


def _comparison(formula, params) -> Optional[Comparison]:
    """A numeric condition ``(<= (f ?x) 3)``, or None when ``formula`` is not one
    (``(= ?x ?y)`` between objects is equality, a literal)."""
    from tarski.syntax import Atom as TAtom
    from tarski.syntax import CompoundTerm
    from tarski.syntax.builtins import BuiltinPredicateSymbol

    if not isinstance(formula, TAtom) or not isinstance(formula.predicate.name, BuiltinPredicateSymbol):
        return None
    op = formula.predicate.name.value
    if op not in _COMPARISONS:
        return None
    lhs, rhs = formula.subterms
    if op == "=" and not any(isinstance(t, CompoundTerm) or _is_number(t) for t in (lhs, rhs)):
        return None
    return Comparison(_COMPARISONS[op], _function_term(lhs, params), _function_term(rhs, params))


def _is_number(t) -> bool:
    try:
        float(getattr(t, "name", t))
    except (TypeError, ValueError):
        return False
    return True


def _atom(formula, params) -> Atom:
    from tarski.syntax import Atom as TAtom
    from tarski.syntax.builtins import BuiltinPredicateSymbol

    if not isinstance(formula, TAtom):
        raise PddlError(f"unsupported formula {formula}: only atoms, negations and conjunctions")
    symbol = formula.predicate.name
    if symbol == BuiltinPredicateSymbol.EQ:
        name = "="
    elif isinstance(symbol, BuiltinPredicateSymbol):
        raise PddlError(f"unsupported built-in predicate {symbol.value} in {formula}")
    else:
        name = symbol.lower()
    return Atom(name, tuple(_term_name(s, params) for s in formula.subterms))


def _conditions(formula, params) -> Tuple[Tuple[Literal, ...], Tuple[Comparison, ...]]:
    """A conjunction of literals and numeric comparisons (STRIPS + negative preconditions + PDDL 2.1)."""
    from tarski.syntax import CompoundFormula, Connective

    parts = formula.subformulas if isinstance(formula, CompoundFormula) and formula.connective == Connective.And \
        else (() if formula is None else (formula,))
    literals: Tuple[Literal, ...] = ()
    comparisons: Tuple[Comparison, ...] = ()
    for sub in parts:
        comparison = _comparison(sub, params)
        if comparison is not None:
            comparisons += (comparison,)
        elif isinstance(sub, CompoundFormula) and sub.connective == Connective.And:
            more, numeric = _conditions(sub, params)
            literals, comparisons = literals + more, comparisons + numeric
        else:
            literals += _literals(sub, params)
    return literals, comparisons


def _literals(formula, params) -> Tuple[Literal, ...]:
    """A conjunction of literals (what STRIPS + negative preconditions allow)."""
    from tarski.syntax import CompoundFormula, Connective, Tautology
    from tarski.syntax.builtins import BuiltinPredicateSymbol

    if formula is None or isinstance(formula, Tautology):
        return ()
    if isinstance(formula, CompoundFormula) and formula.connective == Connective.And:
        out: Tuple[Literal, ...] = ()
        for sub in formula.subformulas:
            out += _literals(sub, params)
        return out
    if _comparison(formula, params) is not None:
        raise PddlError(f"numeric condition {formula} inside a negation is not supported")
    if isinstance(formula, CompoundFormula) and formula.connective == Connective.Not:
        (inner,) = formula.subformulas
        return (Literal(_atom(inner, params), True),)
    from tarski.syntax import Atom as TAtom

    if isinstance(formula, TAtom) and formula.predicate.name == BuiltinPredicateSymbol.NE:
        return (Literal(Atom("=", tuple(_term_name(s, params) for s in formula.subterms)), True),)
    return (Literal(_atom(formula, params), False),)


def _where(path: Path, recorder, exc: Exception) -> Tuple[str, Optional[int]]:
    import re

    message = str(exc) or exc.__class__.__name__
    line = None
    match = re.match(r"line (\d+):(\d+) (.*)", message)
    if match:
        line, message = int(match.group(1)), match.group(3)
        if recorder is not None:
            line = recorder.line_of(line)
    elif isinstance(exc, PddlError) and exc.line:
        line, message = exc.line, exc.reason
    elif recorder is not None and recorder.error_line:
        line = recorder.error_line
    if isinstance(exc, PddlError):
        message = exc.reason
    message = message.replace(" (error msg: None)", "")
    return message, line


def _parse(path: Path, rule: str, reader, recorder):
    if not path.is_file():
        raise PddlError("no such file" if not path.exists() else "not a file", str(path))
    try:
        # Lower-cased here: tarski's lower-casing stream wrapper costs a
        # third of the parse time on big problems.
        text = path.read_text(encoding="utf-8").lower()
    except (OSError, UnicodeDecodeError) as exc:
        raise PddlError(f"cannot read: {exc}", str(path)) from None
    recorder.line_of = _same_line
    if rule == "problem":
        text = _take_function_values(text, recorder)
    else:
        text, recorder.processes, recorder.timed = _take_processes(text, str(path))
        text, recorder.line_of = _in_grammar_order(text, str(path))
    try:
        tree, _ = recorder.parse_string(text, rule)
        recorder.visit(tree)
    except PddlError as exc:
        message, line = _where(path, recorder, exc)
        raise PddlError(message, str(path), line) from None
    except Exception as exc:  # tarski raises many kinds; say where and what
        message, line = _where(path, recorder, exc)
        if exc.__class__.__name__ != "ParsingError":
            message = f"{exc.__class__.__name__}: {message}"
        raise PddlError(message, str(path), line) from None
    if rule == "domain":
        from tarski.io._fstrips.common import uniformize_costs

        uniformize_costs(reader.problem)


def _same_line(line: int) -> int:
    return line


_TIME_REQUIREMENT = re.compile(r"(\(\s*:requirements\b[^()]*?)\s:time\b")


_PROCESS_KEY = re.compile(r"\(\s*:process\b", re.IGNORECASE)


def declares_processes(path: PathLike) -> bool:
    """Whether the domain file has a PDDL+ ``(:process ...)`` (in a comment it does not count):
    a quick look at the text, for ENHSP's setting and VAL's timed plan, without parsing; an
    unchanged file (same time, size and inode) is not read again."""
    try:
        stat = Path(path).stat()
    except OSError:
        return False
    return _declares_processes(str(path), stat.st_mtime_ns, stat.st_size, stat.st_ino)


@functools.lru_cache(maxsize=16)
def _declares_processes(path: str, _mtime_ns: int, _size: int, _inode: int) -> bool:
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return False
    return any(_PROCESS_KEY.search(line.split(";", 1)[0]) for line in text.splitlines())


def _take_processes(text: str, source: str) -> Tuple[str, Tuple[str, ...], bool]:
    """The domain ``text`` without its PDDL+ ``(:process ...)`` sections and its ``:time``
    requirement, which tarski's grammar does not take (each replaced by blanks of the same lines,
    so that line numbers stay); the sections as written (whitespace normalised), and whether
    ``:time`` was required. A process needs ``:time``."""
    sections = _top_sections(text, source) or []
    processes = []
    out = text
    for start, end in reversed(sections):
        match = _SECTION_KEY.match(text, start)
        if match and match.group(1) == ":process":
            block = "\n".join(line.split(";", 1)[0].rstrip() for line in text[start:end].splitlines())
            processes.append(" ".join(block.split()))
            out = out[:start] + re.sub(r"[^\n]", " ", out[start:end]) + out[end:]
    timed = bool(_TIME_REQUIREMENT.search(out))
    if timed:
        out = _TIME_REQUIREMENT.sub(lambda m: m.group(1) + "      ", out, count=1)
    if processes and not timed:
        raise PddlError("a (:process ...) needs :time in the :requirements", source)
    return out, tuple(reversed(processes)), timed


#: The order of a domain's declarations in the PDDL BNF, and tarski's grammar.
_DECLARATIONS = (":requirements", ":types", ":constants", ":predicates", ":functions")
#: What opens a section of a domain (one inside another means a bracket is missing).
_SECTIONS = frozenset(_DECLARATIONS + (":action", ":derived", ":durative-action", ":process", ":event",
                                      ":constraints"))
_SECTION_KEY = re.compile(r"\(\s*([^\s()]+)")


def _top_sections(text: str, source: str) -> Optional[List[Tuple[int, int]]]:
    """(start, end) of each section directly inside ``(define ...)``, comments skipped.

    A section whose bracket never closes is refused here, naming its line: the
    sections could not be put in order, and tarski would report the order instead.
    """
    sections: List[Tuple[int, int]] = []
    depth, start, i, n = 0, 0, 0, len(text)
    while i < n:
        c = text[i]
        if c == ";":
            newline = text.find("\n", i)
            i = n if newline < 0 else newline
            continue
        if c == "(":
            depth += 1
            if depth == 2:
                start = i
            elif depth > 2:
                match = _SECTION_KEY.match(text, i)
                if match and match.group(1) in _SECTIONS:
                    outer = _SECTION_KEY.match(text, start)
                    raise PddlError(
                        f"the bracket that opens ({outer.group(1) if outer else '...'} at line "
                        f"{text.count(chr(10), 0, start) + 1} is not closed before ({match.group(1)}",
                        source, text.count("\n", 0, i) + 1)
        elif c == ")":
            depth -= 1
            if depth == 1:
                sections.append((start, i + 1))
            elif depth <= 0:
                return sections  # what follows is tarski's to report
        i += 1
    if depth >= 2:
        match = _SECTION_KEY.match(text, start)
        what = match.group(1) if match else "a section"
        raise PddlError(f"the bracket that opens ({what} is never closed (brackets do not balance)",
                        source, text.count("\n", 0, start) + 1)
    return None


def _in_grammar_order(text: str, source: str):
    """The domain ``text`` with its declarations in the BNF's order, and the map from
    a line of the new text to the line of the file.

    Fast Downward and VAL read :requirements, :types, :constants, :predicates and
    :functions in any order (the thesis's domains put :constants after :predicates);
    tarski's grammar takes only the BNF's. Each declaration appears once (Fast
    Downward refuses two).
    """
    sections = _top_sections(text, source)
    if not sections:
        return text, _same_line
    keyed = []
    seen = {}
    for start, end in sections:
        match = _SECTION_KEY.match(text, start)
        key = match.group(1) if match else ""
        if key in _DECLARATIONS:
            line = text.count("\n", 0, start) + 1
            if key in seen:
                raise PddlError(f"two {key} declarations (lines {seen[key]} and {line})", source, line)
            seen[key] = line
        keyed.append((key, start, end))
    rank = {key: i for i, key in enumerate(_DECLARATIONS)}
    head = [s for s in keyed if s[0] == "domain"]
    declarations = sorted((s for s in keyed if s[0] in rank), key=lambda s: rank[s[0]])
    others = [s for s in keyed if s[0] != "domain" and s[0] not in rank]
    order = head + declarations + others
    if order == keyed:
        return text, _same_line
    # Rebuild: the text before the first section, each section (with the blank
    # text after it) in the new order, then what follows the last one.
    gaps = [keyed[i + 1][1] if i + 1 < len(keyed) else keyed[i][2] for i in range(len(keyed))]
    pieces: List[str] = [text[:keyed[0][1]]]
    starts: List[Tuple[int, int]] = []  # (first line in the new text, first line in the file)
    new_line = pieces[0].count("\n") + 1
    for key, start, end in order:
        index = keyed.index((key, start, end))
        piece = text[start:gaps[index]]
        starts.append((new_line, text.count("\n", 0, start) + 1))
        if not piece[-1:].isspace():
            piece += "\n"
        pieces.append(piece)
        new_line += piece.count("\n")
    pieces.append(text[keyed[-1][2]:])
    tail_new, tail_file = new_line, text.count("\n", 0, keyed[-1][2]) + 1

    def line_of(line: int) -> int:
        if line < starts[0][0]:
            return line
        if line >= tail_new:
            return tail_file + (line - tail_new)
        new_start, file_start = max((s for s in starts if s[0] <= line), key=lambda s: s[0])
        return file_start + (line - new_start)

    return "".join(pieces), line_of


_VALUE = re.compile(r"\(\s*=\s*\(\s*([^\s()]+)((?:\s+[^\s()]+)*)\s*\)\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?)\s*\)")


def _take_function_values(text: str, recorder) -> str:
    """Read ``(= (f a b) N)`` of the init section here and blank them out.

    tarski's ANTLR parser needs ~0.3 ms per value: 1 s for a 50-position
    garden's 3,000 move-distances, 4 s at 100. The values are checked against
    the domain afterwards (``_check_values``) with their line numbers.
    """
    start = text.find("(:init")
    if start < 0:
        return text
    end = text.find("(:goal", start)
    end = len(text) if end < 0 else end
    # Comments blanked first, so a commented-out value is not read.
    section = re.sub(r";[^\n]*", lambda m: " " * len(m.group(0)), text[start:end])
    pieces, last = [], 0
    line = text.count("\n", 0, start) + 1
    for match in _VALUE.finditer(section):
        line += section.count("\n", last, match.start())
        recorder.fast_values.append(
            (FunctionTerm(match.group(1), tuple(match.group(2).split())), float(match.group(3)), line)
        )
        pieces.append(section[last:match.start()])
        pieces.append(re.sub(r"[^\n]", " ", match.group(0)))
        line += match.group(0).count("\n")
        last = match.end()
    pieces.append(section[last:])
    return text[:start] + "".join(pieces) + text[end:]


def _check_values(recorder, domain: Domain, source: str) -> None:
    types = {c.name: c.type for c in domain.constants}
    types.update((n.lower(), t.lower()) for n, t in recorder.object_decls)
    for term, value, line in recorder.fast_values:
        try:
            sig = domain.function(term.name)
        except PddlError:
            raise PddlError(f"unknown function {term.name}", source, line) from None
        if len(term.args) != sig.arity:
            raise PddlError(f"{term.name} takes {sig.arity} arguments, got {len(term.args)}", source, line)
        for arg, p in zip(term.args, sig.parameters):
            if arg not in types:
                raise PddlError(f"{term}: unknown object {arg}", source, line)
            if not domain.is_subtype(types[arg], p.type):
                raise PddlError(f"{term}: {arg} is a {types[arg]}, ?{p.name} wants a {p.type}", source, line)
        recorder.init_values.append((term, value))


def _new_reader():
    FstripsReader, Recorder, _ = _make_reader()
    reader = FstripsReader(raise_on_error=True, case_insensitive=True)
    recorder = Recorder(reader.problem, True, True)
    reader.parser = recorder
    return reader, recorder


def _domain_from(reader, recorder, source: str) -> Domain:
    problem = reader.problem
    types = tuple(TypedName(t, b or OBJECT) for t, b in recorder.type_decls if t != OBJECT)
    constants = tuple(TypedName(n.lower(), t.lower()) for n, t in recorder.constant_decls)
    operators = []
    for info in recorder.actions:
        action = problem.get_action(info["name"]) if info["name"] in problem.actions else None
        if action is None:  # tarski keeps the name as written
            action = next(a for a in problem.actions.values() if a.name.lower() == info["name"])
        params = info["params"]
        try:
            precondition, numeric_precondition = _conditions(action.precondition, params)
            adds, dels = [], []
            for eff in action.effects:
                from tarski.fstrips import AddEffect, DelEffect
                from tarski.syntax import Tautology

                if not isinstance(getattr(eff, "condition", Tautology()), Tautology):
                    raise PddlError(f"operator {info['name']}: conditional effects are not supported")
                if isinstance(eff, AddEffect):
                    adds.append(_atom(eff.atom, params))
                elif isinstance(eff, DelEffect):
                    dels.append(_atom(eff.atom, params))
                # functional effects are taken from the recorded numeric list below
            numeric = tuple(
                NumericEffect(op, _function_term(lhs, params), _function_term(rhs, params))
                for op, lhs, rhs in info["numeric"]
            )
            operators.append(Operator(info["name"], params, precondition, tuple(adds), tuple(dels), numeric,
                                      numeric_precondition))
        except PddlError as exc:
            raise PddlError(exc.reason, source, info["line"]) from None
    try:
        return Domain(
            name=(problem.domain_name or "").lower(),
            requirements=tuple(recorder.req_order) + ((":time",) if getattr(recorder, "timed", False) else ()),
            types=types,
            constants=constants,
            predicates=tuple(recorder.predicate_decls),
            functions=tuple(recorder.function_decls),
            operators=tuple(operators),
            source=source,
            processes=tuple(getattr(recorder, "processes", ())),
        )
    except PddlError as exc:
        raise PddlError(exc.reason, source) from None


def load_domain(path: PathLike) -> Domain:
    """Read a PDDL domain file; ``PddlError("file:line: reason")`` when it is bad. A file read
    before and unchanged since (same size, time and inode) is not parsed again: tarski takes
    0.3 s for the FarmBot domain, and every planning run reads it (issue 20)."""
    path = Path(path)
    try:
        stat = path.stat()
    except OSError:
        return _read_domain(str(path))      # the parser says what is wrong
    return _domain_version(str(path), stat.st_mtime_ns, stat.st_size, stat.st_ino)


@functools.lru_cache(maxsize=16)
def _domain_version(path: str, _mtime_ns: int, _size: int, _inode: int) -> Domain:
    return _read_domain(path)


def _read_domain(path: PathLike) -> Domain:
    path = Path(path)
    reader, recorder = _new_reader()
    _parse(path, "domain", reader, recorder)
    return _domain_from(reader, recorder, str(path))


def _flat(path: Path, domain: Domain) -> Optional[Problem]:
    from farmbot_rosplan.pddl.flat import read_flat_problem
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):   # tarski's path says what is wrong with the file
        return None
    return read_flat_problem(text, domain, str(path))


#: the problem read last: ((path, time, size, inode), the domain it was read with, the problem).
#: One only: the readers of one planning run read one file, and a planner node of a long run
#: writes a new file every transition (a 1,000-position problem's model is hundreds of MB). Reads
#: hold the lock, so that a second reader of the file being read waits for the first one's model.
_LAST_PROBLEM: Optional[Tuple[tuple, Domain, Problem]] = None
_PROBLEM_LOCK = threading.Lock()


def load_problem(path: PathLike, domain: Domain) -> Problem:
    """Read a PDDL problem of ``domain`` (whose ``source`` file is parsed first). The file read
    last, with the same domain and unchanged since (size, time and inode), is not read again: the
    planner interface, the task level and the route optimiser each need the model, the last two
    at once, and a 1,000-position problem with its move distances takes seconds (issue 21)."""
    global _LAST_PROBLEM
    path = Path(path)
    try:
        stat = path.stat()
    except OSError:
        return _load_problem(path, domain)      # the parser says what is wrong
    key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size, stat.st_ino)
    with _PROBLEM_LOCK:
        last = _LAST_PROBLEM
        if last is not None and last[0] == key and last[1] is domain:
            return last[2]
        problem = _load_problem(path, domain)
        _LAST_PROBLEM = (key, domain, problem)
        return problem


def _load_problem(path: Path, domain: Domain) -> Problem:
    fast = _flat(path, domain)   # the problems this package writes, 40x faster (pddl/flat.py, issue 20)
    if fast is not None:
        return fast
    reader, recorder = _new_reader()
    if domain.source and Path(domain.source).is_file():
        _parse(Path(domain.source), "domain", reader, recorder)
    else:
        from farmbot_rosplan.pddl.writer import format_domain

        try:
            text, _, _ = _take_processes(format_domain(domain).lower(), f"domain {domain.name}")
            tree, _ = recorder.parse_string(text, "domain")
            recorder.visit(tree)
        except Exception as exc:
            raise PddlError(f"cannot re-read domain {domain.name}: {exc}") from None
    _parse(path, "problem", reader, recorder)
    _check_values(recorder, domain, str(path))
    tproblem = reader.problem
    if recorder.domain_ref and recorder.domain_ref != domain.name:
        logging.getLogger(__name__).warning(
            "%s: problem is for domain %s, read with domain %s", path, recorder.domain_ref, domain.name
        )
    objects = tuple(TypedName(n.lower(), t.lower()) for n, t in recorder.object_decls)
    metric = None
    if tproblem.plan_metric is not None:
        sense = str(tproblem.plan_metric.opt_type).split(".")[-1].lower()
        sense = "minimize" if "min" in sense else "maximize"
        term = _function_term(tproblem.plan_metric.opt_expression, ())
        if not isinstance(term, FunctionTerm):
            raise PddlError("the metric must be a function term such as (total-cost)", str(path))
        metric = (sense, term)
    try:
        goal, numeric_goal = _conditions(tproblem.goal, ())
        problem = Problem(
            name=(tproblem.name or "").lower(),
            domain_name=recorder.domain_ref or domain.name,
            objects=objects,
            init=frozenset(recorder.init_atoms),
            functions=tuple(recorder.init_values),
            goal=goal,
            metric=metric,
            numeric_goal=numeric_goal,
        )
        problem.check(domain, str(path))
    except PddlError as exc:
        raise PddlError(exc.reason, str(path), exc.line) from None
    return problem
