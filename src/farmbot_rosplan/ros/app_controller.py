"""The ``app_controller`` node: the APP controller over ROSPlan's services.

Parameters (read once at start, ``~``):
  app_path (str, required)      APP JSON in the thesis's format (common/apps/*.json)
  domain_path, problem_path     the domain and the initial world the KB was loaded with (to validate the APP)
  transitions (int, 21)         how many transitions; 0 = until shut down
  planner (str, "lama")         adapter name passed to the planner interface
  fallback_planner (str, "lama-first")  tried once when the planner finds no plan ("" = none)
  planner_time_limit (float, 5)
  max_replans (int, 2)          replans after an action failure
  wait_for_applicable (float, 0)  seconds to keep retrying when nothing is applicable
  time_scale (float, 1)         the simulated device's time scale, for actions that do not report device time
                                (inf or event = event time; params.TIME_SCALE, the simulator's parser)
  service_timeout (float, 60)   seconds to wait at start for the planning system, the dispatcher and ~sync_param
  report_path (str, "")         where to write the JSON run report
  shutdown_on_finish (bool, true) shut the whole launch down when the run ends
  state_db (str, "")            the farm store: program state, history counts and records saved at each step
  resume (bool, false)          go on from the stored progress (a pending transition is replanned)
  sync_param (str, "")          before the first plan, wait until this parameter holds /run_id (the device sync is done)
  stop_grace (float, 8)         on SIGINT/SIGTERM, seconds the action in progress has to finish before it is
                                cancelled (no new plan or action either way); see ros.common.StopAfterRun
  start_time (str, "")          a program with a Schedule (docs/calendar.md): the garden's clock at start,
                                ISO 8601 with an offset ("" = now)
  sim (bool, true), device, mqtt_host, mqtt_port, broker_port_param, mqtt_username
                                (farmbot.node_params.MQTT_CLIENT, as the action interface's)
                                with a Schedule: the garden's clock is the simulated FarmBot's (the client's
                                per-run login); in event
                                time a wait for the next due time is a CeleryScript ``wait`` sent to it (the
                                garden ages over it), at a time scale a wall-clock wait; false: a real
                                FarmBot, the wall clock
Sets ros.common.RUN_PARAM (its ~running) to stop_grace while the run goes on and deletes it once the run has
stopped and its report is written: after a SIGINT/SIGTERM the nodes the run needs stay up until then.

Uses, in its own namespace (names.py; ROSPlan's /rosplan_... in the root namespace):
rosplan_knowledge_base through ros.knowledge_client (query_state, update_array, state/goals, state/functions),
rosplan_problem_interface/problem_generation_server, rosplan_planner_interface/plan (the planning contract,
ros.planning_client: the request carries the planner and its limit, the reply the whole outcome; no topic is
read back), rosplan_parsing_interface/parse_plan (which hands the plan to the dispatcher),
rosplan_plan_dispatcher/dispatch_plan_action, action_dispatch, action_feedback, cancel_dispatch.
Publishes ~progress (std_msgs/String), one line per transition, and ~report (latched) at the end;
~state (std_msgs/String JSON, latched): the program graph, the current state, the history counts, the
current transition and its goals, the figures so far (view/app_state.py), at each transition's start and end;
with a Schedule also the calendar: the next due runs and the last ones (due and started), and what it waits for.
Service ~ask (farmbot_rosplan/AskTransition, with a Schedule): a transition asked for by hand goes after the
running one; an unknown name is refused with the names there are.
"""
from __future__ import annotations

import json
import math
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Callable, Dict, Optional, Sequence

import actionlib
import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty

from farmbot_rosplan.msg import ActionDispatch, ActionFeedback, NonBlockingDispatchAction, NonBlockingDispatchGoal

