"""PlanningServiceClient: the one ROS client of the planner interface.

It implements ``planning.PlanningInterface`` over the planner interface node's
``~plan`` service (srv/PlanningOutcomeService.srv), so the APP controller asks
for a plan as a test asks ``planning.InProcessPlanning``: the request carries the
planner, its time limit and the route flag; the reply is the whole outcome,
decoded by ros/convert.py. A planner that finds no plan, or a request the node
refuses, is an outcome with the reason; a node that does not answer raises
``PlanningUnreachable``. The call is not repeated after a lost connection: it
may have taken effect (and takes long).
"""
from __future__ import annotations

import rospy

from farmbot_rosplan import srv as fs
from farmbot_rosplan.names import PLANNER_INTERFACE
from farmbot_rosplan.planning.interface import PlanningOutcome, PlanningRequest, PlanningUnreachable
from farmbot_rosplan.ros import convert
from farmbot_rosplan.ros.common import PersistentService, handler_failed

#: the service's name under the planner interface node
PLAN_SERVICE = "plan"


class PlanningServiceClient:
    """``planning.PlanningInterface`` over ``<planner_interface>/plan``. A relative name (the default)
    resolves in the node's namespace, as ROSPlan's names do."""

    def __init__(self, planner_interface: str = PLANNER_INTERFACE):
        self.name = planner_interface.rstrip("/") + "/" + PLAN_SERVICE
        self._plan = PersistentService(self.name, fs.PlanningOutcomeService, repeat=False)

    def wait(self, timeout: float) -> bool:
        """True once the service is up."""
        try:
            rospy.wait_for_service(self.name, timeout=timeout)
            return True
        except rospy.ROSException:
            return False

    def plan(self, request: PlanningRequest) -> PlanningOutcome:
        try:
            resp = self._plan(convert.request_to_msg(request))
        except (rospy.ServiceException, rospy.ROSException, OSError) as err:   # ROSInterruptException is one
            if handler_failed(err):                      # the node's handler failed: its reason, as an outcome
                return PlanningOutcome(False, "error", str(err))
            raise PlanningUnreachable(f"{rospy.resolve_name(self.name)}: {err}") from None
        return convert.outcome_from_response(resp)
