"""KnowledgeServiceClient: the KnowledgeClient protocol (and what the
dispatcher and problem interface need) over the knowledge base's services.

Other nodes (action interfaces, the dispatcher, the APP controller) use it
instead of the in-process KnowledgeBase. Proxies are persistent (one TCP
connection each, re-opened once if the connection dropped) and serialised by
a lock, so one client may be shared between threads.
"""
from __future__ import annotations

import threading
from typing import Dict, Optional, Sequence, Tuple

import rospy
from std_srvs.srv import Empty, Trigger

from farmbot_rosplan import srv as fs
from farmbot_rosplan.errors import KnowledgeError
from farmbot_rosplan.kb.items import KnowledgeItem, QueryResult, UpdateKind
from farmbot_rosplan.ros import convert


class _Proxy:
    def __init__(self, name, srv_type):
        self.name, self.srv_type = name, srv_type
        self.lock = threading.Lock()
        self.proxy = None

    def __call__(self, *args, **kwargs):
        with self.lock:
            for attempt in (0, 1):
                if self.proxy is None:
                    self.proxy = rospy.ServiceProxy(self.name, self.srv_type, persistent=True)
                try:
                    return self.proxy(*args, **kwargs)
                except rospy.ServiceException as err:
                    # a failed call with a reason (handler error) is final; a dropped connection is retried once
                    self.proxy.close()
                    self.proxy = None
                    if attempt or "responded with an error" in str(err):
                        raise
                except rospy.ROSException:
                    self.proxy = None
                    if attempt:
                        raise


class KnowledgeServiceClient:
    """Talks to ``/<knowledge_base>/...``; raise KnowledgeError on refusals."""

    def __init__(self, knowledge_base: str = "rosplan_knowledge_base"):
        self.prefix = "/" + knowledge_base.strip("/") + "/"
        p = self.prefix
        self._query = _Proxy(p + "query_state", fs.KnowledgeQueryService)
        self._update_array = _Proxy(p + "update_array", fs.KnowledgeUpdateServiceArray)
        self._apply = _Proxy(p + "apply_effects", fs.ApplyOperatorEffects)
        self._details = _Proxy(p + "domain/operator_details", fs.GetDomainOperatorDetailsService)
        self._operators = _Proxy(p + "domain/operators", fs.GetDomainOperatorService)
        self._name = _Proxy(p + "domain/name", fs.GetDomainNameService)
        self._instances = _Proxy(p + "state/instances", fs.GetInstanceService)
        self._props = _Proxy(p + "state/propositions", fs.GetAttributeService)
        self._functions = _Proxy(p + "state/functions", fs.GetAttributeService)
        self._goals = _Proxy(p + "state/goals", fs.GetAttributeService)
        self._metric = _Proxy(p + "state/metric", fs.GetMetricService)
        self._clear = _Proxy(p + "clear", Empty)
        self._reset = _Proxy(p + "reset", Trigger)
        self._op_cache: Dict[str, object] = {}

    def wait(self, timeout: Optional[float] = None) -> bool:
        """True once the KB's services are up."""
        try:
            for name in ("query_state", "update_array", "apply_effects", "domain/operator_details", "state/goals"):
                rospy.wait_for_service(self.prefix + name, timeout=timeout)
            return True
        except rospy.ROSException:
            return False

    # KnowledgeClient ------------------------------------------------------

    def query(self, items: Sequence[KnowledgeItem]) -> QueryResult:
        items = list(items)
        res = self._query([convert.item_to_msg(i) for i in items])
        results = tuple(bool(r) for r in res.results)
        return QueryResult(bool(res.all_true), results, tuple(i for i, ok in zip(items, results) if not ok))

    def update_array(self, kinds: Sequence[UpdateKind], items: Sequence[KnowledgeItem]) -> None:
        res = self._update_array([int(k) for k in kinds], [convert.item_to_msg(i) for i in items])
        if not res.success:
            raise KnowledgeError(res.message or "the knowledge base refused the update (no reason given)")

    def update(self, kind: UpdateKind, item: KnowledgeItem) -> None:
        self.update_array([kind], [item])

    def apply_effects(self, ground_op) -> None:
        op = self.operator(ground_op.name)
        keys = [p.name for p in op.parameters]
        res = self._apply(ground_op.name, convert.kv(zip(keys, ground_op.args)))
        if not res.success:
            raise KnowledgeError(res.message or "the knowledge base refused the effects (no reason given)")

    def operator(self, name: str):
        key = name.lower()
        if key not in self._op_cache:
            try:
                res = self._details(key)
            except rospy.ServiceException as err:
                raise KnowledgeError(f"operator {name!r}: {err}") from None
            self._op_cache[key] = convert.operator_from_msg(res.op)
        return self._op_cache[key]

    # the rest of the KB, for the dispatcher, the problem interface and the APP controller

    def goals(self) -> Tuple[KnowledgeItem, ...]:
        return tuple(convert.item_from_msg(m) for m in self._goals("").attributes)

    def propositions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        return tuple(convert.item_from_msg(m) for m in self._props(name).attributes)

    def functions(self, name: str = "") -> Tuple[KnowledgeItem, ...]:
        return tuple(convert.item_from_msg(m) for m in self._functions(name).attributes)

    def instances(self, type_name: str = "", include_constants: bool = False,
                  include_subtypes: bool = True) -> Tuple[str, ...]:
        return tuple(self._instances(type_name, include_constants, include_subtypes).instances)

    def metric(self) -> Optional[KnowledgeItem]:
        msg = self._metric().metric
        if not msg.optimization:
            return None
        return convert.item_from_msg(msg)

    def domain_name(self) -> str:
        return self._name().domain_name

    def operator_names(self) -> Tuple[str, ...]:
        return tuple(f.name for f in self._operators().operators)

    def clear(self) -> None:
        self._clear()

    def reset(self) -> str:
        res = self._reset()
        if not res.success:
            raise KnowledgeError(res.message)
        return res.message