from ..app.assembly import TOTAL_COST, after_signal, plan_outcome, total_cost, unknown_planners, with_records
from ..app.controller import AppController, ControllerConfig, DispatchOutcome, KbKnowledge, PlanOutcome, RunReport
from ..app.loader import load_program, vocabulary_from
from ..pddl.reader import load_domain, load_problem
from ..app.pairing import ActionPairing, PairingInbox
from ..app.report import progress_line, table, to_json
from ..app.totals import KEPT_RECORDS
from ..errors import FarmbotRosplanError, InputError, KnowledgeError, clip
from ..kb.interface import KnowledgeInterface, KnowledgeUnreachable
from ..planners import PLANNER_NAMES
from ..planning.interface import PlanningInterface, PlanningRequest, PlanningUnreachable
from ..view.app_state import AppStateTracker, KnowledgeWatch
from .common import RUN_PARAM, STOP_MARGIN, PersistentService, StopAfterRun, route_logging_to_rosout
from .knowledge_client import KnowledgeServiceClient
from .params import read_private, read_private_config
from ..farmbot.node_params import MQTT_CLIENT, MqttClientConfig
from ..app.node_params import APP_CONTROLLER
from .planning_client import PlanningServiceClient

from ..names import ACTION_DISPATCH, ACTION_FEEDBACK
from ..names import KNOWLEDGE_BASE_NODE as KB, PARSING_INTERFACE as PA, PLAN_DISPATCHER as DI
from ..names import PLANNER_INTERFACE as PL, PROBLEM_INTERFACE as PI


@dataclass(frozen=True)
class NodeConfig:
    app_path: str
    domain_path: str
    problem_path: str
    controller: ControllerConfig
    time_scale: float
    report_path: str
    shutdown_on_finish: bool
    service_timeout: float
    state_db: str = ""
    resume: bool = False
    sync_param: str = ""
    stop_grace: float = 8.0
    start_time: str = ""
    mqtt: MqttClientConfig = MqttClientConfig()    # with a Schedule and sim: the garden's clock is the device's

    @classmethod
    def from_params(cls) -> "NodeConfig":
        v = read_private(APP_CONTROLLER)   # app/node_params.py: defaults and parsers (farm.launch's check's too)
        return cls(
            app_path=v["app_path"], domain_path=v["domain_path"], problem_path=v["problem_path"],
            controller=ControllerConfig(
                transitions=v["transitions"], planner=v["planner"], time_limit=v["planner_time_limit"],
                fallback_planner=v["fallback_planner"] or None, max_replans=v["max_replans"],
                wait_for_applicable=v["wait_for_applicable"],
            ),
            time_scale=v["time_scale"], report_path=v["report_path"], shutdown_on_finish=v["shutdown_on_finish"],
            service_timeout=v["service_timeout"], state_db=v["state_db"], resume=v["resume"],
            sync_param=v["sync_param"], stop_grace=v["stop_grace"],
            start_time=v["start_time"], mqtt=read_private_config(MqttClientConfig, MQTT_CLIENT),
        )


class RosPlanning:
    """PlanningPort over the planning system: problem generation (ROSPlan's service), one planning
    call through the planning contract (ros.planning_client: the request carries the planner and
    its limit, the reply the outcome), then parse_plan, which hands the plan to the dispatcher."""

    def __init__(self, kb: KnowledgeInterface, planner: Optional[PlanningInterface] = None):
        # not repeated after a lost connection: the call may have taken effect
        self._problem = PersistentService(f"{PI}/problem_generation_server", Empty, repeat=False)
        self._planner = planner if planner is not None else PlanningServiceClient(PL)
        self._parse = PersistentService(f"{PA}/parse_plan", Empty, repeat=False)
        self._kb = kb
        self.stopping = threading.Event()      # set by a SIGINT/SIGTERM: no new planning call

    #: set by main(): asks the controller to stop (rospy's flag is set before its shutdown hooks run)
    on_stop: Optional[Callable[[], None]] = None

    def _stopping(self) -> bool:
        if rospy.is_shutdown() or self.stopping.is_set():
            if self.on_stop is not None:
                self.on_stop()
            return True
        return False

    def plan(self, planner: str, time_limit: float) -> PlanOutcome:
        if self._stopping():      # a shutdown is not a planner failure: no fallback, no replan
            return PlanOutcome(False, planner, 0.0, reason="stopped: shutting down")
        marks = [time.monotonic()]
        try:
            base_cost = total_cost(self._kb.functions(TOTAL_COST))
            self._problem()
            marks.append(time.monotonic())
            # The planner plans the problem file the problem interface has just written (~plan never
            # reads the topic, which could still carry the previous problem); the limit is this one.
            outcome = self._planner.plan(PlanningRequest(planner, time_limit))
            marks.append(time.monotonic())
            if outcome.plan_found:
                self._parse()      # the dispatcher's plan (complete_plan), as ROSPlan's parsing interface gives it
            marks.append(time.monotonic())
        except (rospy.ServiceException, rospy.ROSException, OSError,   # a call failed, or was cut by shutdown
                KnowledgeError, KnowledgeUnreachable, PlanningUnreachable) as err:
            if self._stopping():
                return PlanOutcome(False, planner, 0.0, reason="stopped: shutting down")
            return PlanOutcome(False, planner, 0.0, reason=f"service call failed: {err}")
        rospy.logdebug("app_controller: problem %.1f ms, plan %.1f ms (planner %.1f ms), parse %.1f ms",
                       1000 * (marks[1] - marks[0]), 1000 * (marks[2] - marks[1]), 1000 * outcome.wall_time,
                       1000 * (marks[3] - marks[2]))
        return plan_outcome(outcome, planner, marks[2] - marks[1], base_cost)


