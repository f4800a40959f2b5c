"""rosplan_knowledge_base: the knowledge base node (ROSPlan's names).

Parameters (read once):
  ~domain_path   PDDL domain file (required)
  ~problem_path  PDDL problem loaded as the initial state (optional; ``reset`` returns to it)
  ~state_db      the farm store (SQLite, store/): the state is saved there after every accepted
                 update ("" = nowhere)
  ~resume        with state_db: start from the stored state instead of problem_path's
  ~work_dir      the run's directory: its run lock (store/lock.py) is held for the node's life, and a
                 second run there is refused ("" = no lock; farm.launch sets it)

Services (all private):
  domain/name, domain/types, domain/predicates, domain/functions, domain/operators,
  domain/operator_details, domain/predicate_details,
  state/instances, state/propositions, state/functions, state/goals, state/metric,
  state/problem (GetProblemService, added: the state as PDDL problem text in one call),
  query_state, update, update_array, clear (std_srvs/Empty), reset (std_srvs/Trigger, added),
  apply_effects (farmbot_rosplan/ApplyOperatorEffects, added: a ground operator's effects, atomically)

Topics: status/update (StatusUpdate) after every change.

Refused updates answer ``success: false`` with the reason in ``message``; the
KB is then unchanged. operator_details and predicate_details of an unknown
name fail the call with the reason (as ROSPlan's fail, but with a reason).
"""
from __future__ import annotations

import threading

import rospy
from std_srvs.srv import Empty, EmptyResponse, Trigger, TriggerResponse

from farmbot_rosplan import srv as fs
from farmbot_rosplan.errors import FarmbotRosplanError, KnowledgeError
from farmbot_rosplan.kb import KnowledgeBase
from farmbot_rosplan.kb.node_params import KNOWLEDGE_BASE, KnowledgeBaseConfig
from farmbot_rosplan.msg import StatusUpdate
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import StopAfterRun, caller_of, guarded, route_logging_to_rosout
from farmbot_rosplan.ros.params import node_config


def build_knowledge_base(config: KnowledgeBaseConfig) -> KnowledgeBase:
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    if not config.domain_path:
        raise KnowledgeError("parameter ~domain_path is not set")
    domain = load_domain(config.domain_path)
    kb = KnowledgeBase(domain)
    if config.problem_path:
        kb.load_problem(load_problem(config.problem_path, domain))
    return kb


