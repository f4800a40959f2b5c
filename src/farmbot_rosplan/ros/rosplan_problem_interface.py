"""rosplan_problem_interface: writes the KB's state as a PDDL problem.

Parameters (read once):
  ~domain_path     the domain (for the writer: types, constants not repeated)
  ~problem_path    where problem_generation_server writes the problem
  ~knowledge_base  name of the KB node (default rosplan_knowledge_base)
  ~problem_name    the problem's name (default "task", as ROSPlan)
  ~data_path       a request's problem_path must lie under it (default: the directory of
                   ~problem_path): any ROS client can call problem_generation_server_params

Services: ~problem_generation_server (std_srvs/Empty; fails with the reason),
          ~problem_generation_server_params (ProblemService, with a trailing message)
Topics:   ~problem_instance (std_msgs/String, latched)
Uses:     the KB's state/problem when it offers it (looked for at start, 5 s), else its
          state/instances, state/propositions, state/functions, state/goals and state/metric
"""
from __future__ import annotations

from pathlib import Path

import rospy
from std_msgs.msg import String
from std_srvs.srv import Empty, EmptyResponse

from farmbot_rosplan import srv as fs
from farmbot_rosplan.errors import FarmbotRosplanError, clip
from farmbot_rosplan.fileio import atomic_write_text
from farmbot_rosplan.kb.node_params import PROBLEM_INTERFACE, ProblemInterfaceConfig
from farmbot_rosplan.kb.problem import ProblemGenerator
from farmbot_rosplan.paths import confine
from farmbot_rosplan.ros.common import guarded, route_logging_to_rosout
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.ros.params import node_config


class ProblemInterfaceNode:
    def __init__(self, config: ProblemInterfaceConfig, generator: ProblemGenerator):
        self.config, self.generator = config, generator
        self.pub = None
        self.fast = False   # the KB offers state/problem (KnowledgeInterface.problem_text)

    def setup(self) -> None:
        self.pub = rospy.Publisher("~problem_instance", String, queue_size=1, latch=True)
        # farmbot_rosplan's KB writes its state as a problem in one call; another (ROSPlan) KB is
        # read item by item through its state/* services, as ROSPlan's problem interface does.
        name = f"{self.config.knowledge_base.rstrip('/')}/state/problem"
        try:
            rospy.wait_for_service(name, timeout=5.0)
            self.fast = True
        except rospy.ROSException:
            rospy.loginfo("no %s: reading the KB through its state services", name)
        rospy.Service("~problem_generation_server", Empty, self.generate_default)
        rospy.Service("~problem_generation_server_params", fs.ProblemService, self.generate_params)

    def _generate(self, path: str) -> str:
        text = self.generator.kb.problem_text(self.config.problem_name) if self.fast else self.generator.generate()
        if path:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, text)      # a planner never reads half a problem; a full disk is said
        self.pub.publish(String(text))
        rospy.loginfo("problem generated%s (%d bytes)", f" to {path}" if path else "", len(text))
        return text

    @guarded(None)
    def generate_default(self, req):
        self._generate(self.config.problem_path)
        return EmptyResponse()

    @guarded(lambda reason: fs.ProblemServiceResponse(False, "", reason))
    def generate_params(self, req):
        try:
            path = self.config.problem_path
            if req.problem_path:
                path = str(confine(req.problem_path, self.config.write_root, "problem_generation request problem_path",
                                   also=(self.config.problem_path,)))
            text = self._generate(path)
        except FarmbotRosplanError as err:
            return fs.ProblemServiceResponse(False, "", clip(err, 500))
        return fs.ProblemServiceResponse(True, text if req.problem_string_response else "", "")


def main(argv=None) -> None:
    rospy.init_node("rosplan_problem_interface", argv=argv)
    route_logging_to_rosout()
    config = node_config("rosplan_problem_interface", ProblemInterfaceConfig, PROBLEM_INTERFACE)
    from farmbot_rosplan.pddl.reader import load_domain
    try:
        domain = load_domain(config.domain_path)
    except (FarmbotRosplanError, OSError) as err:
        rospy.logfatal("cannot start the problem interface: %s", err)
        raise SystemExit(1)
    kb = KnowledgeServiceClient(config.knowledge_base)
    ProblemInterfaceNode(config, ProblemGenerator(domain, kb, config.problem_name)).setup()
    rospy.spin()