class RosDispatch:
    """DispatchPort over the dispatcher's action server; app.pairing times each action from its feedback.

    actionlib's ActionClient with one callback per goal, not its SimpleActionClient: the simple client
    tracks one goal handle, assigned only after send_goal has published the goal, so a status or result
    of the new goal that arrives in between was dropped with ``[ERROR] Got a transition callback on a
    goal handle that we're not tracking`` (issue 25 item 7; a result dropped so would leave the wait
    for it waiting). Each goal's own callback cannot miss its goal, however early the server answers.
    """

    def __init__(self, time_scale: float):
        self._client = actionlib.ActionClient(f"{DI}/dispatch_plan_action", NonBlockingDispatchAction)
        self._cancel = PersistentService(f"{DI}/cancel_dispatch", Empty, repeat=False)
        self._pairing = ActionPairing(time_scale, self._cancel_dispatch)
        self._inbox = PairingInbox(self._pairing)   # the callbacks only queue (app.pairing.PairingInbox)
        # set by a SIGINT/SIGTERM: the dispatcher sends no further action, the current one runs on ...
        self.stopping = threading.Event()
        # ... until the grace has passed: then the dispatch is given up (a stuck action)
        self.give_up = threading.Event()
        self._grace = 0.0
        rospy.Subscriber(ACTION_DISPATCH, ActionDispatch, self._on_dispatch)
        rospy.Subscriber(ACTION_FEEDBACK, ActionFeedback, self._on_feedback)

    #: seconds to wait, after the dispatch, for the queued feedback to be paired (each with its hook)
    DRAIN_TIMEOUT = 300.0

    #: set by main(), as RosPlanning.on_stop
    on_stop: Optional[Callable[[], None]] = None

    def wait_for_server(self, timeout: float) -> bool:
        return self._client.wait_for_server(rospy.Duration(timeout))

    def _cancel_dispatch(self) -> None:
        try:
            self._cancel()
        except (rospy.ROSException, OSError):    # ServiceException is one; the dispatcher may be gone
            pass

    def stop(self, grace: float) -> None:
        """A SIGINT/SIGTERM: no further action (ROSPlan's cancel_dispatch, a no-op when no dispatch
        runs); the action in progress gets ``grace`` seconds, then the dispatch is given up."""
        self._grace = grace
        self.stopping.set()
        self._cancel_dispatch()
        timer = threading.Timer(grace, self.give_up.set)
        timer.daemon = True
        timer.start()

    def _on_dispatch(self, msg: ActionDispatch):
        self._inbox.dispatched(msg.action_id, msg.name, [kv.value for kv in msg.parameters])

    def _on_feedback(self, fb: ActionFeedback):
        if fb.status not in (ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE, ActionFeedback.ACTION_FAILED):
            return
        self._inbox.finished(fb.action_id, fb.status == ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE,
                             [(kv.key, kv.value) for kv in fb.information])

    def dispatch(self, after_action):
        self._inbox.drain(self.DRAIN_TIMEOUT)     # a late message of the last dispatch goes to it, not this one
        self._pairing.begin(after_action)
        start = time.monotonic()
        done = threading.Event()

        def on_transition(handle) -> None:     # this goal's only: it runs on the status/result thread
            if handle.get_comm_state() == actionlib.CommState.DONE:
                done.set()

        goal = self._client.send_goal(NonBlockingDispatchGoal(), transition_cb=on_transition)
        while not done.wait(0.5):
            if self.stopping.is_set() and not self.give_up.is_set():
                # again each time: a stop that came as the goal was sent found no dispatch to cancel
                self._cancel_dispatch()
            if rospy.is_shutdown() or self.give_up.is_set():
                if self.on_stop is not None:
                    self.on_stop()           # before the controller looks: a stop, not a failure to replan
                try:
                    goal.cancel()
                except Exception:            # the connection may already be gone  # noqa: BLE001
                    pass
                reason = ("stopped: shut down during dispatch" if rospy.is_shutdown() else
                          f"stopped: the action in progress did not finish within {self._grace:g} s; cancelled")
                self._inbox.drain(self._grace)
                return DispatchOutcome(False, False, reason, self._pairing.records, wall=time.monotonic() - start)
        wall = time.monotonic() - start
        result = goal.get_result()
        if not self._inbox.drain(self.DRAIN_TIMEOUT):
            rospy.logwarn("app_controller: the actions' feedback was still being paired %g s after the dispatch "
                          "ended; the record has the actions paired by then", self.DRAIN_TIMEOUT)
        records, abort_reason = self._pairing.end(settle=1.0)
        if abort_reason:
            return DispatchOutcome(False, False, abort_reason, records, aborted=True, wall=wall)
        if result is None:
            return DispatchOutcome(False, False, "the dispatcher returned no result", records, wall=wall)
        return DispatchOutcome(bool(result.success), bool(result.goal_achieved),
                               "" if result.success else (result.message or "dispatch failed"), records, wall=wall)


