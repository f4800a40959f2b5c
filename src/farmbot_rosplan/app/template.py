"""Instantiating the thesis's APP template on a garden (thesis section VII-A).

The APP of Fig. 28 is a template: "sow all positions", "water all plants".
A compact template writes each such proposition once with ``"foreach":
"plant"``; instantiating it on a garden repeats it for every planting
position, substituting ``{i}``, ``{position}``, ``{plant}`` and ``{seed}``.
The generated JSON is in the thesis's full format and is what the
controller reads.
"""
from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Dict, Iterator, List, Mapping, Union

from ..errors import AppDefinitionError, clip
from .loader import json_type

_LIST_KEYS = ("Guards", "MaintenanceGoals", "AchievementGoals")


def plant_slots(garden) -> Iterator[Dict[str, str]]:
    """One substitution per planting position: position k holds plantk from seedk."""
    for i, location in enumerate(garden.positions, start=1):
        yield {"i": str(i), "position": location.name, "plant": f"plant{i}", "seed": f"seed{i}"}


def instantiate(template: Mapping, garden, source: str = "") -> dict:
    """Returns the full APP JSON (as a dict) for ``garden``. Every malformed part
    of the template is reported with its JSON path, all together in one
    AppDefinitionError (the loader then checks the result against the domain)."""
    errors: List[str] = []
    out = _instantiate(template, list(plant_slots(garden)), errors)
    if errors:
        raise AppDefinitionError(f"{len(errors)} error(s) in the template:\n  " + "\n  ".join(errors), source or None)
    return out


def _instantiate(template, slots: List[Mapping[str, str]], errors: List[str]) -> dict:
    if not isinstance(template, Mapping) or "Transitions" not in template:
        errors.append("$: a template is a JSON object with 'States' and 'Transitions'")
        return {}
    states = template.get("States", [])
    if not isinstance(states, list):
        errors.append(f"$.States: must be a list of state names, not {json_type(states)}")
        states = []
    out = {"States": list(states), "Transitions": []}
    transitions = template["Transitions"]
    if not isinstance(transitions, list):
        errors.append(f"$.Transitions: must be a list of transitions, not {json_type(transitions)}")
        return out
    for ti, transition in enumerate(transitions):
        if not isinstance(transition, Mapping):
            errors.append(f"$.Transitions[{ti}]: must be an object, not {json_type(transition)}")
            continue
        full = {k: v for k, v in transition.items() if k not in _LIST_KEYS}
        for key in _LIST_KEYS:
            items = transition.get(key, [])
            if not isinstance(items, list):
                errors.append(f"$.Transitions[{ti}].{key}: must be a list of propositions, not {json_type(items)}")
                continue
            props: List[dict] = []
            for pi, prop in enumerate(items):
                where = f"$.Transitions[{ti}].{key}[{pi}]"
                if not isinstance(prop, Mapping):
                    errors.append(f"{where}: must be an object with 'predicate' and 'parameters', "
                                  f"not {json_type(prop)}")
                    continue
                foreach = prop.get("foreach")
                if foreach is None:
                    props.extend(_substitute(prop, {}, where, errors))
                elif foreach == "plant":
                    for slot in slots:
                        got = _substitute(prop, slot, where, errors)
                        props.extend(got)
                        if not got:
                            break       # one error per proposition, not one per plant
                else:
                    errors.append(f"{where}.foreach: unknown {clip(json.dumps(foreach), 60)}; only 'plant' is known")
            full[key] = props
        out["Transitions"].append(full)
    return out


#: ``{name}`` placeholders only: str.format would also run ``{0}``, ``{plant.x}`` and
#: ``{i:>999999999}`` (a gigabyte string) from a template.
_PLACEHOLDER = re.compile(r"\{([^{}]*)\}")


def _substitute(prop: Mapping, slot: Mapping[str, str], where: str, errors: List[str]) -> List[dict]:
    """[the proposition with the slot's values], or [] after adding the errors."""
    predicate = prop.get("predicate")
    if not isinstance(predicate, str) or not predicate:
        errors.append(f"{where}.predicate: a proposition needs a predicate name (a string)")
        return []
    params = prop.get("parameters", {})
    if not isinstance(params, Mapping):
        errors.append(f"{where}.parameters: must map parameter names to object names, not {json_type(params)}")
        return []
    out = {}
    for name, value in params.items():
        if not isinstance(value, str):
            errors.append(f"{where}.parameters.{clip(name, 60)}: must be an object name (a string), "
                          f"not {json_type(value)}")
            return []
        unknown = [m for m in _PLACEHOLDER.findall(value) if m not in slot]
        stray = "{" in _PLACEHOLDER.sub("", value) or "}" in _PLACEHOLDER.sub("", value)
        if unknown or stray:
            known = ", ".join("{%s}" % k for k in slot) or "none outside a foreach"
            bad = ", ".join("{%s}" % clip(u, 40) for u in unknown) or "an unmatched brace"
            errors.append(f"{where}.parameters.{clip(name, 60)}: cannot substitute {bad}; known placeholders: {known}")
            return []
        out[name] = _PLACEHOLDER.sub(lambda m: slot[m.group(1)], value)
    return [{"predicate": predicate, "parameters": out}]


def load_template(path: Union[str, Path]) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except UnicodeDecodeError:
        raise AppDefinitionError("not UTF-8 text", str(path)) from None
    except OSError as err:
        raise AppDefinitionError(f"cannot read the template: {err.strerror}", str(path)) from None
    except json.JSONDecodeError as err:
        raise AppDefinitionError(f"invalid JSON: {err.msg}", str(path), err.lineno) from None
