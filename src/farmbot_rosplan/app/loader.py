"""Reading and validating an APP definition in the thesis's JSON format.

Every error names its JSON path (``$.Transitions[2].Guards[0].parameters``)
and its reason; all errors are collected and raised together, so a user fixes
a file in one pass, and nothing starts from a program that does not validate.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ..errors import AppDefinitionError, clip
from .model import Program, Proposition, Transition
from .schedule import Schedule

_TRANSITION_KEYS = ("name", "StartState", "EndState", "Guards", "MaintenanceGoals", "AchievementGoals", "Schedule")
_LISTS = (("Guards", "guards"), ("MaintenanceGoals", "maintenance"), ("AchievementGoals", "achievement"))


@dataclass(frozen=True)
class Vocabulary:
    """What a program may name: the domain's predicates and the world's objects.

    ``predicates`` maps a predicate to its (parameter name, type) pairs, in order;
    ``objects`` maps every object and constant to its type.
    """

    predicates: Mapping[str, Tuple[Tuple[str, str], ...]]
    objects: Mapping[str, str]
    is_subtype: Callable[[str, str], bool] = lambda sub, sup: sub == sup


def vocabulary_from(domain, problem=None, extra_objects: Optional[Mapping[str, str]] = None) -> Vocabulary:
    """Builds the vocabulary from a pddl.model Domain and an (initial) Problem."""
    predicates = {
        sig.name.lower(): tuple((p.name.lower(), p.type.lower()) for p in sig.parameters)
        for sig in domain.predicates
    }
    objects: Dict[str, str] = {c.name.lower(): c.type.lower() for c in domain.constants}
    if problem is not None:
        objects.update({o.name.lower(): o.type.lower() for o in problem.objects})
    if extra_objects:
        objects.update({k.lower(): v.lower() for k, v in extra_objects.items()})
    return Vocabulary(predicates, objects, domain.is_subtype)


def load_program(source: Union[str, Path, Mapping], vocabulary: Optional[Vocabulary] = None) -> Program:
    """Reads a program from a JSON file (or an already-parsed mapping) and validates it.

    With a vocabulary, predicates, parameter names, arities, objects and types
    are checked against the domain and the world; without one, only structure.
    """
    name = ""
    if not isinstance(source, (str, Path)):
        data = source           # parsed JSON: a mapping, or anything else _build reports
    else:
        name = str(source)
        try:
            text = Path(source).read_text()
        except UnicodeDecodeError:
            raise AppDefinitionError("cannot read the program: not UTF-8 text", name) from None
        except OSError as err:
            raise AppDefinitionError(f"cannot read the program: {err.strerror}", name) from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise AppDefinitionError(f"invalid JSON: {err.msg}", name, err.lineno) from None
    errors: List[str] = []
    program = _build(data, vocabulary, errors, name)
    if errors:
        raise AppDefinitionError(
            f"{len(errors)} error(s) in the program:\n  " + "\n  ".join(errors), name or None)
    return program


def _build(data, vocabulary, errors: List[str], name: str) -> Optional[Program]:
    if not isinstance(data, Mapping):
        errors.append("$: the program must be a JSON object with 'States' and 'Transitions'")
        return None
    states = data.get("States")
    if not isinstance(states, list) or not states or not all(isinstance(s, str) and s for s in states):
        errors.append("$.States: must be a non-empty list of state names")
        states = []
    seen = set()
    for i, s in enumerate(states):
        if s in seen:
            errors.append(f"$.States[{i}]: duplicate state {_echo(s)}")
        seen.add(s)
    transitions_data = data.get("Transitions")
    if not isinstance(transitions_data, list):
        errors.append("$.Transitions: must be a list of transitions")
        transitions_data = []
    transitions: List[Transition] = []
    names = set()
    for i, t in enumerate(transitions_data):
        path = f"$.Transitions[{i}]"
        if not isinstance(t, Mapping):
            errors.append(f"{path}: must be an object")
            continue
        unknown = sorted(set(map(str, t)) - set(_TRANSITION_KEYS))
        if unknown:
            errors.append(f"{path}: unknown key(s) {clip(', '.join(map(_echo, unknown)), 300)}; "
                          f"expected {', '.join(_TRANSITION_KEYS)}")
        tname = t.get("name")
        if not isinstance(tname, str) or not tname:
            errors.append(f"{path}.name: a transition needs a name")
            tname = f"<transition {i}>"
        elif tname in names:
            errors.append(f"{path}.name: duplicate transition name {_echo(tname)}")
        names.add(tname)
        ends = {}
        for key in ("StartState", "EndState"):
            value = t.get(key)
            if not isinstance(value, str):
                # a list or an object is unhashable: checking it against the states raised TypeError
                errors.append(f"{path}.{key}: must be a state name (a string), not {json_type(value)}")
                value = ""
            elif value not in seen:
                errors.append(f"{path}.{key}: unknown state {_echo(value)}; states are "
                              f"{clip(', '.join(states), 300)}")
            ends[key] = value
        lists = {}
        for key, attr in _LISTS:
            raw = t.get(key, [])
            if not isinstance(raw, list):
                errors.append(f"{path}.{key}: must be a list of propositions")
                raw = []
            lists[attr] = tuple(
                p for p in (_proposition(item, f"{path}.{key}[{j}]", vocabulary, errors) for j, item in enumerate(raw))
                if p is not None)
        transitions.append(Transition(tname, ends["StartState"], ends["EndState"], **lists,
                                      schedules=_schedules(t.get("Schedule"), f"{path}.Schedule", tname, errors)))
    if not states:
        return None
    return Program(tuple(states), tuple(transitions), name)


def _schedules(raw, path: str, name: str, errors: List[str]) -> Tuple[Schedule, ...]:
    """A transition's "Schedule": absent (due whenever applicable), one object, or a list of them
    (several farm events running one sequence)."""
    if raw is None:
        return ()
    if isinstance(raw, list):
        if not raw:
            errors.append(f"{path} (transition {_echo(name)}): an empty list; leave it out for no schedule")
        found = [Schedule.from_json(item, f"{path}[{i}]", errors, name) for i, item in enumerate(raw)]
    else:
        found = [Schedule.from_json(raw, path, errors, name)]
    return tuple(s for s in found if s is not None)


def _proposition(item, path: str, vocabulary: Optional[Vocabulary], errors: List[str]) -> Optional[Proposition]:
    if not isinstance(item, Mapping) or not isinstance(item.get("predicate"), str):
        errors.append(f"{path}: must be an object with 'predicate' and 'parameters'")
        return None
    predicate = item["predicate"].lower()
    params = item.get("parameters", {})
    if not isinstance(params, Mapping) or not all(isinstance(k, str) and isinstance(v, str)
                                                  for k, v in params.items()):
        errors.append(f"{path}.parameters: must map parameter names to object names")
        return None
    given = {k.lower().lstrip("?"): v.lower() for k, v in params.items()}
    if vocabulary is None:
        return Proposition(predicate, tuple(given.items()))
    signature = vocabulary.predicates.get(predicate)
    if signature is None:
        errors.append(f"{path}.predicate: unknown predicate {_echo(predicate)}")
        return None
    expected = [p for p, _ in signature]
    if sorted(given) != sorted(expected):
        errors.append(
            f"{path}.parameters: {predicate} takes {len(expected)} parameter(s) "
            f"({', '.join(expected) or 'none'}), got {clip(', '.join(sorted(given)), 200) or 'none'}")
        return None
    ok = True
    for pname, ptype in signature:
        obj = given[pname]
        otype = vocabulary.objects.get(obj)
        if otype is None:
            errors.append(f"{path}.parameters.{pname}: unknown object {_echo(obj)}")
            ok = False
        elif not vocabulary.is_subtype(otype, ptype):
            errors.append(f"{path}.parameters.{pname}: object {_echo(obj)} is a {otype}, {predicate} wants a {ptype}")
            ok = False
    if not ok:
        return None
    return Proposition(predicate, tuple((p, given[p]) for p in expected))


def _echo(value) -> str:
    """A value from the file, quoted and cut short (a 1 MB name must not become a 1 MB error)."""
    return clip(repr(value), 80)


def json_type(value) -> str:
    """The JSON type of a value, for error messages ("a list", "null", ...)."""
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null", int: "a number",
            float: "a number"}.get(type(value), type(value).__name__)


def dump_program(program: Program) -> str:
    return json.dumps(program.to_json(), indent=2) + "\n"


def all_propositions(program: Program) -> Sequence[Proposition]:
    return [p for t in program.transitions for p in t.guards + t.maintenance + t.achievement]