def _config_of(cfg: "NodeConfig") -> Dict:
    return {"app_path": cfg.app_path, "planner": cfg.controller.planner,
            "planner_time_limit": cfg.controller.time_limit,
            "transitions": cfg.controller.transitions, "time_scale": cfg.time_scale}


def _write_report(cfg: "NodeConfig", report_pub, text: str) -> None:
    # whole or not at all: a full disk keeps the last good report (a truncating write left 0 bytes)
    from ..fileio import FileWriteError, atomic_write_text, describe_os_error
    if cfg.report_path:
        try:
            Path(cfg.report_path).parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(cfg.report_path, text)
        except FileWriteError as err:
            rospy.logerr(f"app_controller: {err}; the last report written there is kept")
        except OSError as err:
            rospy.logerr(f"app_controller: cannot write the report to {cfg.report_path}: {describe_os_error(err)}")
    try:
        report_pub.publish(text)
    except rospy.ROSException as err:      # shutting down: the written report is what remains
        rospy.logwarn(f"app_controller: report not published: {err}")


def _refuse_start(cfg: "NodeConfig", report_pub, reason: str) -> None:
    """The run cannot start: one fatal line, and a report that says why (no traceback)."""
    rospy.logfatal(f"app_controller: {reason}")
    _write_report(cfg, report_pub, to_json(RunReport((), False, reason, "", 0.0, ()), _config_of(cfg)))
    if cfg.shutdown_on_finish:
        rospy.sleep(1.0)          # let the latched report reach its subscribers
        rospy.signal_shutdown(f"app_controller did not start: {clip(reason, 200)}")
    else:
        rospy.spin()              # keep the latched report available, as after a run


def _missing_services(names: Sequence[str], timeout: float) -> Sequence[str]:
    deadline = time.monotonic() + timeout
    missing = []
    for name in names:
        try:
            rospy.wait_for_service(name, timeout=max(0.1, deadline - time.monotonic()))
        except rospy.ROSException:      # the timeout; ROSInterruptException (shutdown) is one too
            missing.append(rospy.resolve_name(name))   # as resolved in this node's namespace
    return missing


def _open_progress(cfg: "NodeConfig", program):
    """The store's ProgressPort and, on resume, the stored progress (after the device sync)."""
    from ..store import FarmStore, identity_of
    from ..store.parts import StoreProgress, load_progress
    store = FarmStore(cfg.state_db, identity_of(program=program))
    # a run without end keeps only its last records in memory; the final report reads them all
    keep = None if cfg.controller.transitions else KEPT_RECORDS
    resumed = load_progress(store, keep) if cfg.resume else None
    if resumed is not None:
        rospy.loginfo(f"app_controller: resuming in state {resumed.state} after {resumed.totals.count} "
                      f"transition(s)" + (f", {resumed.pending} to be replanned ({resumed.phase} when stopped)"
                                          if resumed.pending else ""))
    return StoreProgress(store), resumed


