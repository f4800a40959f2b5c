"""The one contract of the knowledge base (PlanSys2's ProblemExpertInterface).

Every user of the KB (the dispatcher, the action interfaces, the APP
controller, problem generation) goes through ``KnowledgeInterface``. Two
classes implement it: the core ``kb.KnowledgeBase`` (in-process, for tests
and tools) and ``ros.knowledge_client.KnowledgeServiceClient`` (the same
calls over the KB node's services). ``test/unit/test_kb_interface.py``
checks that both keep every method with the same parameters.

Errors: a refused update or an unknown name raises ``KnowledgeError`` with
the reason (the KB is then unchanged); a KB that cannot be reached (a ROS
client whose service call failed) raises ``KnowledgeUnreachable``.
"""
from __future__ import annotations

from typing import Optional, Protocol, Sequence, Tuple, runtime_checkable

from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.kb.items import KnowledgeItem, QueryResult, UpdateKind
from farmbot_rosplan.pddl.model import GroundOperator, Operator


class KnowledgeUnreachable(FarmbotRosplanError):
    """The knowledge base did not answer (its node is down or the connection dropped)."""


@runtime_checkable
class KnowledgeInterface(Protocol):
    """What a user of the KB may call; names are folded to lower case on the way in."""

    # domain -------------------------------------------------------------

    def operator(self, name: str) -> Operator:
        """The domain's operator ``name``; KnowledgeError naming the known ones."""

    def operator_names(self) -> Tuple[str, ...]:
        """The domain's operators, in domain order."""

    # state --------------------------------------------------------------

    def instances(self, type_name: str = "", include_constants: bool = False,
                  include_subtypes: bool = True) -> Tuple[str, ...]:
        """Object names of ``type_name`` ("" = every type)."""

    def propositions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        """Stored FACT items of predicate ``name`` ("" = all), keys = the predicate's parameter names."""

    def functions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        """Stored FUNCTION items of ``name`` ("" = all) with their values."""

    def goals(self) -> Tuple[KnowledgeItem, ...]:
        """The goal, a conjunction of FACT items."""

    def metric(self) -> Optional[KnowledgeItem]:
        """The metric (an EXPRESSION item), None when there is none."""

    def query(self, items: Sequence[KnowledgeItem]) -> QueryResult:
        """Whether each item holds (closed world; "" arguments are wildcards)."""

    def problem_text(self, name: str = "task") -> str:
        """The state and goals as PDDL problem text named ``name``."""

    # updates ------------------------------------------------------------

    def update(self, kind: UpdateKind, item: KnowledgeItem) -> None:
        """One update; KnowledgeError with the reason when refused (KB unchanged)."""

    def update_array(self, kinds: Sequence[UpdateKind], items: Sequence[KnowledgeItem]) -> None:
        """Updates applied in order, all or nothing; KnowledgeError naming the refused one."""

    def apply_effects(self, ground_op: GroundOperator) -> None:
        """A ground operator's effects (delete, add, numeric), all or nothing."""

    def clear(self) -> None:
        """Remove instances, facts, functions, goals and the metric (constants stay)."""

    def reset(self) -> None:
        """Back to the loaded problem."""