class KnowledgeBaseNode:
    """Wires a core KnowledgeBase to ROSPlan's services; see the module docstring."""

    def __init__(self, kb: KnowledgeBase, store=None):
        self.kb = kb
        self.store = store          # a store.parts.KbSaver: the state is saved after every change
        self.lock = threading.Lock()
        self._services = []
        self.status_pub = None

    def setup(self) -> None:
        self.status_pub = rospy.Publisher("~status/update", StatusUpdate, queue_size=10, latch=True)
        s = self._service
        s("domain/name", fs.GetDomainNameService, self.domain_name)
        s("domain/types", fs.GetDomainTypeService, self.domain_types)
        s("domain/predicates", fs.GetDomainAttributeService, self.domain_predicates)
        s("domain/functions", fs.GetDomainAttributeService, self.domain_functions)
        s("domain/operators", fs.GetDomainOperatorService, self.domain_operators)
        s("domain/operator_details", fs.GetDomainOperatorDetailsService, self.operator_details)
        s("domain/predicate_details", fs.GetDomainPredicateDetailsService, self.predicate_details)
        s("state/instances", fs.GetInstanceService, self.state_instances)
        s("state/propositions", fs.GetAttributeService, self.state_propositions)
        s("state/functions", fs.GetAttributeService, self.state_functions)
        s("state/goals", fs.GetAttributeService, self.state_goals)
        s("state/metric", fs.GetMetricService, self.state_metric)
        s("state/problem", fs.GetProblemService, self.state_problem)
        s("query_state", fs.KnowledgeQueryService, self.query_state)
        s("update", fs.KnowledgeUpdateService, self.update)
        s("update_array", fs.KnowledgeUpdateServiceArray, self.update_array)
        s("apply_effects", fs.ApplyOperatorEffects, self.apply_effects)
        s("clear", Empty, self.clear)
        s("reset", Trigger, self.reset)
        rospy.loginfo("KB ready: domain %s, %s", self.kb.domain_name, self.kb.counts())

    def _service(self, name, srv_type, handler):
        self._services.append(rospy.Service("~" + name, srv_type, handler))

    def _changed(self, request) -> None:
        if self.store is not None:
            try:
                with self.lock:     # one snapshot and one write at a time, in the order of the changes
                    self.store.save(self.kb)
            except Exception as err:  # the KB goes on serving; the store says why it is behind
                rospy.logerr("KB: cannot save the state to %s: %s", self.store.store.path, err)
        self.status_pub.publish(StatusUpdate(last_update_client=caller_of(request),
                                             last_update_time=rospy.Time.now()))

    # domain ------------------------------------------------------------

    def state_problem(self, req):
        """farmbot_rosplan addition: the state as PDDL text in one call (see srv/GetProblemService.srv)."""
        try:
            with self.lock:
                text = self.kb.problem_text(req.problem_name or "task")
        except Exception as err:  # the answer carries the reason; the node stays up
            return fs.GetProblemServiceResponse(False, "", str(err))
        return fs.GetProblemServiceResponse(True, text, "")

    @guarded(None)
    def domain_name(self, req):
        return fs.GetDomainNameServiceResponse(self.kb.domain_name)

    @guarded(None)
    def domain_types(self, req):
        types = self.kb.types()
        return fs.GetDomainTypeServiceResponse([t for t, _ in types], [s for _, s in types])

    @guarded(None)
    def domain_predicates(self, req):
        return fs.GetDomainAttributeServiceResponse([convert.signature_to_msg(p) for p in self.kb.domain.predicates])

    @guarded(None)
    def domain_functions(self, req):
        return fs.GetDomainAttributeServiceResponse([convert.signature_to_msg(f) for f in self.kb.domain.functions])

    @guarded(None)
    def domain_operators(self, req):
        return fs.GetDomainOperatorServiceResponse(
            [convert.signature_to_msg(o) for o in self.kb.domain.operators])

    @guarded(None)
    def operator_details(self, req):
        op = self.kb.operator(req.name)  # KnowledgeError -> the call fails with the reason
        constants = {c.name: c.type for c in self.kb.domain.constants}
        return fs.GetDomainOperatorDetailsServiceResponse(convert.operator_to_msg(op, constants))

    @guarded(None)
    def predicate_details(self, req):
        return fs.GetDomainPredicateDetailsServiceResponse(convert.signature_to_msg(self.kb.predicate(req.name)),
                                                           False)

    # state -------------------------------------------------------------

    @guarded(None)
    def state_instances(self, req):
        with self.lock:
            names = self.kb.instances(req.type_name, req.include_constants, req.include_subtypes)
        return fs.GetInstanceServiceResponse(list(names))

    @guarded(None)
    def state_propositions(self, req):
        with self.lock:
            items = self.kb.propositions(req.predicate_name)
        return fs.GetAttributeServiceResponse([convert.item_to_msg(i) for i in items])

    @guarded(None)
    def state_functions(self, req):
        with self.lock:
            items = self.kb.functions(req.predicate_name)
        return fs.GetAttributeServiceResponse([convert.item_to_msg(i) for i in items])

    @guarded(None)
    def state_goals(self, req):
        with self.lock:
            items = self.kb.goals()
        name = req.predicate_name.lower()
        return fs.GetAttributeServiceResponse([convert.item_to_msg(i) for i in items if not name or i.name == name])

    @guarded(None)
    def state_metric(self, req):
        with self.lock:
            item = self.kb.metric()
        return fs.GetMetricServiceResponse(convert.item_to_msg(item) if item else convert.fm.KnowledgeItem())

    @guarded(None)
    def query_state(self, req):
        items = [convert.item_from_msg(m) for m in req.knowledge]
        with self.lock:
            result = self.kb.query(items)
        false_msgs = [m for m, ok in zip(req.knowledge, result.results) if not ok]
        return fs.KnowledgeQueryServiceResponse(result.all_true, list(result.results), false_msgs)

    # updates -----------------------------------------------------------

    @guarded(lambda reason: fs.KnowledgeUpdateServiceResponse(False, reason))
    def update(self, req):
        return self._update([req.update_type], [req.knowledge], req, fs.KnowledgeUpdateServiceResponse)

    @guarded(lambda reason: fs.KnowledgeUpdateServiceArrayResponse(False, reason))
    def update_array(self, req):
        # uint8[] arrives as bytes; list() gives the integers either way
        return self._update(list(req.update_type), req.knowledge, req, fs.KnowledgeUpdateServiceArrayResponse)

    def _update(self, kinds, msgs, req, response):
        try:
            items = [convert.item_from_msg(m) for m in msgs]
            with self.lock:
                self.kb.update_array(kinds, items)
        except FarmbotRosplanError as err:
            rospy.logwarn("update refused (from %s): %s", caller_of(req) or "?", err)
            return response(False, str(err))
        self._changed(req)
        return response(True, "")

    @guarded(lambda reason: fs.ApplyOperatorEffectsResponse(False, reason))
    def apply_effects(self, req):
        pairs = convert.pairs(req.parameters)
        try:
            with self.lock:
                self.kb.apply_effects(self.kb.operator(req.name).ground_named(pairs))
        except FarmbotRosplanError as err:
            rospy.logwarn("effects of (%s) refused: %s", " ".join([req.name, *(v for _, v in pairs)]), err)
            return fs.ApplyOperatorEffectsResponse(False, str(err))
        self._changed(req)
        return fs.ApplyOperatorEffectsResponse(True, "")

    @guarded(None)
    def clear(self, req):
        with self.lock:
            self.kb.clear()
        rospy.loginfo("KB cleared")
        self._changed(req)
        return EmptyResponse()

    @guarded(lambda reason: TriggerResponse(False, reason))
    def reset(self, req):
        with self.lock:
            self.kb.reset()
            counts = self.kb.counts()
        self._changed(req)
        return TriggerResponse(True, f"reset to the loaded problem: {counts}")