def _with_stored_records(store, report: RunReport) -> RunReport:
    """The report listing every finished transition of the run, all its parts, from the store."""
    from ..store.parts import stored_records
    try:
        report, why_not = with_records(report, stored_records(store))
    except FarmbotRosplanError as err:
        rospy.logerr(f"app_controller: the report lists the transitions kept in memory only: {clip(err)}")
        return report
    if why_not:
        rospy.logwarn(f"app_controller: {why_not}")
    return report


def _wait_for_sync(cfg: "NodeConfig") -> None:
    """Until the action interface has brought the KB into line with the device (``~sync_param``)."""
    run_id = rospy.get_param("/run_id", None)
    deadline = time.monotonic() + cfg.service_timeout
    while rospy.get_param(cfg.sync_param, None) != run_id and not rospy.is_shutdown():
        if time.monotonic() > deadline:
            raise FarmbotRosplanError(f"the device sync ({cfg.sync_param}) was not done within "
                                      f"{cfg.service_timeout:g} s")
        time.sleep(0.1)


def _garden_clock(cfg: "NodeConfig", wake: threading.Event):
    """The garden's clock for a program with a Schedule, and what closes it (docs/calendar.md):
    from ``start_time`` on, by the simulated FarmBot's clock (its state tree's ``sim.clock``), a
    wait sent to it as a CeleryScript ``wait`` in event time (its clock jumps; the garden ages over
    it) or waited on the wall clock at a time scale; a real FarmBot's is the wall clock. A wall-clock
    wait ends early on ``wake`` (a stop, a run asked by hand)."""
    from ..app.calendar import GardenClock
    from ..app.schedule import StartTime
    start = StartTime.at(cfg.start_time, lambda: datetime.now(timezone.utc))
    if not cfg.mqtt.sim:
        return GardenClock(start, time.monotonic, wake.wait), lambda: None
    from ..farmbot.client import FarmbotClient
    from .farmbot_action_interface import broker_config
    client = FarmbotClient(broker_config(cfg.mqtt), request_timeout=60.0).connect(timeout=cfg.service_timeout)

    def elapsed() -> float:
        return float(client.read_status()["sim"]["clock"])

    if math.isinf(cfg.time_scale):
        def wait(seconds: float) -> None:
            client.wait(max(1, round(1000 * seconds)), timeout=120.0)
    else:
        def wait(seconds: float) -> None:
            wake.wait(seconds / cfg.time_scale)
    return GardenClock(start, elapsed, wait), client.close


def _catch_up(cfg: "NodeConfig", clock, epoch: Optional[str], show: Callable[[datetime], str]) -> None:
    """On a resume, after the device sync and before any run: the simulated FarmBot went on from
    its stored clock, so the time the farm was down (to the garden's clock, ``start_time``) has not
    passed on it. In event time a CeleryScript ``wait`` of that gap lets it pass, and the garden's
    moisture and weeds age over it as over a wait between runs (GardenClock.catch_up). A real
    FarmBot's time really passed; at a time scale the gap is only logged (a wait would take
    gap / time_scale of wall time)."""
    if not cfg.mqtt.sim or not epoch:
        return
    from ..app.schedule import utc
    epoch_at = utc(datetime.fromisoformat(epoch))
    now, gap = clock.now(), clock.behind(epoch_at)
    device_at = now - timedelta(seconds=gap)
    said = (f"app_controller: resumed with the garden's clock at {show(now)} and the device's at "
            f"{show(device_at)}: down {timedelta(seconds=round(gap))}")
    if gap <= 0:
        if gap < 0:
            rospy.logwarn(f"{said}: the garden's clock is behind the device's; the device's time is not turned back")
        return
    if not math.isinf(cfg.time_scale):
        rospy.loginfo(f"{said}: at time scale {cfg.time_scale:g} the device's clock is not made to catch up")
        return
    rospy.loginfo(f"{said}: the device waits {gap:.0f} s of event time so that the garden ages over the downtime")
    clock.catch_up(epoch_at)
    rospy.loginfo(f"app_controller: the device caught up with the garden's clock, {show(clock.now())}")


def _home_of(world, domain) -> str:
    """Where the gantry parks: where the initial world has it (the garden's home), if the domain
    can say so (farmbot-at, tool-mount-free); "" = no parking."""
    predicates = {p.name for p in getattr(domain, "predicates", ())}
    if world is None or not {"farmbot-at", "tool-mount-free"} <= predicates:
        return ""
    at = [a.args[0] for a in world.init if a.predicate == "farmbot-at" and a.args]
    return at[0] if at else ""


