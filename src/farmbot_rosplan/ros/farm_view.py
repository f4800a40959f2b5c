"""The ``farm_view`` node: the live view of a run in the browser (farmbot_rosplan.view).

It only listens: to the planning system's topics, to the APP controller's
state, to the device's status and logs over MQTT (read-only: it subscribes,
never publishes to the device), and it reads the KB's facts; it feeds them to
a ``ViewState`` and serves that with a ``ViewServer`` on its own thread. It
prints the page's URL at start.

Parameters (read once, ``~``):
  host (str, 127.0.0.1)     where the page is served; port (int, 8080; 0 = a free port;
                            a busy port falls back to a free one, with a warning)
  garden (str, small)       the garden drawn (small, large or a garden file), as the action interface has it
  device (str, device_1), sim (bool, true), mqtt_host, mqtt_port (0 = the mqtt_broker node's),
  broker_port_param, mqtt_username: the device's broker, as farmbot_action_interface reads them
                            (sim false: a real FarmBot account, credentials from the environment)
  moisture_threshold (float, 50)  % below which a plant needs water (drawn on the colour scale)
  weed_match_radius (float, 150)  mm: detected weeds this near a plant are its weeds (as the action interface)
  kb_poll_interval (float, 1.0)   s between KB reads, and only after an action has finished (a read
                                  costs the KB a few ms that an action may wait for)
  knowledge_base (str, rosplan_knowledge_base); app_state_topic (str, app_controller/state)
  route_before_topic (str, "")    a std_msgs/String JSON list of position names: the plan's route
                                  before the route optimiser, drawn dashed when set
Subscribes (in its namespace): rosplan_parsing_interface/complete_plan, rosplan_planner_interface/planner_status
  (the route optimiser's report, when it has one), rosplan_plan_dispatcher/action_dispatch,
  rosplan_plan_dispatcher/action_feedback, the app state topic; MQTT bot/<device>/status and /logs.
Calls: <knowledge_base>/state/propositions, through ros.knowledge_client.KnowledgeServiceClient.
Sets ~url (str): the page's address, for scripts and tests.
"""
from __future__ import annotations

import json
import threading
import time
import uuid

import paho.mqtt.client as mqtt
import rospy
from std_msgs.msg import String

from farmbot_rosplan.msg import ActionDispatch, ActionFeedback, CompletePlan, PlannerStatus
from farmbot_rosplan.errors import KnowledgeError
from farmbot_rosplan.farmbot.constants import bot_topic
from farmbot_rosplan.kb.interface import KnowledgeUnreachable
from farmbot_rosplan.names import ACTION_DISPATCH, ACTION_FEEDBACK, COMPLETE_PLAN, PLANNER_STATUS
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.ros.params import node_config
from farmbot_rosplan.view.node_params import FARM_VIEW, FarmViewConfig
from farmbot_rosplan.view.server import ViewServer
from farmbot_rosplan.view.state import ViewState



class DeviceWatch:
    """Read-only MQTT subscriber to the device's status and logs."""

    def __init__(self, config, state: ViewState):
        self.state = state
        self.topic = bot_topic(config.device)
        self.client = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2,
                                  client_id=f"farmbot-rosplan-view-{uuid.uuid4().hex[:10]}")
        if config.username:
            self.client.username_pw_set(config.username, config.password)
        if config.tls:
            import ssl
            self.client.tls_set(cert_reqs=ssl.CERT_REQUIRED)
        self.client.reconnect_delay_set(min_delay=1, max_delay=30)
        self.client.on_connect = self._on_connect
        self.client.on_disconnect = self._on_disconnect
        self.client.on_message = self._on_message
        self.config = config

    def start(self) -> None:
        self.client.connect_async(self.config.host, self.config.port, keepalive=self.config.keepalive)
        self.client.loop_start()

    def stop(self) -> None:
        try:
            self.client.disconnect()
            self.client.loop_stop()
        except Exception:
            pass

    def _on_connect(self, client, _userdata, _flags, reason_code, _props=None):
        if reason_code.is_failure:
            rospy.logwarn("farm_view: the broker refused the connection: %s", reason_code)
            return
        client.subscribe([(f"{self.topic}/status", 0), (f"{self.topic}/logs", 0)])
        self.state.on_device_connection(True)

    def _on_disconnect(self, _client, _userdata, _flags, reason_code, _props=None):
        self.state.on_device_connection(False)

    def _on_message(self, _client, _userdata, msg):
        if msg.topic.endswith("/status"):
            # kept as it came and parsed only when needed (see ViewState.on_status_payload)
            self.state.on_status_payload(bytes(msg.payload))
            return
        try:
            data = json.loads(msg.payload)
        except ValueError:
            return   # not JSON: nothing the view can draw
        if not isinstance(data, dict):
            return
        try:
            self.state.on_log(data)
        except Exception as err:  # a bad message must not stop paho's thread
            rospy.logwarn_throttle(10.0, f"farm_view: skipped a device message: {err}")


