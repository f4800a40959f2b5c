"""KnowledgeServiceClient: the one ROS client of the knowledge base.

It implements ``kb.KnowledgeInterface`` over the KB node's services, so
every other node (action interfaces, the dispatcher, the parsing and problem
interfaces, the APP controller) uses the KB as a test uses the in-process
``KnowledgeBase``. Each service is a ``ros.common.PersistentService`` (one
connection, its retry rule, a lock), so one client may be shared between
threads. A refusal raises KnowledgeError with the KB's reason; a KB that
does not answer raises KnowledgeUnreachable.
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

import rospy
from std_srvs.srv import Empty, Trigger

from farmbot_rosplan import srv as fs
from farmbot_rosplan.errors import KnowledgeError
from farmbot_rosplan.kb.interface import KnowledgeUnreachable
from farmbot_rosplan.kb.items import KnowledgeItem, QueryResult, UpdateKind
from farmbot_rosplan.names import KNOWLEDGE_BASE_NODE
from farmbot_rosplan.pddl.model import GroundOperator, Operator
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import PersistentService, handler_failed


class KnowledgeServiceClient:
    """``kb.KnowledgeInterface`` over ``<knowledge_base>/...``; see the module docstring. A relative
    ``knowledge_base`` (the default) resolves in the node's namespace, as ROSPlan's names do."""

    def __init__(self, knowledge_base: str = KNOWLEDGE_BASE_NODE):
        self.prefix = knowledge_base.rstrip("/") + "/"
        p = self.prefix
        self._query = PersistentService(p + "query_state", fs.KnowledgeQueryService)
        self._update_array = PersistentService(p + "update_array", fs.KnowledgeUpdateServiceArray)
        self._apply = PersistentService(p + "apply_effects", fs.ApplyOperatorEffects)
        self._details = PersistentService(p + "domain/operator_details", fs.GetDomainOperatorDetailsService)
        self._operators = PersistentService(p + "domain/operators", fs.GetDomainOperatorService)
        self._name = PersistentService(p + "domain/name", fs.GetDomainNameService)
        self._instances = PersistentService(p + "state/instances", fs.GetInstanceService)
        self._props = PersistentService(p + "state/propositions", fs.GetAttributeService)
        self._functions = PersistentService(p + "state/functions", fs.GetAttributeService)
        self._goals = PersistentService(p + "state/goals", fs.GetAttributeService)
        self._metric = PersistentService(p + "state/metric", fs.GetMetricService)
        self._problem = PersistentService(p + "state/problem", fs.GetProblemService)
        self._clear = PersistentService(p + "clear", Empty)
        self._reset = PersistentService(p + "reset", Trigger)
        self._op_cache: Dict[str, object] = {}

    def wait(self, timeout: Optional[float] = None) -> bool:
        """True once the KB's services are up."""
        try:
            for name in ("query_state", "update_array", "apply_effects", "domain/operator_details", "state/goals"):
                rospy.wait_for_service(self.prefix + name, timeout=timeout)
            return True
        except rospy.ROSException:
            return False

    @staticmethod
    def _call(service: PersistentService, *args, **kwargs):
        try:
            return service(*args, **kwargs)
        except (rospy.ROSException, OSError) as err:
            if handler_failed(err):
                raise KnowledgeError(str(err)) from None
            raise KnowledgeUnreachable(f"{service.name}: {err}") from None

    # domain ---------------------------------------------------------------

    def operator(self, name: str) -> Operator:
        key = name.lower()
        if key not in self._op_cache:
            try:
                res = self._call(self._details, key)
            except KnowledgeError as err:
                raise KnowledgeError(f"operator {name!r}: {err.reason}") from None
            self._op_cache[key] = convert.operator_from_msg(res.op)
        return self._op_cache[key]

    def operator_names(self) -> Tuple[str, ...]:
        return tuple(f.name for f in self._call(self._operators).operators)

    def domain_name(self) -> str:
        return self._call(self._name).domain_name

    # state ----------------------------------------------------------------

    def query(self, items: Sequence[KnowledgeItem]) -> QueryResult:
        items = list(items)
        res = self._call(self._query, [convert.item_to_msg(i) for i in items])
        results = tuple(bool(r) for r in res.results)
        return QueryResult(bool(res.all_true), results, tuple(i for i, ok in zip(items, results) if not ok))

    def update_array(self, kinds: Sequence[UpdateKind], items: Sequence[KnowledgeItem]) -> None:
        res = self._call(self._update_array, [int(k) for k in kinds], [convert.item_to_msg(i) for i in items])
        if not res.success:
            raise KnowledgeError(res.message or "the knowledge base refused the update (no reason given)")

    def update(self, kind: UpdateKind, item: KnowledgeItem) -> None:
        self.update_array([kind], [item])

    def apply_effects(self, ground_op: GroundOperator) -> None:
        op = self.operator(ground_op.name)
        keys = [p.name for p in op.parameters]
        res = self._call(self._apply, ground_op.name, convert.kv(zip(keys, ground_op.args)))
        if not res.success:
            raise KnowledgeError(res.message or "the knowledge base refused the effects (no reason given)")

    def goals(self) -> Tuple[KnowledgeItem, ...]:
        return tuple(convert.item_from_msg(m) for m in self._call(self._goals, "").attributes)

    def propositions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        return tuple(convert.item_from_msg(m) for m in self._call(self._props, name).attributes)

    def functions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        return tuple(convert.item_from_msg(m) for m in self._call(self._functions, name).attributes)

    def instances(self, type_name: str = "", include_constants: bool = False,
                  include_subtypes: bool = True) -> Tuple[str, ...]:
        return tuple(self._call(self._instances, type_name, include_constants, include_subtypes).instances)

    def metric(self) -> Optional[KnowledgeItem]:
        msg = self._call(self._metric).metric
        if not msg.optimization:
            return None
        return convert.item_from_msg(msg)

    def problem_text(self, name: str = "task") -> str:
        res = self._call(self._problem, problem_name=name)
        if not res.success:
            raise KnowledgeError(f"the KB could not write its state as a problem: {res.message}")
        return res.problem_string

    def clear(self) -> None:
        self._call(self._clear)

    def reset(self) -> None:
        res = self._call(self._reset)
        if not res.success:
            raise KnowledgeError(res.message)