def _calendar_of(cfg: "NodeConfig", program, domain, world, resumed):
    """(calendar, garden clock, park, wake, close) for a program with a Schedule, all None (and a
    no-op close) for one without; a str says why the run cannot start."""
    wake = threading.Event()
    if not any(t.schedules for t in program.transitions):
        return None, None, None, wake, lambda: None
    from ..app.calendar import Calendar, CalendarState, parking
    try:
        clock, close = _garden_clock(cfg, wake)
    except (FarmbotRosplanError, OSError) as err:
        return f"the garden's clock (the simulated FarmBot's) is not readable: {clip(err, 2000)}"
    try:
        state = None
        if resumed is not None and resumed.calendar:
            state = CalendarState.from_json(resumed.calendar.get("state"))
        now = clock.now()
        calendar = Calendar(program, now, state)
        if resumed is not None and resumed.calendar:
            _catch_up(cfg, clock, resumed.calendar.get("epoch"),
                      lambda at: calendar.show(program.transitions[0].name, at))
    except (FarmbotRosplanError, OSError, KeyError, TypeError, ValueError) as err:
        close()
        return f"the calendar cannot start: {clip(err, 2000)}"
    home = _home_of(world, domain)
    park = (lambda state: parking(state, home)) if home else None
    coming = calendar.upcoming(now, 3)
    rospy.loginfo(f"app_controller: on a calendar from {calendar.show(program.transitions[0].name, now)}"
                  f" ({'event time' if math.isinf(cfg.time_scale) and cfg.mqtt.sim else 'wall clock'}"
                  f"{', parking at ' + home if home else ', no parking'}); next due: "
                  + (", ".join(f"{n} at {calendar.show(n, at)}" for at, n in coming) or "none"))
    return calendar, clock, park, wake, close


def _serve_ask(controller) -> None:
    """~ask: a transition asked for by hand (docs/calendar.md, "What runs when")."""
    from farmbot_rosplan.srv import AskTransition, AskTransitionResponse

    def handle(req):
        name = req.transition.strip()
        try:
            controller.ask(name)
        except (FarmbotRosplanError, OSError) as err:
            return AskTransitionResponse(False, clip(str(err), 2000))
        return AskTransitionResponse(True, f"{name} queued: it goes after the running one, in its start state")
    rospy.Service("~ask", AskTransition, handle)


