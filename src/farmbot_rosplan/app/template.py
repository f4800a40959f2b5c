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
from pathlib import Path
from typing import Dict, Iterator, List, Mapping, Union

from ..errors import AppDefinitionError

_LIST_KEYS = ("Guards", "MaintenanceGoals", "AchievementGoals")


def plant_slots(garden) -> Iterator[Dict[str, str]]:
    """One substitution per planting position: position k holds plantk from seedk."""
    for i, location in enumerate(garden.positions, start=1):
        yield {"i": str(i), "position": location.name, "plant": f"plant{i}", "seed": f"seed{i}"}


def instantiate(template: Mapping, garden, source: str = "") -> dict:
    """Returns the full APP JSON (as a dict) for ``garden``."""
    if not isinstance(template, Mapping) or "Transitions" not in template:
        raise AppDefinitionError("a template needs 'States' and 'Transitions'", source or None)
    slots = list(plant_slots(garden))
    out = {"States": list(template.get("States", [])), "Transitions": []}
    for ti, transition in enumerate(template["Transitions"]):
        full = {k: v for k, v in transition.items() if k not in _LIST_KEYS}
        for key in _LIST_KEYS:
            props: List[dict] = []
            for pi, prop in enumerate(transition.get(key, [])):
                where = f"$.Transitions[{ti}].{key}[{pi}]"
                foreach = prop.get("foreach")
                if foreach is None:
                    props.append(_substitute(prop, {}, where, source))
                elif foreach == "plant":
                    props.extend(_substitute(prop, slot, where, source) for slot in slots)
                else:
                    raise AppDefinitionError(f"{where}.foreach: unknown {foreach!r}; only 'plant' is known", source or None)
            full[key] = props
        out["Transitions"].append(full)
    return out


def _substitute(prop: Mapping, slot: Mapping[str, str], where: str, source: str) -> dict:
    try:
        params = {k: v.format(**slot) for k, v in prop.get("parameters", {}).items()}
    except (KeyError, AttributeError, ValueError) as err:
        raise AppDefinitionError(f"{where}.parameters: cannot substitute {err}", source or None) from None
    return {"predicate": prop["predicate"], "parameters": params}


def load_template(path: Union[str, Path]) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except OSError as err:
        raise AppDefinitionError(f"cannot read the template: {err.strerror}", str(path)) from None
    except json.JSONDecodeError as err:
        raise AppDefinitionError(f"invalid JSON: {err.msg}", str(path), err.lineno) from None