def main(argv=None) -> None:
    rospy.init_node("rosplan_knowledge_base", argv=argv, disable_signals=True)
    StopAfterRun().install()   # on SIGINT/SIGTERM: up until the APP run has stopped
    route_logging_to_rosout()
    config = node_config("rosplan_knowledge_base", KnowledgeBaseConfig, KNOWLEDGE_BASE)
    # one run per work_dir (store/lock.py): held, an open file, until this process ends
    run_lock = None
    if config.work_dir:
        from farmbot_rosplan.store.lock import RunLock
        try:
            run_lock = RunLock(config.work_dir, what="rosplan_knowledge_base").acquire()
        except (FarmbotRosplanError, OSError) as err:
            rospy.logfatal("cannot start the knowledge base: %s", err)
            raise SystemExit(1)
    try:
        kb = build_knowledge_base(config)
    except FarmbotRosplanError as err:
        rospy.logfatal("cannot start the knowledge base: %s", err)
        raise SystemExit(1)
    store = None
    if config.state_db:
        from farmbot_rosplan.store import FarmStore, identity_of
        from farmbot_rosplan.store.parts import KbSaver, restore_kb
        try:
            db = FarmStore(config.state_db, identity_of(domain=kb.domain))
            if config.resume and restore_kb(db, kb):
                rospy.loginfo("KB: resumed from %s: %s", config.state_db, kb.counts())
            store = KbSaver(db)
            store.save(kb)
        except FarmbotRosplanError as err:
            rospy.logfatal("cannot start the knowledge base: %s", err)
            raise SystemExit(1)
    KnowledgeBaseNode(kb, store).setup()
    rospy.spin()
