"""rosplan_parsing_interface: turns the planner's output into a CompletePlan.

Parameters (read once):
  ~knowledge_base  KB node whose domain/operator_details give the parameter names
                   (default rosplan_knowledge_base)
  ~planner_topic   default rosplan_planner_interface/planner_output (names.PLANNER_OUTPUT)
  ~plan_path       the plan file the planner interface writes (data_path/plan.pddl; "" = none):
                   parse_plan reads it when it is newer than the last planner_output message
                   (a quick client can ask to parse before the latched message arrives)
  ~data_path       parse_plan_from_file reads only files under it (default: the directory
                   of ~plan_path; none when both are empty): any ROS client can call it

Services: ~parse_plan (std_srvs/Empty; fails with the reason),
          ~parse_plan_from_file (ParsingService, with a trailing message)
Topics:   ~complete_plan (CompletePlan, latched): action_id 0, 1, ...; parameter
          keys are the operator's parameter names without '?'
"""
from __future__ import annotations

import threading
import time
from typing import Optional

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from farmbot_rosplan import msg as fm
from farmbot_rosplan import srv as fs
from farmbot_rosplan.dispatch.actions import parse_plan
from farmbot_rosplan.errors import FarmbotRosplanError, RequestError, clip
from farmbot_rosplan.paths import confine
from farmbot_rosplan.planning import newer_than, plan_from_output, read_plan_file
from farmbot_rosplan.planning.node_params import PARSING_INTERFACE, ParsingConfig
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import guarded, route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.ros.params import node_config


class ParsingInterfaceNode:
    def __init__(self, config: ParsingConfig, kb: KnowledgeServiceClient):
        self.config, self.kb = config, kb
        self.planner_output: Optional[str] = None
        self.output_received = time.time()    # no message yet: only a plan file written after this start counts
        self.lock = threading.Lock()
        self.pub = None

    def setup(self) -> None:
        self.pub = rospy.Publisher("~complete_plan", fm.CompletePlan, queue_size=1, latch=True)
        rospy.Subscriber(self.config.planner_topic, String, self._on_output, queue_size=1)
        rospy.Service("~parse_plan", Empty, self.parse_default)
        rospy.Service("~parse_plan_from_file", fs.ParsingService, self.parse_file)

    def _on_output(self, msg: String) -> None:
        self.planner_output, self.output_received = msg.data, time.time()

    def latest_output(self):
        """(text, source) of the newest plan: the plan file if newer than the last message."""
        path = newer_than(self.config.plan_path, self.output_received)
        if path is not None:
            return path.read_text(), str(path)
        return self.planner_output, self.config.planner_topic

    def parse_text(self, text: str, source: str) -> int:
        plan = plan_from_output(text, source)
        with self.lock:
            actions = parse_plan(plan, self.kb)
            self.pub.publish(fm.CompletePlan([convert.dispatch_to_msg(a) for a in actions]))
        rospy.loginfo("plan parsed from %s: %d actions", source, len(actions))
        return len(actions)

    @guarded(None)
    def parse_default(self, req):
        text, source = self.latest_output()
        if text is None:
            raise rospy.ServiceException(f"no planner output received on {self.config.planner_topic} yet: "
                                         "call planning_server first")
        self.parse_text(text, source)
        return EmptyResponse()

    @guarded(lambda reason: fs.ParsingServiceResponse(False, reason))
    def parse_file(self, req):
        try:
            path = confine(req.plan_path, self.config.plan_root, "parse_plan_from_file plan_path")
            text = read_plan_file(path)
        except RequestError as err:
            return fs.ParsingServiceResponse(False, str(err))
        try:
            self.parse_text(text, str(path))
        except FarmbotRosplanError as err:
            return fs.ParsingServiceResponse(False, clip(err, 500))
        return fs.ParsingServiceResponse(True, "")


def main(argv=None) -> None:
    rospy.init_node("rosplan_parsing_interface", argv=argv)
    route_logging_to_rosout()
    config = node_config("rosplan_parsing_interface", ParsingConfig, PARSING_INTERFACE)
    ParsingInterfaceNode(config, KnowledgeServiceClient(config.knowledge_base)).setup()
    rospy.spin()