class KnowledgePoll:
    """Reads the KB's facts on its own thread while someone watches, at most every ``interval`` s
    and only after an action has finished (the facts change by actions' effects and sensing): the KB is never
    asked while nothing changes, nor when a transition begins and the APP generates its
    problem from the KB (that time counts as the APP's other time); a slow KB only delays
    the view."""

    def __init__(self, state: ViewState, knowledge_base: str, interval: float):
        self.state = state
        self.interval = max(0.05, interval)
        self.kb = KnowledgeServiceClient(knowledge_base)
        self._dirty = threading.Event()
        self._dirty.set()
        self._thread = threading.Thread(target=self._run, name="farm_view_kb", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def touch(self) -> None:
        self._dirty.set()

    def _run(self) -> None:
        while not rospy.is_shutdown():
            if not self._dirty.wait(1.0):
                continue
            if not self.state.watched():
                # Nobody looks: the KB is not asked at all; the first look reads it at once.
                time.sleep(0.2)
                continue
            self._dirty.clear()
            try:
                self.state.on_facts((item.name, item.args) for item in self.kb.propositions() if not item.negated)
            except (KnowledgeError, KnowledgeUnreachable) as err:   # the client reconnects at the next read
                self.state.on_kb_error(f"{self.kb.prefix}state/propositions: {err}")
                self._dirty.set()   # try again after the interval
            time.sleep(self.interval)   # wall time: the KB's load, not the device's clock, sets the pace


def main(argv=None) -> None:
    rospy.init_node("farm_view", argv=argv)
    route_logging_to_rosout()
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.ros.farmbot_action_interface import broker_config
    cfg = node_config("farm_view", FarmViewConfig, FARM_VIEW)
    try:
        garden = load_garden(cfg.garden)
    except Exception as err:
        rospy.logfatal("farm_view: %s", err)
        raise SystemExit(1)
    state = ViewState(garden, moisture_threshold=cfg.moisture_threshold, weed_match_radius=cfg.weed_match_radius)

    host, port = cfg.host, cfg.port
    server = ViewServer(state, host=host, port=port)
    try:
        url = server.start()
    except OSError as err:
        if port == 0:
            rospy.logfatal("farm_view: cannot serve on %s: %s", host, err)
            raise SystemExit(1)
        # Another run (or program) has the port: a view on another port beats no view.
        rospy.logwarn("farm_view: port %d on %s: %s; serving on a free port instead", port, host, err)
        server = ViewServer(state, host=host, port=0)
        url = server.start()
    rospy.set_param("~url", url)
    print(f"farm_view: the garden, live: {url}", flush=True)
    rospy.loginfo("farm_view: serving %s", url)
    rospy.on_shutdown(server.stop)

    kb = KnowledgePoll(state, cfg.knowledge_base, cfg.kb_poll_interval)

    def on_plan(msg: CompletePlan):
        state.on_plan([(a.action_id, a.name, [kv.value for kv in a.parameters]) for a in msg.plan])

    def on_dispatch(msg: ActionDispatch):
        state.on_dispatch(msg.action_id, msg.name, [kv.value for kv in msg.parameters])

    def on_feedback(msg: ActionFeedback):
        state.on_feedback(msg.action_id, msg.status)
        if msg.status in (ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE, ActionFeedback.ACTION_FAILED):
            kb.touch()

    def on_app(msg: String):
        try:
            data = json.loads(msg.data)
        except ValueError as err:
            rospy.logwarn_throttle(10.0, f"farm_view: the APP state is not JSON: {err}")
            return
        state.on_app(data)

    def on_route_before(msg: String):
        try:
            names = json.loads(msg.data)
        except ValueError:
            names = None
        state.on_route_before([str(n) for n in names] if isinstance(names, list) else None)

    def on_planner_status(msg: PlannerStatus):
        # the route optimiser's report (issue 10), decoded as every PlannerStatus is (ros/convert.py)
        route = convert.outcome_from_status(msg).route
        if route is None:
            state.on_route_report(False)
        else:
            state.on_route_report(True, route.changed, route.cost_before, route.cost_after, route.seconds)

    rospy.Subscriber(COMPLETE_PLAN, CompletePlan, on_plan, queue_size=5)
    rospy.Subscriber(PLANNER_STATUS, PlannerStatus, on_planner_status, queue_size=5)
    rospy.Subscriber(ACTION_DISPATCH, ActionDispatch, on_dispatch, queue_size=200)
    rospy.Subscriber(ACTION_FEEDBACK, ActionFeedback, on_feedback, queue_size=200)
    rospy.Subscriber(cfg.app_state_topic, String, on_app, queue_size=5)
    if cfg.route_before_topic:
        rospy.Subscriber(cfg.route_before_topic, String, on_route_before, queue_size=5)
    kb.start()

    try:
        device = DeviceWatch(broker_config(cfg.mqtt), state)
        device.start()
        rospy.on_shutdown(device.stop)
    except Exception as err:  # no device (yet): the rest of the view still works
        rospy.logerr("farm_view: no device status: %s", err)
    rospy.spin()