def main() -> None:
    # SIGINT/SIGTERM stop the run after the action in progress (StopAfterRun below), not at once
    rospy.init_node("app_controller", disable_signals=True)
    route_logging_to_rosout()
    try:
        cfg = NodeConfig.from_params()
    except (KeyError, TypeError, ValueError, InputError) as err:
        rospy.logfatal(f"app_controller: bad parameters: {clip(err)}")
        return
    running = threading.Event()       # the run goes on: a signal waits for its report
    stop_run = []                     # what a signal does once the run is built

    def on_signal():
        for step in stop_run:
            step()
    stopper = StopAfterRun(on_signal, busy=running.is_set, limit=lambda: cfg.stop_grace + STOP_MARGIN).install()
    if cfg.stop_grace + STOP_MARGIN > 15:
        rospy.logwarn(f"app_controller: stop_grace {cfg.stop_grace:g} s: roslaunch sends SIGTERM 15 s after SIGINT "
                      f"(unless --sigint-timeout says more), which ends the grace early")
    try:
        rospy.delete_param(RUN_PARAM)     # left by a run on this master that died
    except KeyError:
        pass
    progress = rospy.Publisher("~progress", String, queue_size=100)
    report_pub = rospy.Publisher("~report", String, queue_size=1, latch=True)
    # a planner name the planner interface does not know used to run every transition on the fallback
    known = tuple(PLANNER_NAMES) + tuple(sorted(rospy.get_param(f"{PL}/planner_commands", {}) or {}))
    reason = unknown_planners((cfg.controller.planner, cfg.controller.fallback_planner), known)
    if reason:
        _refuse_start(cfg, report_pub, reason)
        return
    try:   # bad input first: it needs no service
        domain = load_domain(cfg.domain_path)
        world = load_problem(cfg.problem_path, domain) if cfg.problem_path else None
        program = load_program(cfg.app_path, vocabulary_from(domain, world))
    except (FarmbotRosplanError, OSError) as err:
        _refuse_start(cfg, report_pub, f"invalid APP: {clip(err, 4000)}")
        return
    missing = _missing_services((f"{KB}/query_state", f"{PI}/problem_generation_server",
                                 f"{PL}/plan", f"{PA}/parse_plan", f"{DI}/cancel_dispatch"),
                                cfg.service_timeout)
    if missing:
        _refuse_start(cfg, report_pub, f"the planning system did not come up within {cfg.service_timeout:g} s: "
                                       f"no {', '.join(missing)}")
        return
    dispatch = RosDispatch(cfg.time_scale)
    if not dispatch.wait_for_server(cfg.service_timeout):
        _refuse_start(cfg, report_pub, f"the dispatcher's action server {rospy.resolve_name(DI)}/dispatch_plan_action "
                                       f"did not come up within {cfg.service_timeout:g} s")
        return

    # For watchers (the live view): latched, so one that connects late still gets the state.
    state_pub = rospy.Publisher("~state", String, queue_size=1, latch=True)
    tracker = AppStateTracker(program, lambda msg: state_pub.publish(json.dumps(msg)))

    def on_transition(rec):
        line = progress_line(rec)
        rospy.loginfo(line)
        progress.publish(line)
        tracker.on_transition(rec)

    if cfg.sync_param:
        try:
            _wait_for_sync(cfg)
        except FarmbotRosplanError as err:
            _refuse_start(cfg, report_pub, clip(err, 2000))
            return
    store_port, resumed = None, None
    if cfg.state_db:
        try:
            store_port, resumed = _open_progress(cfg, program)
        except FarmbotRosplanError as err:
            _refuse_start(cfg, report_pub, f"cannot use the farm store: {clip(err, 2000)}")
            return
    on_calendar = _calendar_of(cfg, program, domain, world, resumed)
    if isinstance(on_calendar, str):
        _refuse_start(cfg, report_pub, on_calendar)
        return
    calendar, garden_clock, park, wake, close_clock = on_calendar
    kb = KnowledgeServiceClient(KB)
    planning = RosPlanning(kb)
    controller = AppController(program, KnowledgeWatch(KbKnowledge(kb), tracker.on_goals), planning, dispatch,
                               cfg.controller, on_transition=on_transition, progress=store_port, resume=resumed,
                               calendar=calendar, garden_clock=garden_clock, park=park, wake=wake,
                               on_wait=lambda why, until: tracker.on_wait())
    rospy.on_shutdown(close_clock)
    if calendar is not None:
        _serve_ask(controller)
    tracker.attach(controller)
    rospy.on_shutdown(controller.request_stop)
    stop_run.extend((controller.request_stop, planning.stopping.set, lambda: dispatch.stop(cfg.stop_grace)))
    rospy.loginfo(f"app_controller: {len(program.transitions)} transitions, states {', '.join(program.states)}; "
                  f"running {cfg.controller.transitions or 'until stopped'} transition(s) with {cfg.controller.planner}")
    planning.on_stop = dispatch.on_stop = controller.request_stop
    if not rospy.is_shutdown():
        rospy.set_param(RUN_PARAM, cfg.stop_grace)
        running.set()
    if stopper.signal_name:           # it came while the run was being built
        on_signal()
    try:
        report = controller.run()
        tracker.finished(report)
        report = after_signal(report, stopper.signal_name, rospy.is_shutdown())
        if store_port is not None and len(report.transitions) < report.totals.count:
            report = _with_stored_records(store_port.store, report)   # a run without end kept its last ones
        _write_report(cfg, report_pub, to_json(report, _config_of(cfg)))
    finally:
        running.clear()
        try:
            rospy.delete_param(RUN_PARAM)   # the run has stopped: the nodes it needed may go
        except (KeyError, OSError):
            pass
    rospy.loginfo("app_controller: run report\n" + table(report))
    if stopper.signal_name:
        rospy.signal_shutdown(f"{stopper.signal_name}: the run has stopped and its report is written")
    if rospy.is_shutdown():
        return
    if cfg.shutdown_on_finish:
        rospy.sleep(1.0)
        rospy.signal_shutdown("APP run finished")
    else:
        rospy.spin()
