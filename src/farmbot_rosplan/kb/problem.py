"""Problem generation from a knowledge base's state, as ROSPlan's problem interface does.

``problem_from_state`` rebuilds a Problem from what the KB services return
(instances with types, facts, functions, goals, metric), checking it against
the domain on the way, so a generated problem always fits the domain.
"""
from __future__ import annotations

from typing import Iterable, Optional, Sequence, Tuple

from farmbot_rosplan.kb.interface import KnowledgeInterface
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase


def problem_from_state(domain, instances: Iterable[Tuple[str, str]], facts: Sequence[KnowledgeItem],
                       functions: Sequence[KnowledgeItem], goals: Sequence[KnowledgeItem],
                       metric: Optional[KnowledgeItem], name: str = "task"):
    """A Problem named ``name`` (ROSPlan writes ``task``); KnowledgeError if the state does not fit."""
    kb = KnowledgeBase(domain)
    kinds, items = [], []
    for obj, type_name in instances:
        kinds.append(UpdateKind.ADD_KNOWLEDGE)
        items.append(KnowledgeItem(ItemKind.INSTANCE, name=obj, type=type_name))
    for item in facts:
        if not item.negated:      # closed world: explicitly false facts are simply absent
            kinds.append(UpdateKind.ADD_KNOWLEDGE)
            items.append(item)
    for item in functions:
        kinds.append(UpdateKind.ADD_KNOWLEDGE)
        items.append(KnowledgeItem(ItemKind.FUNCTION, name=item.name, values=item.values,
                                   function_value=item.function_value))
    for item in goals:
        kinds.append(UpdateKind.ADD_GOAL)
        items.append(item)
    if metric is not None:
        kinds.append(UpdateKind.ADD_METRIC)
        items.append(metric)
    kb.update_array(kinds, items)
    return kb.to_problem(name)


class ProblemGenerator:
    """Writes the KB's state as a problem item by item, through KnowledgeInterface's state reads
    (instances, propositions, functions, goals, metric), as ROSPlan's problem interface does: for
    a KB that cannot write its state itself (``KnowledgeInterface.problem_text``)."""

    def __init__(self, domain, kb: KnowledgeInterface, name: str = "task"):
        self.domain, self.kb, self.name = domain, kb, name

    def generate(self) -> str:
        from farmbot_rosplan.pddl.writer import format_problem
        # GetInstanceService gives names only: ask type by type, then keep the KB's order
        types = {t.name.lower() for t in self.domain.types} | {t.type.lower() for t in self.domain.types} | {"object"}
        type_of = {}
        for type_name in sorted(types):
            for obj in self.kb.instances(type_name, include_constants=False, include_subtypes=False):
                type_of[obj] = type_name
        instances = [(obj, type_of[obj]) for obj in self.kb.instances("", include_constants=False) if obj in type_of]
        problem = problem_from_state(self.domain, instances, self.kb.propositions(), self.kb.functions(),
                                     self.kb.goals(), self.kb.metric(), self.name)
        return format_problem(problem, self.domain)
